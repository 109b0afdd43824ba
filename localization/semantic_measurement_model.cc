#include "localization/semantic_measurement_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace semloc {

namespace {

constexpr double kExplainedSigmas = 2.5;  // a detection within 2.5 sigma explains a landmark

// Keeps the part of the convex polygon p[0..n) on the side s(q) <= 0 of a line through the
// origin (Sutherland-Hodgman, one edge); returns the new vertex count (at most n + 1).
int ClipHalfPlane(const Vec2* p, int n, double a, double b, Vec2* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % n];
    const double su = a * u.x + b * u.y, sv = a * v.x + b * v.y;
    if (su <= 0.0) out[m++] = u;
    if ((su < 0.0 && sv > 0.0) || (su > 0.0 && sv < 0.0)) {
      const double t = su / (su - sv);
      out[m++] = u + (v - u) * t;
    }
  }
  return m;
}

// Distance from the origin to the convex polygon p[0..n) (0 when the origin is inside).
double DistanceFromOrigin(const Vec2* p, int n) {
  double best = INFINITY;
  bool inside = true;
  const double orientation = SignedArea(std::span<const Vec2>(p, static_cast<size_t>(n)));
  for (int i = 0; i < n; ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % n];
    const Vec2 e = b - a;
    // The origin is left of every edge of a counter-clockwise polygon when inside.
    if ((e.x * -a.y - e.y * -a.x) * orientation < 0.0) inside = false;
    const double len2 = e.x * e.x + e.y * e.y;
    const double t = len2 > 0.0 ? std::clamp(-(a.x * e.x + a.y * e.y) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + e * t).Norm());
  }
  return inside ? 0.0 : best;
}

}  // namespace

SemanticMeasurementModel::VisiblePart SemanticMeasurementModel::Visible(const Landmark& l,
                                                                        const Pose2& x,
                                                                        double cos_yaw,
                                                                        double sin_yaw) const {
  const double dx = l.centroid.x - x.x, dy = l.centroid.y - x.y;
  const Vec2 c{cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy};
  const double hl = 0.5 * l.length_m, hw = 0.5 * l.width_m;
  const double yaw = l.yaw_rad - x.yaw_rad;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  // The whole footprint: its centroid, and its distance from the camera (the camera in the
  // footprint's own axes: how far outside the rectangle it stands along each).
  const double px = -(cy * c.x + sy * c.y), py = -(-sy * c.x + cy * c.y);
  const VisiblePart whole{
      c, std::hypot(std::max(std::abs(px) - hl, 0.0), std::max(std::abs(py) - hw, 0.0))};
  const double radius = std::hypot(hl, hw), d = c.Norm();
  const double f = params_.fov_half_rad, depth = params_.max_range_m;
  const double min_depth = params_.min_range_m;
  if (radius <= 0.0) return whole;
  // Within the footprint's circumscribed circle (close to a large object, or over it) the
  // angular test below does not hold: clip in any case. The footprint's centroid can then
  // lie far off the camera's axis (a sofa seen from 0.2 m in front of one of its ends).
  const bool near = d <= radius;
  const double b = std::abs(std::atan2(c.y, c.x));
  const double spread = near ? M_PI : std::asin(radius / d);
  if (b - spread >= f || c.x - radius >= depth) return whole;  // wholly out of view
  // Cut by an edge of the field of view, or by the depth range (a depth camera measures
  // depth along its axis: x here), outside which it returns no points.
  const bool cut_by_edge = near || b + spread > f;
  const bool cut_by_depth = c.x + radius > depth;
  const bool cut_by_min_depth = min_depth > 0.0 && c.x - radius < min_depth;
  if (!cut_by_edge && !cut_by_depth && !cut_by_min_depth) return whole;
  // The part of the footprint inside.
  const Vec2 u{cy, sy}, v{-u.y, u.x};
  Vec2 poly[4] = {c + u * hl + v * hw, c - u * hl + v * hw, c - u * hl - v * hw,
                  c + u * hl - v * hw};
  Vec2 tmp[10], clipped[10];
  int n = 4;
  std::copy(poly, poly + 4, clipped);
  if (cut_by_edge) {
    const double cf = std::cos(f), sf = std::sin(f);
    n = ClipHalfPlane(clipped, n, -sf, cf, tmp);   // bearing <= +f
    n = ClipHalfPlane(tmp, n, -sf, -cf, clipped);  // bearing >= -f
  }
  // x <= depth and x >= min_depth: shift the line to the origin, clip, shift back.
  if (cut_by_depth && n >= 3) {
    for (int i = 0; i < n; ++i) clipped[i].x -= depth;
    n = ClipHalfPlane(clipped, n, 1.0, 0.0, tmp);
    for (int i = 0; i < n; ++i) clipped[i] = {tmp[i].x + depth, tmp[i].y};
  }
  if (cut_by_min_depth && n >= 3) {
    for (int i = 0; i < n; ++i) clipped[i].x -= min_depth;
    n = ClipHalfPlane(clipped, n, -1.0, 0.0, tmp);
    for (int i = 0; i < n; ++i) clipped[i] = {tmp[i].x + min_depth, tmp[i].y};
  }
  // A sliver (under 0.5 mm^2) is as good as out of view.
  const std::span<const Vec2> inside(clipped, static_cast<size_t>(n));
  if (n < 3 || std::abs(SignedArea(inside)) < 5e-7) return whole;
  return {PolygonCentroid(inside), DistanceFromOrigin(clipped, n)};
}

Vec2 SemanticMeasurementModel::VisibleCentroid(const Landmark& l, const Pose2& x, double cos_yaw,
                                               double sin_yaw) const {
  return Visible(l, x, cos_yaw, sin_yaw).centroid;
}

SemanticMeasurementModel::SemanticMeasurementModel(std::shared_ptr<const LandmarkMap> landmarks,
                                                   std::shared_ptr<const AmclMap> map,
                                                   const SemanticMeasurementParams& params)
    : landmarks_(std::move(landmarks)), map_(std::move(map)), params_(params) {
  assert(landmarks_ && map_);
  all_ = landmarks_->All();
  buckets_ = LandmarkBuckets(all_, std::max(params_.max_range_m, params_.miss_range_m));
  const double c = params_.clutter_weight;
  log_clutter_density_ = std::log(c / (params_.max_range_m * 2.0 * params_.fov_half_rad));
  log_gauss_norm_ = -std::log(2.0 * M_PI * params_.range_sigma_m * params_.bearing_sigma_rad);
}

double SemanticMeasurementModel::ExpectedRange(const Landmark& l, double d) const {
  return d - params_.range_offset_fraction * std::min(l.length_m, l.width_m);
}

double SemanticMeasurementModel::ExpectedRange(const VisiblePart& v) const {
  return v.nearest_m + params_.visible_depth_fraction * (v.centroid.Norm() - v.nearest_m);
}

bool SemanticMeasurementModel::LineOfSightFree(const Vec2& from, const Landmark& l) const {
  const OccupancyGrid& g = map_->grid;
  const Vec2 delta = l.centroid - from;
  const double d = delta.Norm();
  // Stop short of the object's own footprint (the lidar maps furniture legs and bases).
  const double reach = d - 0.5 * std::max(l.length_m, l.width_m) - 0.1;
  if (reach <= 0.0) return true;
  const double step = 0.5 * g.resolution_m;
  const Vec2 dir = delta * (1.0 / d);
  for (double s = 0.0; s < reach; s += step) {
    const CellIndex c = g.WorldToCell(from + dir * s);
    if (g.Inside(c.x, c.y) && CellOccupied(g.At(c.x, c.y))) return false;
  }
  return true;
}

double SemanticMeasurementModel::DetectionLogRatio(const SemanticObservation& z, const Pose2& x,
                                                   bool use_bearing, bool capped) const {
  const auto& container = landmarks_->Container(z.cls);
  const double sr = params_.range_sigma_m, sb = params_.bearing_sigma_rad;
  double best = 0.0;  // max over L of the unnormalized Gaussian exp(-q/2)
  // The camera's axis when it saw z: the landmark is cut to the field of view about it.
  const Pose2 view{x.x, x.y, x.yaw_rad + z.view_yaw_rad};
  const double cos_view = std::cos(view.yaw_rad), sin_view = std::sin(view.yaw_rad);
  for (const Landmark& l : container) {
    double q = 0.0;
    if (use_bearing) {
      const VisiblePart v = Visible(l, view, cos_view, sin_view);
      const double dr = (z.range_m - ExpectedRange(v)) / sr;
      const double db =
          NormalizeAngle(z.bearing_rad - z.view_yaw_rad - std::atan2(v.centroid.y, v.centroid.x)) /
          sb;
      q = dr * dr + db * db;
    } else {
      const double dx = l.centroid.x - x.x, dy = l.centroid.y - x.y;
      const double dr = (z.range_m - ExpectedRange(l, std::hypot(dx, dy))) / sr;
      q = dr * dr;
    }
    best = std::max(best, std::exp(-0.5 * q));
  }
  if (best == 0.0) return 0.0;
  // log(1 + (1 - c) N / clutter density); the bearing-free version treats the bearing as
  // uniform over the field of view (it then cancels the clutter's angular density).
  const double c = params_.clutter_weight;
  const double log_n =
      use_bearing
          ? std::log(best) + log_gauss_norm_
          : std::log(best) - std::log(std::sqrt(2.0 * M_PI) * sr * 2.0 * params_.fov_half_rad);
  const double ratio = std::log1p(std::exp(std::log(1.0 - c) + log_n - log_clutter_density_));
  return capped ? std::min(ratio, params_.max_log_ratio) : ratio;
}

double SemanticMeasurementModel::MaxDetectionLogRatio() const {
  const double k = std::log(1.0 - params_.clutter_weight) + log_gauss_norm_ - log_clutter_density_;
  return std::min(std::log1p(std::exp(k)), params_.max_log_ratio);
}

int SemanticMeasurementModel::SupportingDetections(std::span<const SemanticObservation> frame,
                                                   const Pose2& x, double min_log_ratio) const {
  int n = 0;
  for (const SemanticObservation& z : frame) n += DetectionLogRatio(z, x, true) >= min_log_ratio;
  return n;
}

double SemanticMeasurementModel::FrameLogLikelihood(std::span<const SemanticObservation> frame,
                                                    const Pose2& x) const {
  std::vector<int> near;
  return FrameLogLikelihood(frame, x, &near);
}

double SemanticMeasurementModel::FrameLogLikelihood(std::span<const SemanticObservation> frame,
                                                    const Pose2& x,
                                                    std::vector<int>* near_buffer) const {
  buckets_.Near(x.Position(), near_buffer);
  const std::vector<int>& near = *near_buffer;
  const double sr = params_.range_sigma_m, sb = params_.bearing_sigma_rad;
  const double c = params_.clutter_weight;
  const double k = std::log(1.0 - c) + log_gauss_norm_ - log_clutter_density_;
  const double log_miss = std::log(1.0 - params_.detection_prob);
  const double cos_yaw = std::cos(x.yaw_rad), sin_yaw = std::sin(x.yaw_rad);
  double total = 0.0;
  // Detections: maximum-likelihood correspondence among the near landmarks of the class.
  for (const SemanticObservation& z : frame) {
    double best_q = INFINITY;
    // The camera's axis when it saw z (the current frame's: the base's heading).
    const bool turned = z.view_yaw_rad != 0.0;
    const Pose2 view{x.x, x.y, x.yaw_rad + z.view_yaw_rad};
    const double cos_view = turned ? std::cos(view.yaw_rad) : cos_yaw;
    const double sin_view = turned ? std::sin(view.yaw_rad) : sin_yaw;
    for (const int i : near) {
      const Landmark& l = all_[static_cast<size_t>(i)];
      if (l.cls != z.cls) continue;
      // The landmark as the camera sees it, in the camera axis' frame.
      const VisiblePart v = Visible(l, view, cos_view, sin_view);
      const double dr = (z.range_m - ExpectedRange(v)) / sr;
      const double db =
          NormalizeAngle(z.bearing_rad - z.view_yaw_rad - std::atan2(v.centroid.y, v.centroid.x)) /
          sb;
      best_q = std::min(best_q, dr * dr + db * db);
    }
    if (std::isfinite(best_q)) {
      total += std::min(std::log1p(std::exp(k - 0.5 * best_q)), params_.max_log_ratio);
    }
  }
  // Misses: landmarks that should be in view and that no detection of their class explains.
  if (params_.detection_prob > 0.0) {
    for (const int i : near) {
      const Landmark& l = all_[static_cast<size_t>(i)];
      const double dx = l.centroid.x - x.x, dy = l.centroid.y - x.y;
      const double d = std::hypot(dx, dy);
      if (d > params_.miss_range_m) continue;
      const double bx = cos_yaw * dx + sin_yaw * dy, by = -sin_yaw * dx + cos_yaw * dy;
      if (std::abs(std::atan2(by, bx)) > params_.fov_half_rad) continue;
      const VisiblePart seen = Visible(l, x, cos_yaw, sin_yaw);
      const double bearing = std::atan2(seen.centroid.y, seen.centroid.x);
      const double r = ExpectedRange(seen);
      bool explained = false;
      for (const SemanticObservation& z : frame) {
        if (z.cls != l.cls) continue;
        if (std::abs(z.range_m - r) < kExplainedSigmas * sr &&
            std::abs(NormalizeAngle(z.bearing_rad - bearing)) < kExplainedSigmas * sb) {
          explained = true;
          break;
        }
      }
      if (explained || !LineOfSightFree(x.Position(), l)) continue;
      total += log_miss;
    }
  }
  return total;
}

void SemanticMeasurementModel::AddLogLikelihoods(std::span<const SemanticObservation> frame,
                                                 const ParticleSet& particles,
                                                 std::span<float> log_likelihood) const {
  assert(log_likelihood.size() == particles.size());
  std::vector<int> near;
  near.reserve(64);
  for (size_t i = 0; i < particles.size(); ++i) {
    log_likelihood[i] += static_cast<float>(FrameLogLikelihood(frame, particles.Pose(i), &near));
  }
}

}  // namespace semloc
