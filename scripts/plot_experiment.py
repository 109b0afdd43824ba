#!/usr/bin/env python3
"""Plots and the HTML report of `semloc experiment` (CONTRACT.md), from the tables it wrote.

  plot_experiment.py DIR --command "semloc experiment ..." --seed S

Reads DIR/summary.csv, DIR/convergence.csv and DIR/table1.md; writes
  success_vs_particles.png  success rate against the maximum initial particle count, with a
                            logistic fit in log(particles) and its residuals (paper, fig. 13)
  convergence.png           Max_weight against the filter iteration (paper, fig. 14)
  report.html               everything in one file (images embedded), viewable offline.
The semloc binary embeds this script and runs it with Debian's python3-matplotlib.
"""
import argparse
import base64
import csv
import html
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {"amcl": "#d62728", "semantic": "#1f77b4", "semantic+": "#2ca02c"}
PNG_META = {"Software": None}  # no version string: same tables, same bytes


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def logistic_fit(x, successes, trials, iterations=50):
    """Binomial logistic regression p = 1 / (1 + exp(-(a + b x))) by Newton's method (IRLS),
    with a weak ridge so that all-success or all-failure data still give a finite curve."""
    X = np.column_stack([np.ones_like(x), x])
    beta = np.zeros(2)
    ridge = 1e-3
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-(X @ beta)))
        grad = X.T @ (successes - trials * p) - ridge * beta
        w = trials * p * (1.0 - p)
        hess = X.T @ (X * w[:, None]) + ridge * np.eye(2)
        step = np.linalg.solve(hess, grad)
        beta += step
        if np.max(np.abs(step)) < 1e-10:
            break
    return beta


def method_colour(m, i):
    return COLOURS.get(m, plt.rcParams["axes.prop_cycle"].by_key()["color"][i % 10])


def plot_success(summary, out):
    methods = list(dict.fromkeys(r["method"] for r in summary))
    fig, (ax, res) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    for i, m in enumerate(methods):
        rows = sorted((r for r in summary if r["method"] == m), key=lambda r: int(r["particles"]))
        n = np.array([int(r["particles"]) for r in rows], dtype=float)
        k = np.array([int(r["successes"]) for r in rows], dtype=float)
        t = np.array([int(r["trials"]) for r in rows], dtype=float)
        rate = k / t
        lo = np.array([float(r["success_ci_low"]) for r in rows])
        hi = np.array([float(r["success_ci_high"]) for r in rows])
        c = method_colour(m, i)
        ax.errorbar(n, rate, yerr=[rate - lo, hi - rate], fmt="o", color=c, capsize=3,
                    label=f"{m} (95 % Wilson)")
        if len(n) >= 2:
            beta = logistic_fit(np.log(n), k, t)
            grid = np.linspace(n.min(), n.max(), 200)
            fit = 1.0 / (1.0 + np.exp(-(beta[0] + beta[1] * np.log(grid))))
            ax.plot(grid, fit, "-", color=c, alpha=0.8, label=f"{m} logistic fit in log N")
            fitted = 1.0 / (1.0 + np.exp(-(beta[0] + beta[1] * np.log(n))))
            res.plot(n, rate - fitted, "o-", color=c, markersize=4)
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")  # off the points, wherever they lie
    ax.set_title("Global localization success against maximum initial particles")
    res.axhline(0.0, color="black", linewidth=0.8)
    res.set_ylabel("residual")
    res.set_xlabel("maximum initial particles")
    res.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110, metadata=PNG_META)
    plt.close(fig)


def plot_convergence(convergence, summary, out):
    methods = list(dict.fromkeys(r["method"] for r in summary))
    counts = sorted({int(r["particles"]) for r in summary})
    if len(counts) > 3:  # the smallest, a middle and the largest count
        counts = [counts[0], counts[len(counts) // 2], counts[-1]]
    curves = {}
    for r in convergence:
        key = (r["method"], int(r["particles"]), int(r["trial"]))
        curves.setdefault(key, []).append(float(r["max_weight"]))
    fig, ax = plt.subplots(figsize=(8, 4.8))
    styles = ["-", "--", ":"]
    for i, m in enumerate(methods):
        for j, n in enumerate(counts):
            trials = [v for (mm, nn, _), v in curves.items() if mm == m and nn == n]
            if not trials:
                continue
            length = max(len(v) for v in trials)
            # A trial that ended early holds its last Max_weight.
            padded = np.array([v + [v[-1]] * (length - len(v)) for v in trials])
            it = np.arange(1, length + 1)
            c = method_colour(m, i)
            ax.plot(it, np.median(padded, axis=0), styles[j % 3], color=c,
                    label=f"{m}, {n} particles (median of {len(trials)})")
            ax.fill_between(it, np.percentile(padded, 25, axis=0),
                            np.percentile(padded, 75, axis=0), color=c, alpha=0.12)
    ax.axhline(0.99, color="gray", linewidth=0.8, linestyle="--")
    ax.set_xlabel("filter iteration")
    ax.set_ylabel("Max_weight (heaviest cluster)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("Max_weight against iteration (median, 25-75 % band)")
    fig.tight_layout()
    fig.savefig(out, dpi=110, metadata=PNG_META)
    plt.close(fig)


def markdown_table_to_html(md):
    out, in_table = [], False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= set("-: ") for c in cells):
                continue
            tag = "th" if not in_table else "td"
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<{tag}>{html.escape(c)}</{tag}>" for c in cells) + "</tr>")
        else:
            if in_table:
                out.append("</table>")
                in_table = False
            if line.strip():
                out.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        out.append("</table>")
    return "\n".join(out)


def embed_png(path):
    with open(path, "rb") as f:
        return "data:image/png;base64," + base64.b64encode(f.read()).decode("ascii")


def write_report(d, summary, command, seed):
    with open(os.path.join(d, "table1.md")) as f:
        table1 = f.read()
    head = ["method", "particles", "trials", "success_rate", "success_ci_low", "success_ci_high",
            "median_iterations", "median_time_to_convergence_s", "median_wall_time_s",
            "wrong_convergences"]
    rows = "\n".join("<tr>" + "".join(f"<td>{html.escape(r[h])}</td>" for h in head) + "</tr>"
                     for r in summary)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>semloc experiment</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}
table{{border-collapse:collapse;font-size:0.9em}}td,th{{border:1px solid #ccc;padding:3px 8px;
text-align:right}}code{{background:#f4f4f4;padding:2px 4px}}img{{max-width:100%}}</style>
</head><body>
<h1>semloc experiment</h1>
<p>Produced by <code>{html.escape(command)}</code> (seed {html.escape(str(seed))}).
Success and convergence follow the one definition in <code>localization/convergence.h</code>:
converged when the heaviest cluster holds at least 0.99 of the weight and is compact; success
when converged within 0.5 m and 0.35 rad of the truth and staying there.</p>
<h2>Success against particles (figure 13)</h2>
<img src="{embed_png(os.path.join(d, 'success_vs_particles.png'))}" alt="success vs particles">
<h2>Max_weight against iteration (figure 14)</h2>
<img src="{embed_png(os.path.join(d, 'convergence.png'))}" alt="convergence">
<h2>Table I</h2>
{markdown_table_to_html(table1)}
<h2>Summary (summary.csv)</h2>
<table><tr>{''.join(f'<th>{h}</th>' for h in head)}</tr>
{rows}
</table>
<p>Per-trial rows: <code>trials.csv</code>; Max_weight per iteration: <code>convergence.csv</code>.</p>
</body></html>
"""
    with open(os.path.join(d, "report.html"), "w") as f:
        f.write(page)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--command", default="")
    ap.add_argument("--seed", default="")
    a = ap.parse_args()
    summary = read_csv(os.path.join(a.dir, "summary.csv"))
    convergence = read_csv(os.path.join(a.dir, "convergence.csv"))
    if not summary:
        print("plot_experiment: summary.csv has no rows", file=sys.stderr)
        return 1
    plot_success(summary, os.path.join(a.dir, "success_vs_particles.png"))
    plot_convergence(convergence, summary, os.path.join(a.dir, "convergence.png"))
    write_report(a.dir, summary, a.command, a.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
