#include "localization/footprint_fit.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace semloc {

namespace {

struct AxisRange {
  double lo = 1e300, hi = -1e300;
  void Extend(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
};

// The best placement of an extent_u x extent_v rectangle on cells given in (u, v).
struct Placement {
  double coverage = -1.0;  // covered weight
  Vec2 centre_uv;
};

Placement BestPlacement(const std::vector<Vec2>& uv, const std::vector<double>& w, double extent_u,
                        double extent_v, const Vec2& view_uv, double view_norm, bool see_through,
                        const FootprintFitParams& p) {
  AxisRange ru, rv;
  for (const Vec2& q : uv) {
    ru.Extend(q.x);
    rv.Extend(q.y);
  }
  const double cell = p.cell_m;
  const int na = std::max(1, static_cast<int>(std::lround(extent_u / cell)));
  const int nb = std::max(1, static_cast<int>(std::lround(extent_v / cell)));
  // Bins cover the cells plus a rectangle's extent on each side.
  const double u0 = ru.lo - (na + 1) * cell, v0 = rv.lo - (nb + 1) * cell;
  const int nu = static_cast<int>(std::ceil((ru.hi - u0) / cell)) + na + 2;
  const int nv = static_cast<int>(std::ceil((rv.hi - v0) / cell)) + nb + 2;
  // Summed-area table S[(i)(nv+1) + j] = weight in bins [0, i) x [0, j).
  std::vector<double> sat(static_cast<size_t>(nu + 1) * (nv + 1), 0.0);
  auto at = [&](int i, int j) -> double& { return sat[static_cast<size_t>(i) * (nv + 1) + j]; };
  for (size_t k = 0; k < uv.size(); ++k) {
    const int i = std::clamp(static_cast<int>(std::floor((uv[k].x - u0) / cell)), 0, nu - 1);
    const int j = std::clamp(static_cast<int>(std::floor((uv[k].y - v0) / cell)), 0, nv - 1);
    at(i + 1, j + 1) += w[k];
  }
  for (int i = 1; i <= nu; ++i) {
    for (int j = 1; j <= nv; ++j) at(i, j) += at(i - 1, j) + at(i, j - 1) - at(i - 1, j - 1);
  }
  auto covered = [&](int i, int j) {
    return at(i + na, j + nb) - at(i, j + nb) - at(i + na, j) + at(i, j);
  };
  double best = 0.0;
  for (int i = 0; i + na <= nu; ++i) {
    for (int j = 0; j + nb <= nv; ++j) best = std::max(best, covered(i, j));
  }
  // The plateau: away from the viewer when the view tells, else its middle.
  const bool directed = view_norm >= p.min_view;
  const Vec2 dir = directed ? view_uv * (1.0 / view_norm) : Vec2{};
  Vec2 sum;
  int count = 0;
  double best_score = 1e300;
  Vec2 best_centre;
  // An object seen through: every kept cell is its own, so only the placements covering them
  // all (a plateau when the evidence is shorter than the grown footprint).
  const double plateau = see_through ? 1.0 - 1e-9 : p.plateau_fraction;
  for (int i = 0; i + na <= nu; ++i) {
    for (int j = 0; j + nb <= nv; ++j) {
      if (covered(i, j) < plateau * best) continue;
      const Vec2 c{u0 + (i + 0.5 * na) * cell, v0 + (j + 0.5 * nb) * cell};
      sum = sum + c;
      ++count;
      const double score = c.Dot(dir);  // smallest: farthest from the viewer
      if (directed && score < best_score) {
        best_score = score;
        best_centre = c;
      }
    }
  }
  Placement out;
  out.coverage = best;
  out.centre_uv = directed ? best_centre : sum * (1.0 / std::max(count, 1));
  return out;
}

// The weighted quantile q of values.
double Quantile(std::vector<std::pair<double, double>> vw, double q) {
  std::sort(vw.begin(), vw.end());
  double total = 0.0;
  for (const auto& e : vw) total += e.second;
  double acc = 0.0;
  for (const auto& e : vw) {
    acc += e.second;
    if (acc >= q * total) return e.first;
  }
  return vw.empty() ? 0.0 : vw.back().first;
}

}  // namespace

double SharpestOrientation(const std::vector<WeightedCell>& cells, double bin_m, double step_rad) {
  if (cells.empty()) return 0.0;
  double best_angle = 0.0, best = -1.0;
  std::vector<double> bins;
  const int steps = std::max(1, static_cast<int>(std::lround(0.5 * M_PI / step_rad)));
  for (int k = 0; k < steps; ++k) {
    const double a = k * (0.5 * M_PI / steps);
    const double c = std::cos(a), s = std::sin(a);
    double sharpness = 0.0;
    for (const Vec2 axis : {Vec2{c, s}, Vec2{-s, c}}) {
      AxisRange r;
      for (const WeightedCell& q : cells) r.Extend(q.centre.Dot(axis));
      bins.assign(static_cast<size_t>((r.hi - r.lo) / bin_m) + 3, 0.0);
      for (const WeightedCell& q : cells) {
        // Linear binning: the sharpness then peaks where a face is exactly along the axis,
        // not anywhere within a bin's width of it.
        const double x = (q.centre.Dot(axis) - r.lo) / bin_m;
        const size_t b = static_cast<size_t>(x);
        const double f = x - static_cast<double>(b);
        bins[b] += (1.0 - f) * q.weight;
        bins[b + 1] += f * q.weight;
      }
      for (double b : bins) sharpness += b * b;
    }
    if (sharpness > best * (1.0 + 1e-9)) {
      best = sharpness;
      best_angle = a;
    }
  }
  return best_angle;
}

namespace {

FootprintFit FitAtAngle(const std::vector<WeightedCell>& cells, double big, double small,
                        const Vec2& view, double theta, bool see_through,
                        const FootprintFitParams& p) {
  FootprintFit fit;
  const Vec2 u{std::cos(theta), std::sin(theta)}, v{-std::sin(theta), std::cos(theta)};
  std::vector<Vec2> uv;
  std::vector<double> w;
  double total = 0.0;
  std::vector<std::pair<double, double>> pu, pv;
  for (const WeightedCell& q : cells) {
    uv.push_back({q.centre.Dot(u), q.centre.Dot(v)});
    w.push_back(q.weight);
    total += q.weight;
    pu.emplace_back(uv.back().x, q.weight);
    pv.emplace_back(uv.back().y, q.weight);
  }
  if (total <= 0.0) return fit;
  const Vec2 view_uv{view.Dot(u), view.Dot(v)};
  const double view_norm = view.Norm();
  const double m2 = 2.0 * p.margin_m;
  const Placement long_u =
      BestPlacement(uv, w, big + m2, small + m2, view_uv, view_norm, see_through, p);
  const Placement long_v =
      BestPlacement(uv, w, small + m2, big + m2, view_uv, view_norm, see_through, p);
  bool use_u = long_u.coverage >= long_v.coverage;
  const double best = std::max(long_u.coverage, long_v.coverage);
  if (std::abs(long_u.coverage - long_v.coverage) <= p.assignment_tie * best) {
    // Both assignments explain the cells (a face shorter than either side): the longer
    // observed span is the side whose standard length it is nearer to.
    const double su = Quantile(pu, 0.95) - Quantile(pu, 0.05) + p.cell_m;
    const double sv = Quantile(pv, 0.95) - Quantile(pv, 0.05) + p.cell_m;
    const double span = std::max(su, sv);
    const bool span_is_big = std::abs(span - big) < std::abs(span - small);
    use_u = (su >= sv) == span_is_big;
  }
  const Placement& chosen = use_u ? long_u : long_v;
  fit.coverage = chosen.coverage / total;
  fit.ok = fit.coverage >= p.min_coverage;
  // The cells inside the chosen (grown) placement are the object's. Along each axis the
  // footprint spans their robust extent when that is as long as the standard side; a shorter
  // extent is the near part of the object: the footprint starts at the edge facing the
  // viewpoints and extends away from them (or is centred on it when the view cannot tell).
  const double extent_u = (use_u ? big : small), extent_v = (use_u ? small : big);
  const double half_u = 0.5 * (extent_u + m2), half_v = 0.5 * (extent_v + m2);
  std::vector<std::pair<double, double>> in_u, in_v;
  for (size_t k = 0; k < uv.size(); ++k) {
    if (std::abs(uv[k].x - chosen.centre_uv.x) > half_u ||
        std::abs(uv[k].y - chosen.centre_uv.y) > half_v) {
      continue;
    }
    in_u.emplace_back(uv[k].x, w[k]);
    in_v.emplace_back(uv[k].y, w[k]);
  }
  auto place = [&](std::vector<std::pair<double, double>>& values, double extent, double view_c,
                   double fallback) {
    if (values.empty()) return fallback;
    if (see_through) {  // centred on the evidence's full extent
      AxisRange r;
      for (const auto& e : values) r.Extend(e.first);
      return 0.5 * (r.lo + r.hi);
    }
    const double lo = Quantile(values, p.edge_quantile) - 0.5 * p.cell_m;
    const double hi = Quantile(values, 1.0 - p.edge_quantile) + 0.5 * p.cell_m;
    if (std::abs(view_c) < p.min_view) return 0.5 * (lo + hi);  // seen from both ends
    // Seen across the whole side: centred on the evidence.
    const double span =
        Quantile(values, 1.0 - p.span_quantile) - Quantile(values, p.span_quantile) + p.cell_m;
    if (span >= extent - p.margin_m || std::abs(view_c) < p.face_min_view) {
      return 0.5 * (lo + hi);
    }
    // Shorter evidence is the near face, smeared by depth noise to both sides of it: from the
    // viewer's side, the band of rows holding at least face_row_fraction of the heaviest
    // row; its weighted mean is the surface and the footprint lies behind it.
    double first = 1e300;
    for (const auto& e : values) first = std::min(first, e.first);
    std::vector<double> rows;
    for (const auto& e : values) {
      const size_t r = static_cast<size_t>(std::floor((e.first - first) / p.cell_m + 0.5));
      if (rows.size() <= r) rows.resize(r + 1, 0.0);
      rows[r] += e.second;
    }
    const double heaviest = *std::max_element(rows.begin(), rows.end());
    const size_t n = rows.size();
    auto row_at = [&](size_t k) { return view_c > 0.0 ? n - 1 - k : k; };  // k-th from viewer
    size_t k = 0;
    while (k < n && rows[row_at(k)] < p.face_row_fraction * heaviest) ++k;
    double sum = 0.0, moment = 0.0;
    for (; k < n && rows[row_at(k)] >= p.face_row_fraction * heaviest; ++k) {
      sum += rows[row_at(k)];
      moment += rows[row_at(k)] * (first + static_cast<double>(row_at(k)) * p.cell_m);
    }
    if (sum <= 0.0) return fallback;
    return moment / sum + (view_c > 0.0 ? -0.5 : 0.5) * extent;
  };
  const double cu = place(in_u, extent_u, view_uv.x, chosen.centre_uv.x);
  const double cv = place(in_v, extent_v, view_uv.y, chosen.centre_uv.y);
  fit.centre = u * cu + v * cv;
  fit.yaw_rad = use_u ? theta : theta + 0.5 * M_PI;
  fit.length_m = big;
  fit.width_m = small;
  return fit;
}

}  // namespace

FootprintFit FitStandardFootprint(const std::vector<WeightedCell>& cells, const Vec2& standard,
                                  const Vec2& view, const FootprintFitParams& p, bool see_through) {
  const double big = std::max(standard.x, standard.y), small = std::min(standard.x, standard.y);
  if (cells.empty() || small <= 0.0) return {};
  // Two candidate orientations: the sharpest projections (faces: robust to scattered bleed)
  // and the minimum-area rectangle (filled areas, such as a table's underside, whose cells
  // on the axis-aligned lattice would make any object look axis-aligned to the first).
  const FootprintFit sharp =
      FitAtAngle(cells, big, small, view, SharpestOrientation(cells, p.cell_m, p.angle_step_rad),
                 see_through, p);
  if (cells.size() < 3) return sharp;
  std::vector<cv::Point2f> pts;
  for (const WeightedCell& q : cells) {
    pts.emplace_back(static_cast<float>(q.centre.x), static_cast<float>(q.centre.y));
  }
  const double rect_angle =
      std::fmod(cv::minAreaRect(pts).angle * M_PI / 180.0 + 2.0 * M_PI, 0.5 * M_PI);
  const FootprintFit rect = FitAtAngle(cells, big, small, view, rect_angle, see_through, p);
  return rect.coverage > sharp.coverage + p.orientation_switch ? rect : sharp;
}

}  // namespace semloc
