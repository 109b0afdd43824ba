#include "localization/scan_matcher.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "worlds/input_error.h"

namespace semloc {

namespace {

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Pose2 RelativePose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, NormalizeAngle(b.yaw_rad - a.yaw_rad)};
}

void CheckScanMatcherParams(const ScanMatcherParams& p, const std::string& source) {
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (!(std::isfinite(p.linear_window_m) && p.linear_window_m >= 0.0)) {
    fail("linear_window_m", "must be a finite distance >= 0");
  }
  if (!(std::isfinite(p.angular_window_rad) && p.angular_window_rad >= 0.0 &&
        p.angular_window_rad <= M_PI)) {
    fail("angular_window_rad", "must lie in [0, pi]");
  }
  if (!PositiveFinite(p.min_angular_step_rad)) fail("min_angular_step_rad", "must be > 0");
  if (p.coarse_block_cells < 1 || p.coarse_block_cells > 64) {
    fail("coarse_block_cells", "must lie in 1..64");
  }
  if (!PositiveFinite(p.field_sigma_m)) fail("field_sigma_m", "must be > 0");
  if (!(p.occupied_thresh > 0.0 && p.occupied_thresh < 1.0)) {
    fail("occupied_thresh", "must lie strictly between 0 and 1");
  }
  if (!PositiveFinite(p.max_range_m)) fail("max_range_m", "must be > 0");
  if (p.beam_stride < 1) fail("beam_stride", "must be at least 1");
  if (!PositiveFinite(p.prior_sigma_translation_m)) {
    fail("prior_sigma_translation_m", "must be > 0");
  }
  if (!PositiveFinite(p.prior_sigma_rotation_rad)) fail("prior_sigma_rotation_rad", "must be > 0");
  if (p.gn_max_iterations < 0) fail("gn_max_iterations", "must be >= 0");
  if (!(std::isfinite(p.gn_translation_weight) && p.gn_translation_weight >= 0.0)) {
    fail("gn_translation_weight", "must be a finite number >= 0");
  }
  if (!(std::isfinite(p.gn_rotation_weight) && p.gn_rotation_weight >= 0.0)) {
    fail("gn_rotation_weight", "must be a finite number >= 0");
  }
  if (!PositiveFinite(p.gn_prior_radius_m)) fail("gn_prior_radius_m", "must be > 0");
  if (!PositiveFinite(p.surface_radius_m)) fail("surface_radius_m", "must be > 0");
  if (!(std::isfinite(p.surface_half_length_m) && p.surface_half_length_m >= 0.0)) {
    fail("surface_half_length_m", "must be a finite distance >= 0");
  }
  if (!(p.surface_flatness >= 0.0 && p.surface_flatness <= 1.0)) {
    fail("surface_flatness", "must lie in [0, 1]");
  }
  if (!(std::isfinite(p.unobserved_reach_m) && p.unobserved_reach_m >= 0.0)) {
    fail("unobserved_reach_m", "must be a finite distance >= 0");
  }
}

ScanMatcher::ScanMatcher(const ScanMatcherParams& params) : params_(params) {}

void ScanMatcher::SetMap(const OccupancyGrid& map) {
  const int occupied_min = static_cast<int>(std::floor(100.0 * params_.occupied_thresh)) + 1;
  MapWindow window;
  window.origin = map.origin.Position();
  window.resolution_m = map.resolution_m;
  window.width = map.width;
  window.height = map.height;
  window.observed.resize(map.cells.size());
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const int8_t v = map.At(x, y);
      window.observed[map.Index(x, y)] = v >= 0 ? 1 : 0;
      if (v >= occupied_min) window.obstacles.push_back(map.CellCentre(x, y));
    }
  }
  SetMap(window);
}

void ScanMatcher::SetMap(const MapWindow& map) {
  width_ = map.width;
  height_ = map.height;
  resolution_m_ = map.resolution_m;
  origin_ = map.origin;
  obstacles_ = map.obstacles;
  observed_ = map.observed;
  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  nearest_.assign(n, -1);
  field_.assign(n, 0.0f);
  coarse_.assign(n, 0.0f);
  if (n == 0) return;

  // Per cell the obstacle point in it (one per occupied cell).
  cell_point_.assign(n, -1);
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const int cx = static_cast<int>(std::floor((obstacles_[k].x - origin_.x) / resolution_m_));
    const int cy = static_cast<int>(std::floor((obstacles_[k].y - origin_.y) / resolution_m_));
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) continue;
    cell_point_[static_cast<size_t>(cy) * static_cast<size_t>(width_) + static_cast<size_t>(cx)] =
        static_cast<int32_t>(k);
  }
  // The local surface at each point: the principal axes of the points within surface_radius_m.
  surfaces_.assign(obstacles_.size(), Surface{});
  const double radius = params_.surface_radius_m;
  const int rn = static_cast<int>(std::ceil(radius / resolution_m_));
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Vec2& p = obstacles_[k];
    Surface& sf = surfaces_[k];
    sf.centre = p;
    const int cx = static_cast<int>(std::floor((p.x - origin_.x) / resolution_m_));
    const int cy = static_cast<int>(std::floor((p.y - origin_.y) / resolution_m_));
    double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
    int count = 0;
    for (int y = std::max(0, cy - rn); y <= std::min(height_ - 1, cy + rn); ++y) {
      for (int x = std::max(0, cx - rn); x <= std::min(width_ - 1, cx + rn); ++x) {
        const int32_t j = cell_point_[static_cast<size_t>(y) * static_cast<size_t>(width_) +
                                      static_cast<size_t>(x)];
        if (j < 0) continue;
        const double dx = obstacles_[static_cast<size_t>(j)].x - p.x;
        const double dy = obstacles_[static_cast<size_t>(j)].y - p.y;
        if (dx * dx + dy * dy > radius * radius) continue;
        sx += dx;
        sy += dy;
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
        ++count;
      }
    }
    if (count < 3) continue;
    const double mx = sx / count, my = sy / count;
    const double a = sxx / count - mx * mx, b = sxy / count - mx * my, d = syy / count - my * my;
    const double half_gap = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
    const double major = 0.5 * (a + d) + half_gap, minor = 0.5 * (a + d) - half_gap;
    if (!(major > 0.0) || minor > params_.surface_flatness * major) continue;
    const double axis = 0.5 * std::atan2(2.0 * b, a - d);  // direction of the major axis
    sf.line = true;
    sf.centre = {p.x + mx, p.y + my};
    sf.normal = {-std::sin(axis), std::cos(axis)};
  }

  // Each point claims the cells within the field's reach that it is nearest to (in the
  // surface distance of SurfaceDistance2).
  const double sigma = params_.field_sigma_m;
  const double reach2 = 9.0 * sigma * sigma;
  const int reach =
      static_cast<int>(std::ceil((3.0 * sigma + params_.surface_half_length_m) / resolution_m_)) +
      1;
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Vec2& p = obstacles_[k];
    const int cx = static_cast<int>(std::floor((p.x - origin_.x) / resolution_m_));
    const int cy = static_cast<int>(std::floor((p.y - origin_.y) / resolution_m_));
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) continue;
    for (int y = std::max(0, cy - reach); y <= std::min(height_ - 1, cy + reach); ++y) {
      const double ey = origin_.y + (y + 0.5) * resolution_m_;
      for (int x = std::max(0, cx - reach); x <= std::min(width_ - 1, cx + reach); ++x) {
        const double ex = origin_.x + (x + 0.5) * resolution_m_;
        const size_t c =
            static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x);
        const double e2 = SurfaceDistance2(k, ex, ey, observed_[c] != 0, nullptr, nullptr);
        if (e2 < d2[c]) {
          d2[c] = e2;
          nearest_[c] = static_cast<int32_t>(k);
        }
      }
    }
  }
  const double k = -0.5 / (sigma * sigma);
  for (size_t c = 0; c < n; ++c) {
    if (d2[c] <= reach2) field_[c] = static_cast<float>(std::exp(k * d2[c]));
  }

  // Block maximum over [x, x + B) x [y, y + B), separably: rows, then columns.
  const int b = params_.coarse_block_cells;
  std::vector<float> rows(n, 0.0f);
  for (int y = 0; y < height_; ++y) {
    const size_t r = static_cast<size_t>(y) * static_cast<size_t>(width_);
    for (int x = 0; x < width_; ++x) {
      float m = 0.0f;
      for (int j = x; j < std::min(width_, x + b); ++j)
        m = std::max(m, field_[r + static_cast<size_t>(j)]);
      rows[r + static_cast<size_t>(x)] = m;
    }
  }
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      float m = 0.0f;
      for (int j = y; j < std::min(height_, y + b); ++j) {
        m = std::max(
            m, rows[static_cast<size_t>(j) * static_cast<size_t>(width_) + static_cast<size_t>(x)]);
      }
      coarse_[static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)] = m;
    }
  }
}

double ScanMatcher::WindowHalfSizeM(const LaserScan& scan) const {
  const double reach = std::min(params_.max_range_m, scan.range_max_m);
  return reach + params_.linear_window_m + 3.0 * params_.field_sigma_m +
         (params_.coarse_block_cells + 2) * resolution_m_;
}

void ScanMatcher::PrepareBeams(const LaserScan& scan) {
  points_.clear();
  farthest_m_ = 0.0;
  const size_t stride = static_cast<size_t>(params_.beam_stride);
  for (size_t i = 0; i < scan.ranges_m.size(); i += stride) {
    if (!scan.Valid(i)) continue;
    const double r = scan.ranges_m[i];
    if (r > params_.max_range_m) continue;
    const double a = scan.BeamAngle(i);
    points_.push_back(scan.sensor_pose.Transform({r * std::cos(a), r * std::sin(a)}));
    farthest_m_ = std::max(farthest_m_, points_.back().Norm());
  }
}

double ScanMatcher::SurfaceDistance2(size_t k, double wx, double wy, bool observed, double* hx,
                                     double* hy) const {
  const Surface& sf = surfaces_[k];
  const Vec2& p = obstacles_[k];
  const double reach = params_.unobserved_reach_m;
  if (!sf.line) {
    // An isolated point, a corner or the end of a thin object: the distance to the point, in
    // observed cells, or within unobserved_reach_m of the point (its own range noise, half
    // of which lies behind it, where no beam has been).
    const double e2 = (wx - p.x) * (wx - p.x) + (wy - p.y) * (wy - p.y);
    if (!observed && e2 > reach * reach) return std::numeric_limits<double>::infinity();
    if (hx != nullptr) {
      *hx = wx - p.x;
      *hy = wy - p.y;
    }
    return e2;
  }
  // A surface: the distance along the normal to the local line fit, flat along the surface
  // for surface_half_length_m either side of the point and Euclidean beyond. Beyond it by
  // more than unobserved_reach_m in never-observed space (a new stretch of wall past the
  // mapped part) nothing is matched.
  const Vec2 t{-sf.normal.y, sf.normal.x};
  const double dn = (wx - sf.centre.x) * sf.normal.x + (wy - sf.centre.y) * sf.normal.y;
  const double dt = (wx - p.x) * t.x + (wy - p.y) * t.y;
  const double excess = std::max(0.0, std::abs(dt) - params_.surface_half_length_m);
  if (excess > reach && !observed) return std::numeric_limits<double>::infinity();
  if (hx != nullptr) {
    const double e = dt < 0.0 ? -excess : excess;
    *hx = dn * sf.normal.x + e * t.x;
    *hy = dn * sf.normal.y + e * t.y;
  }
  return dn * dn + excess * excess;
}

double ScanMatcher::FieldAndGradient(double wx, double wy, double* dfdx, double* dfdy,
                                     Vec2* normal) const {
  if (dfdx != nullptr) *dfdx = *dfdy = 0.0;
  if (normal != nullptr) *normal = {0.0, 0.0};
  const int cx = static_cast<int>(std::floor((wx - origin_.x) / resolution_m_));
  const int cy = static_cast<int>(std::floor((wy - origin_.y) / resolution_m_));
  if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) return 0.0;
  const bool observed =
      observed_[static_cast<size_t>(cy) * static_cast<size_t>(width_) + static_cast<size_t>(cx)] !=
      0;
  const double sigma2 = params_.field_sigma_m * params_.field_sigma_m;
  double best = 9.0 * sigma2, hx = 0.0, hy = 0.0;
  bool found = false;
  int32_t best_k = -1;
  int32_t tried[9];
  int n_tried = 0;
  for (int y = cy - 1; y <= cy + 1; ++y) {
    if (y < 0 || y >= height_) continue;
    for (int x = cx - 1; x <= cx + 1; ++x) {
      if (x < 0 || x >= width_) continue;
      const int32_t k =
          nearest_[static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)];
      if (k < 0 || std::find(tried, tried + n_tried, k) != tried + n_tried) continue;
      tried[n_tried++] = k;
      double gx = 0.0, gy = 0.0;
      const double d2 = SurfaceDistance2(static_cast<size_t>(k), wx, wy, observed,
                                         dfdx != nullptr ? &gx : nullptr, &gy);
      if (d2 < best) {
        best = d2;
        hx = gx;
        hy = gy;
        found = true;
        best_k = k;
      }
    }
  }
  if (!found) return 0.0;
  const double m = std::exp(-0.5 * best / sigma2);
  if (normal != nullptr) {
    // The distance is along the normal alone when the end point lies beside the surface.
    const Surface& sf = surfaces_[static_cast<size_t>(best_k)];
    if (sf.line) {
      const Vec2& p = obstacles_[static_cast<size_t>(best_k)];
      const double dt = (wx - p.x) * -sf.normal.y + (wy - p.y) * sf.normal.x;
      if (std::abs(dt) <= params_.surface_half_length_m) *normal = sf.normal;
    }
  }
  if (dfdx != nullptr) {
    *dfdx = -m * hx / sigma2;
    *dfdy = -m * hy / sigma2;
  }
  return m;
}

double ScanMatcher::FieldAt(const Vec2& p) const {
  return FieldAndGradient(p.x, p.y, nullptr, nullptr);
}

double ScanMatcher::MeanField(const Pose2& pose) const {
  if (points_.empty()) return 0.0;
  double sum = 0.0;
  for (const Vec2& q : points_) {
    const Vec2 w = pose.Transform(q);
    sum += FieldAndGradient(w.x, w.y, nullptr, nullptr);
  }
  return sum / static_cast<double>(points_.size());
}

double ScanMatcher::Score(const LaserScan& scan, const Pose2& pose) {
  PrepareBeams(scan);
  return MeanField(pose);
}

ScanMatchResult ScanMatcher::Match(const LaserScan& scan, const Pose2& guess) {
  PrepareBeams(scan);
  ScanMatchResult result;
  result.pose = guess;
  result.correlative_pose = guess;
  result.beams = static_cast<int>(points_.size());
  if (points_.empty() || field_.empty()) return result;

  // Olson 2009 IV-A: the farthest end point moves by about one cell per angular step.
  const double far_m = std::max(farthest_m_, resolution_m_);
  const double ratio = std::min(1.0, resolution_m_ * resolution_m_ / (2.0 * far_m * far_m));
  const double step_rad = std::max(params_.min_angular_step_rad, 0.5 * std::acos(1.0 - ratio));
  const int na = static_cast<int>(std::ceil(params_.angular_window_rad / step_rad));
  const int nl = static_cast<int>(std::ceil(params_.linear_window_m / resolution_m_));
  const int angles = 2 * na + 1;
  const size_t n = points_.size();
  const float inv_n = 1.0f / static_cast<float>(n);

  // The end points' cells for every rotation, translated by the guess.
  cells_.resize(static_cast<size_t>(angles) * n * 2);
  for (int k = 0; k < angles; ++k) {
    const double yaw = guess.yaw_rad + (k - na) * step_rad;
    const double c = std::cos(yaw), s = std::sin(yaw);
    int* out = &cells_[static_cast<size_t>(k) * n * 2];
    for (size_t i = 0; i < n; ++i) {
      const double wx = guess.x + c * points_[i].x - s * points_[i].y;
      const double wy = guess.y + s * points_[i].x + c * points_[i].y;
      out[2 * i] = static_cast<int>(std::floor((wx - origin_.x) / resolution_m_));
      out[2 * i + 1] = static_cast<int>(std::floor((wy - origin_.y) / resolution_m_));
    }
  }
  // The prior, exp(-(d_t^2 / 2 sigma_t^2 + d_r^2 / 2 sigma_r^2)), from its two exponents.
  const double kt = 0.5 * (resolution_m_ / params_.prior_sigma_translation_m) *
                    (resolution_m_ / params_.prior_sigma_translation_m);
  const double kr = 0.5 * (step_rad / params_.prior_sigma_rotation_rad) *
                    (step_rad / params_.prior_sigma_rotation_rad);
  auto prior = [&](int k, int dx, int dy) {
    const int dk = k - na;
    return static_cast<float>(std::exp(-kt * (dx * dx + dy * dy) - kr * dk * dk));
  };
  auto score = [&](const std::vector<float>& table, int k, int dx, int dy) {
    const int* c = &cells_[static_cast<size_t>(k) * n * 2];
    float sum = 0.0f;
    for (size_t i = 0; i < n; ++i) sum += Lookup(table, c[2 * i] + dx, c[2 * i + 1] + dy);
    return sum * inv_n;
  };

  // Low resolution: one candidate per rotation and block of b x b translations, scored by
  // the block-maximum field and the largest prior in the block (an upper bound of all).
  const int b = params_.coarse_block_cells;
  auto nearest_to_zero = [](int lo, int hi) { return lo > 0 ? lo : (hi < 0 ? hi : 0); };
  candidates_.clear();
  for (int k = 0; k < angles; ++k) {
    for (int dy = -nl; dy <= nl; dy += b) {
      for (int dx = -nl; dx <= nl; dx += b) {
        const int px = nearest_to_zero(dx, std::min(dx + b - 1, nl));
        const int py = nearest_to_zero(dy, std::min(dy + b - 1, nl));
        candidates_.push_back({score(coarse_, k, dx, dy) * prior(k, px, py), k, dx, dy});
      }
    }
  }
  // Best first; ties in a fixed order so that the result never depends on the sort.
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& c) {
    if (a.score != c.score) return a.score > c.score;
    if (a.angle != c.angle) return a.angle < c.angle;
    if (a.dy != c.dy) return a.dy < c.dy;
    return a.dx < c.dx;
  });
  float best = -1.0f;
  Candidate best_c{0.0f, na, 0, 0};
  for (const Candidate& coarse : candidates_) {
    if (coarse.score <= best) break;  // no pose in this block or any later one can win
    for (int dy = coarse.dy; dy <= std::min(coarse.dy + b - 1, nl); ++dy) {
      for (int dx = coarse.dx; dx <= std::min(coarse.dx + b - 1, nl); ++dx) {
        const float s = score(field_, coarse.angle, dx, dy) * prior(coarse.angle, dx, dy);
        if (s > best) {
          best = s;
          best_c = {s, coarse.angle, dx, dy};
        }
      }
    }
  }
  if (!(best > 0.0f)) return result;  // no end point near any obstacle: keep the guess
  result.correlative_pose = {guess.x + best_c.dx * resolution_m_,
                             guess.y + best_c.dy * resolution_m_,
                             NormalizeAngle(guess.yaw_rad + (best_c.angle - na) * step_rad)};
  result.correlative_score = best;
  result.pose = result.correlative_pose;
  if (params_.refine) Refine(guess, &result);
  result.score = MeanField(result.pose);
  return result;
}

void ScanMatcher::Refine(const Pose2& anchor, ScanMatchResult* result) const {
  const double inv_n = 1.0 / static_cast<double>(points_.size());
  // The prior q = w_t |t - t_g|^2 + w_r (theta - theta_g)^2 enters through the Welsch loss
  // rho(q) = c (1 - exp(-q / c)), c = w_t r^2: quadratic near the guess, bounded beyond r, so
  // a scan that puts the pose far from the guess is not pulled back. Iteratively reweighted:
  // each Gauss-Newton step weighs the prior by rho'(q) = exp(-q / c). With w_t = 0 the prior
  // is the plain quadratic w_r term.
  const double wt = params_.gn_translation_weight, wr = params_.gn_rotation_weight;
  const double c_welsch = wt * params_.gn_prior_radius_m * params_.gn_prior_radius_m;
  auto prior_q = [&](const Pose2& p) {
    const double dx = p.x - anchor.x, dy = p.y - anchor.y;
    const double dr = NormalizeAngle(p.yaw_rad - anchor.yaw_rad);
    return wt * (dx * dx + dy * dy) + wr * dr * dr;
  };
  auto prior_weight = [&](const Pose2& p) {
    return c_welsch > 0.0 ? std::exp(-prior_q(p) / c_welsch) : 1.0;
  };
  // The data term: the mean of 1 - M(S_i), the Welsch loss of the surface distances (the
  // field is exp(-d^2 / 2 sigma^2)), quadratic in d near the surfaces so that the scan, not
  // the prior, sets the pose there. (Hector SLAM's sum of (1 - M)^2 is quartic in d near its
  // minimum, so flat that the weak yaw prior alone pulled the pose 0.005-0.01 rad towards
  // the guess, always the same way while the odometry's yaw scale is off.)
  const double sigma2 = params_.field_sigma_m * params_.field_sigma_m;
  auto cost = [&](const Pose2& p) {
    double sum = 0.0;
    for (const Vec2& q : points_) {
      const Vec2 w = p.Transform(q);
      sum += 1.0 - FieldAndGradient(w.x, w.y, nullptr, nullptr);
    }
    const double q = prior_q(p);
    return sum * inv_n + (c_welsch > 0.0 ? c_welsch * (1.0 - std::exp(-q / c_welsch)) : q);
  };

  // Gauss-Newton descent from `start`; returns the pose, its cost and the iterations.
  struct Descent {
    Pose2 pose;
    double cost;
    int iterations;
  };
  auto descend = [&](const Pose2& start) {
    Descent d{start, cost(start), 0};
    for (int it = 0; it < params_.gn_max_iterations; ++it) {
      // Iteratively reweighted least squares on the surface distances: with the weights
      // M_i / sigma^2 held, 1 - M_i is (M_i / 2 sigma^2) d_i^2; g is the exact gradient
      // -sum grad M * dS/dxi, H the Gauss-Newton matrix of d_i along the surface normal (both
      // axes for a point), dS/dtheta = (-s x - c y, c x - s y).
      const Pose2& pose = d.pose;
      const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      for (const Vec2& q : points_) {
        const double wx = pose.x + c * q.x - s * q.y, wy = pose.y + s * q.x + c * q.y;
        double gx, gy;
        Vec2 normal;
        const double m = FieldAndGradient(wx, wy, &gx, &gy, &normal);
        if (!(m > 0.0)) continue;
        const Eigen::Vector3d jx(1.0, 0.0, -s * q.x - c * q.y);
        const Eigen::Vector3d jy(0.0, 1.0, c * q.x - s * q.y);
        g.noalias() -= gx * jx + gy * jy;
        const double weight = m / sigma2;
        if (normal.x != 0.0 || normal.y != 0.0) {
          const Eigen::Vector3d a = normal.x * jx + normal.y * jy;
          h.noalias() += weight * a * a.transpose();
        } else {
          h.noalias() += weight * (jx * jx.transpose() + jy * jy.transpose());
        }
      }
      h *= inv_n;
      g *= inv_n;
      // The prior rho(q): gradient rho'(q) grad q, with rho'(q) = exp(-q / c).
      const double w = 2.0 * prior_weight(pose);
      h(0, 0) += w * wt;
      h(1, 1) += w * wt;
      h(2, 2) += w * wr;
      g(0) += w * wt * (pose.x - anchor.x);
      g(1) += w * wt * (pose.y - anchor.y);
      g(2) += w * wr * NormalizeAngle(pose.yaw_rad - anchor.yaw_rad);
      if (h.determinant() <= 1e-12) break;
      Eigen::Vector3d delta = -h.ldlt().solve(g);
      bool improved = false;
      for (int halving = 0; halving < 4 && !improved; ++halving) {
        const Pose2 next{pose.x + delta(0), pose.y + delta(1),
                         NormalizeAngle(pose.yaw_rad + delta(2))};
        const double next_cost = cost(next);
        if (next_cost < d.cost) {
          d.pose = next;
          d.cost = next_cost;
          improved = true;
        } else {
          delta *= 0.5;
        }
      }
      d.iterations = it + 1;
      if (!improved) break;
      if (std::hypot(delta(0), delta(1)) < 1e-4 && std::abs(delta(2)) < 1e-4) break;
    }
    return d;
  };

  const Descent d = descend(result->correlative_pose);
  result->pose = d.pose;
  result->gn_iterations = d.iterations;
}

// --- ScanMatchedMapping ---------------------------------------------------------------------

void CheckScanMatchedMappingParams(const ScanMatchedMappingParams& p, const std::string& source) {
  CheckOccupancyMapperParams(p.mapper, source);
  CheckScanMatcherParams(p.matcher, source);
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (!(std::isfinite(p.min_travel_m) && p.min_travel_m >= 0.0)) {
    fail("min_travel_m", "must be a finite distance >= 0");
  }
  if (!(std::isfinite(p.min_rotation_rad) && p.min_rotation_rad >= 0.0)) {
    fail("min_rotation_rad", "must be a finite angle >= 0");
  }
  if (!(p.min_score >= 0.0 && p.min_score <= 1.0)) fail("min_score", "must lie in [0, 1]");
}

ScanMatchedMapping::ScanMatchedMapping(const ScanMatchedMappingParams& params,
                                       const Pose2& odom_origin)
    : params_(params),
      mapper_(params.mapper),
      matcher_(params.matcher),
      odom_origin_(odom_origin),
      last_pose_(odom_origin) {}

Pose2 ScanMatchedMapping::CurrentPose() const {
  if (!started_) return odom_origin_.Compose(latest_odom_);
  return last_pose_.Compose(RelativePose(last_odom_, latest_odom_));
}

bool ScanMatchedMapping::AddScan(const OdometryReading& odometry, const LaserScan& scan) {
  latest_odom_ = odometry.pose;
  MappedScan mapped;
  mapped.stamp_s = scan.stamp_s;
  mapped.odom_pose = odometry.pose;
  if (!started_) {
    started_ = true;
    mapped.pose = odom_origin_.Compose(odometry.pose);
  } else {
    const Pose2 delta = RelativePose(last_odom_, odometry.pose);
    if (std::hypot(delta.x, delta.y) < params_.min_travel_m &&
        std::abs(delta.yaw_rad) < params_.min_rotation_rad) {
      return false;
    }
    const Pose2 guess = last_pose_.Compose(delta);
    mapped.pose = guess;
    if (params_.scan_matching) {
      const auto t0 = std::chrono::steady_clock::now();
      const double half = matcher_.WindowHalfSizeM(scan);
      Aabb window;
      window.Extend(Vec2{guess.x - half, guess.y - half});
      window.Extend(Vec2{guess.x + half, guess.y + half});
      mapper_.ExtractWindow(window, params_.matcher.occupied_thresh, &window_);
      matcher_.SetMap(window_);
      const ScanMatchResult m = matcher_.Match(scan, guess);
      mapped.score = m.score;
      if (m.beams > 0 && m.score >= params_.min_score) {
        mapped.pose = m.pose;
        mapped.matched = true;
      }
      match_s_ += SecondsSince(t0);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  mapper_.Integrate(scan, mapped.pose);
  integrate_s_ += SecondsSince(t0);
  last_pose_ = mapped.pose;
  last_odom_ = odometry.pose;
  trajectory_.push_back(mapped);
  if (params_.keep_scans) scans_.push_back(scan);
  return true;
}

void ScanMatchedMapping::SetPoses(const std::vector<Pose2>& poses) {
  if (!params_.keep_scans || scans_.size() != trajectory_.size() ||
      poses.size() != trajectory_.size()) {
    throw std::logic_error("ScanMatchedMapping::SetPoses needs keep_scans and one pose per scan");
  }
  const auto t0 = std::chrono::steady_clock::now();
  mapper_ = OccupancyMapper(params_.mapper);
  for (size_t i = 0; i < poses.size(); ++i) {
    trajectory_[i].pose = poses[i];
    mapper_.Integrate(scans_[i], poses[i]);
  }
  if (!poses.empty()) last_pose_ = poses.back();
  integrate_s_ += SecondsSince(t0);
}

}  // namespace semloc
