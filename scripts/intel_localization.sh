#!/usr/bin/env bash
# Global localization on the real Intel Research Lab log (CARMEN, corrected poses): builds the
# map from the corrected poses, then runs `semloc localize --log` from 20 start scans evenly
# spaced along the log (every 30th scan from 0 to 570, so that at least 340 scans follow each
# start; each trial runs MAX_ITERATIONS filter updates, 300: at least 130 m of driving) and
# prints one line per start and the success rate and median iterations to convergence. Odometry: the corrected-pose increments corrupted by
# the odometry motion model with alpha1..4 = ODOM_ALPHA (variance factors, Probabilistic
# Robotics table 5.6).
#
#   scripts/intel_localization.sh [SEMLOC] [OUTDIR]
#   environment: PARTICLES (10000), PARAMS (AMCL YAML, default scripts/intel_amcl.yaml),
#                ODOM_ALPHA (0.02), SEED (1), MAX_ITERATIONS (300), LOG (the Intel log)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
semloc="${1:-$here/../build/apps/semloc}"
out="${2:-$(mktemp -d)}"
log="${LOG:-/work/shared/data/carmen/intel-corrected.log.gz}"
particles="${PARTICLES:-10000}"
params="${PARAMS:-$here/intel_amcl.yaml}"
odom_alpha="${ODOM_ALPHA:-0.02}"
seed="${SEED:-1}"
max_iterations="${MAX_ITERATIONS:-300}"

mkdir -p "$out"
"$semloc" map build --log "$log" --poses ground-truth -o "$out/map" >&2
echo "start_scan success converged converged_iteration final_error_m wall_time_s"
for i in $(seq 0 19); do
  k=$((i * 30))
  "$semloc" localize --log "$log" --map "$out/map" --method amcl --particles "$particles" \
    --params "$params" --odom-alpha "$odom_alpha" --seed "$seed" \
    --max-iterations "$max_iterations" --start-scan "$k" --report "$out/start_$k.json" 2>/dev/null
  python3 - "$out/start_$k.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(r["start_scan"], int(r["success"]), int(r["converged"]), r["converged_iteration"],
      round(r["final_error_m"], 3), round(r["wall_time_s"], 2))
PY
done | tee "$out/starts.txt"
python3 - "$out/starts.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
ok = [r for r in rows if r[1] == "1"]
conv = [r for r in rows if r[2] == "1"]
print(f"success {len(ok)}/{len(rows)}; converged {len(conv)}/{len(rows)}; median "
      f"iterations to convergence (successes) "
      f"{statistics.median(int(r[3]) for r in ok) if ok else 'n/a'}")
PY
