#include "localization/landmark_symmetry.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace semloc {

namespace {

double Distance(const Vec2& a, const Vec2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The rigid transform that maps a to b and turns by yaw.
Pose2 TransformThrough(const Vec2& a, const Vec2& b, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {b.x - (c * a.x - s * a.y), b.y - (s * a.x + c * a.y), NormalizeAngle(yaw)};
}

// 2-D Procrustes (rigid, no scale) over matched pairs (from, to).
Pose2 FitRigid(const std::vector<std::pair<Vec2, Vec2>>& pairs) {
  Vec2 ca{0, 0}, cb{0, 0};
  for (const auto& [a, b] : pairs) {
    ca = {ca.x + a.x, ca.y + a.y};
    cb = {cb.x + b.x, cb.y + b.y};
  }
  const double n = static_cast<double>(pairs.size());
  ca = {ca.x / n, ca.y / n};
  cb = {cb.x / n, cb.y / n};
  double dot = 0.0, cross = 0.0;
  for (const auto& [a, b] : pairs) {
    const double ax = a.x - ca.x, ay = a.y - ca.y, bx = b.x - cb.x, by = b.y - cb.y;
    dot += ax * bx + ay * by;
    cross += ax * by - ay * bx;
  }
  return TransformThrough(ca, cb, std::atan2(cross, dot));
}

}  // namespace

LandmarkSymmetries::LandmarkSymmetries(const LandmarkMap& landmarks,
                                       const LandmarkSymmetryParams& params)
    : params_(params), all_(landmarks.All()) {
  const size_t n = all_.size();
  if (n == 0) return;
  buckets_ = LandmarkBuckets(all_, std::max(params_.verify_radius_m, params_.match_tolerance_m));
  // Neighbours at proposal distance, per landmark.
  std::vector<std::vector<size_t>> near(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      const double d = Distance(all_[i].centroid, all_[j].centroid);
      if (i != j && d >= params_.min_pair_distance_m && d <= params_.max_pair_distance_m) {
        near[i].push_back(j);
      }
    }
  }
  std::vector<std::pair<Vec2, Vec2>> pairs;
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = 0; b < n; ++b) {
      if (a == b || all_[a].cls != all_[b].cls) continue;
      const Vec2 pa = all_[a].centroid, pb = all_[b].centroid;
      for (const size_t a2 : near[a]) {
        const Vec2 qa = all_[a2].centroid;
        const double da = Distance(pa, qa);
        for (const size_t b2 : near[b]) {
          if (all_[b2].cls != all_[a2].cls) continue;
          const Vec2 qb = all_[b2].centroid;
          if (std::abs(Distance(pb, qb) - da) > params_.match_tolerance_m) continue;
          const double yaw =
              std::atan2(qb.y - pb.y, qb.x - pb.x) - std::atan2(qa.y - pa.y, qa.x - pa.x);
          const Pose2 t = TransformThrough(pa, pb, yaw);
          if (Known(t, pa)) continue;
          int matched = 0, total = 0;
          pairs.clear();
          CountMatched(t, pa, &matched, &total, &pairs);
          if (!Accepts(matched, total)) continue;
          const Pose2 fitted = FitRigid(pairs);
          if (HoldsAt(fitted, pa) && !Known(fitted, pa)) transforms_.push_back(fitted);
        }
      }
    }
  }
}

bool LandmarkSymmetries::Known(const Pose2& t, const Vec2& anchor) const {
  const Vec2 moved = t.Transform(anchor);
  for (const Pose2& k : transforms_) {
    if (std::abs(NormalizeAngle(k.yaw_rad - t.yaw_rad)) < params_.duplicate_rad &&
        Distance(k.Transform(anchor), moved) < params_.duplicate_m) {
      return true;
    }
  }
  return false;
}

void LandmarkSymmetries::CountMatched(const Pose2& t, const Vec2& p, int* matched, int* total,
                                      std::vector<std::pair<Vec2, Vec2>>* pairs) const {
  *matched = 0;
  *total = 0;
  // Per-thread scratch: the guard calls this for every symmetry at every filter update.
  thread_local std::vector<int> around, candidates;
  buckets_.Near(p, &around);
  for (const int i : around) {
    const Landmark& l = all_[static_cast<size_t>(i)];
    if (Distance(l.centroid, p) > params_.verify_radius_m) continue;
    ++*total;
    const Vec2 image = t.Transform(l.centroid);
    const Landmark* best = nullptr;
    double best_d = params_.match_tolerance_m;
    buckets_.Near(image, &candidates);
    for (const int j : candidates) {
      const Landmark& m = all_[static_cast<size_t>(j)];
      if (m.cls != l.cls) continue;
      const double d = Distance(m.centroid, image);
      if (d <= best_d) {
        best_d = d;
        best = &m;
      }
    }
    if (best == nullptr) continue;
    ++*matched;
    if (pairs != nullptr) pairs->push_back({l.centroid, best->centroid});
  }
}

bool LandmarkSymmetries::Accepts(int matched, int total) const {
  return matched >= params_.min_matched &&
         static_cast<double>(matched) >= params_.min_matched_fraction * static_cast<double>(total);
}

std::optional<Pose2> LandmarkSymmetries::FitAt(const Pose2& t, const Vec2& p) const {
  if (!HoldsAt(t, p)) return std::nullopt;
  int matched = 0, total = 0;
  std::vector<std::pair<Vec2, Vec2>> pairs;
  CountMatched(t, p, &matched, &total, &pairs);
  const Pose2 fitted = FitRigid(pairs);
  return HoldsAt(fitted, p) ? std::optional<Pose2>(fitted) : std::optional<Pose2>(t);
}

bool LandmarkSymmetries::HoldsAt(const Pose2& t, const Vec2& p) const {
  int matched = 0, total = 0;
  CountMatched(t, p, &matched, &total, nullptr);
  if (!Accepts(matched, total)) return false;
  CountMatched(InversePose(t), t.Transform(p), &matched, &total, nullptr);
  return Accepts(matched, total);
}

}  // namespace semloc
