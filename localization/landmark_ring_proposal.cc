#include "localization/landmark_ring_proposal.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace semloc {

LandmarkRingProposal::LandmarkRingProposal(std::shared_ptr<const LandmarkMap> landmarks,
                                           std::shared_ptr<const AmclMap> map,
                                           const SemanticParams& params)
    : landmarks_(std::move(landmarks)),
      map_(std::move(map)),
      params_(params),
      model_(landmarks_, map_, params.measurement) {}

void LandmarkRingProposal::SetObservations(std::span<const SemanticObservation> frame) {
  frame_.clear();
  pairs_.clear();
  for (const SemanticObservation& z : frame) {
    // Algorithm 2, line 3: find_semantic_landmarks(f^i), the container of the label.
    if (ObjectClassIsDynamic(z.cls) || z.cls == ObjectClass::kCount) continue;
    if (!(z.range_m > 0.0) || !std::isfinite(z.bearing_rad)) continue;
    const auto& container = landmarks_->Container(z.cls);
    if (container.empty()) continue;
    const int index = static_cast<int>(frame_.size());
    frame_.push_back(z);
    for (const Landmark& l : container) pairs_.push_back({index, l});
  }
}

Pose2 LandmarkRingProposal::RingDraw(const Pair& pair, Rng& rng) const {
  const SemanticObservation& z = frame_[static_cast<size_t>(pair.observation)];
  const Landmark& l = pair.landmark;
  // Eq. 12: r + delta, delta ~ N(0, sigma) on (-3 sigma, 3 sigma).
  const double r = RingRadius(z, l, rng);
  Vec2 p;
  if (params_.paper_ring) {
    // Algorithm 2, lines 9-10: x uniform in [x_l - r_i, x_l + r_i];
    // y = y_l +- sqrt(r_i^2 - (x - x_l)^2).
    const double dx = rng.Uniform(-r, r);
    const double dy = std::sqrt(std::max(0.0, r * r - dx * dx));
    p = {l.centroid.x + dx, l.centroid.y + (rng.Bernoulli(0.5) ? dy : -dy)};
  } else {
    // A uniform angle about the centroid.
    const double phi = rng.Uniform(-M_PI, M_PI);
    p = {l.centroid.x + r * std::cos(phi), l.centroid.y + r * std::sin(phi)};
  }
  double yaw;
  if (params_.heading_from_bearing) {
    // (a) Eq. 9 solved for the heading: theta = atan2(y_l - y, x_l - x) - alpha.
    yaw = std::atan2(l.centroid.y - p.y, l.centroid.x - p.x) - z.bearing_rad +
          rng.Normal(0.0, params_.heading_sigma_rad);
  } else {
    // Algorithm 2, lines 11-12: theta = alpha 2 pi - pi, alpha ~ U[0, 1].
    yaw = rng.Uniform() * 2.0 * M_PI - M_PI;
  }
  return {p.x, p.y, NormalizeAngle(yaw)};
}

double LandmarkRingProposal::RingRadius(const SemanticObservation& z, const Landmark& l,
                                        Rng& rng) const {
  double delta;
  do {
    delta = rng.Normal();
  } while (std::abs(delta) >= 3.0);
  // Algorithm 2 line 7 takes the observed range as the radius; the observed range is that of
  // the visible surface, so semantic+ adds the offset back to get the centroid's distance.
  const double offset = params_.paper_ring ? 0.0 : z.range_m - model_.ExpectedRange(l, z.range_m);
  return std::max(0.0, z.range_m + offset + delta * params_.ring_sigma_m);
}

std::optional<Pose2> LandmarkRingProposal::IntersectionDraw(const Pair& pair, Rng& rng) const {
  // Another observation and one of its label's landmarks, at random.
  const size_t other = rng.UniformInt(pairs_.size());
  const Pair& q = pairs_[other];
  if (q.observation == pair.observation) return std::nullopt;
  const SemanticObservation& zi = frame_[static_cast<size_t>(pair.observation)];
  const SemanticObservation& zj = frame_[static_cast<size_t>(q.observation)];
  const Vec2 a = pair.landmark.centroid, b = q.landmark.centroid;
  const double ra = RingRadius(zi, pair.landmark, rng), rb = RingRadius(zj, q.landmark, rng);
  // Circle-circle intersection: the chord's foot at distance h from a along a->b.
  const double d = (b - a).Norm();
  if (d <= 1e-9 || d > ra + rb || d < std::abs(ra - rb)) return std::nullopt;
  const double h = (ra * ra - rb * rb + d * d) / (2.0 * d);
  const double half_chord = std::sqrt(std::max(0.0, ra * ra - h * h));
  const Vec2 u = (b - a) * (1.0 / d);
  const Vec2 n{-u.y, u.x};
  const Vec2 p = a + u * h + n * (rng.Bernoulli(0.5) ? half_chord : -half_chord);
  double yaw;
  if (params_.heading_from_bearing) {
    yaw = std::atan2(a.y - p.y, a.x - p.x) - zi.bearing_rad +
          rng.Normal(0.0, params_.heading_sigma_rad);
  } else {
    yaw = rng.Uniform(-M_PI, M_PI);
  }
  const Pose2 pose{p.x, p.y, NormalizeAngle(yaw)};
  if (params_.reject_blocked && !Acceptable(pose, pair.landmark)) return std::nullopt;
  return pose;
}

bool LandmarkRingProposal::Acceptable(const Pose2& pose, const Landmark& l) const {
  const OccupancyGrid& g = map_->grid;
  const CellIndex c = g.WorldToCell(pose.Position());
  if (!g.Inside(c.x, c.y) || !CellFree(g.At(c.x, c.y))) return false;
  if (map_->distance_m[g.Index(c.x, c.y)] < params_.clearance_m) return false;
  return model_.LineOfSightFree(pose.Position(), l);
}

double LandmarkRingProposal::AgreementLogWeight(const Pose2& pose, int except) const {
  double total = 0.0;
  for (size_t j = 0; j < frame_.size(); ++j) {
    if (static_cast<int>(j) == except) continue;
    total += model_.DetectionLogRatio(frame_[j], pose, params_.heading_from_bearing, false);
  }
  return total;
}

std::optional<Pose2> LandmarkRingProposal::SamplePair(size_t index, Rng& rng) const {
  assert(index < pairs_.size());
  const Pair& pair = pairs_[index];
  const auto draw = [&]() -> std::optional<Pose2> {
    const int tries = params_.reject_blocked ? params_.max_rejections : 1;
    for (int t = 0; t < tries; ++t) {
      const Pose2 p = RingDraw(pair, rng);
      if (!params_.reject_blocked || Acceptable(p, pair.landmark)) return p;
    }
    return std::nullopt;
  };
  if (!params_.ring_agreement || frame_.size() < 2) return draw();
  // (b) sampling importance resampling among candidates by agreement with the other
  // observations: weight exp(sum_j log ratio_j), one kept in proportion.
  Pose2 candidates[1000];
  double log_w[1000];
  const int k = std::min(params_.agreement_candidates, 1000);
  int n = 0;
  double max_log_w = -INFINITY;
  for (int c = 0; c < k; ++c) {
    // Every other candidate where this ring meets the ring of another observation and one of
    // its label's landmarks (the two intersection points, one at random), the rest plain
    // ring draws; the weights below then keep the ones every observation agrees with.
    const std::optional<Pose2> p = c % 2 == 0 ? draw() : IntersectionDraw(pair, rng);
    if (!p) continue;
    candidates[n] = *p;
    log_w[n] = AgreementLogWeight(*p, pair.observation);
    max_log_w = std::max(max_log_w, log_w[n]);
    ++n;
  }
  if (n == 0) return std::nullopt;
  double total = 0.0;
  for (int c = 0; c < n; ++c) total += (log_w[c] = std::exp(log_w[c] - max_log_w));
  double u = rng.Uniform() * total;
  for (int c = 0; c < n; ++c) {
    u -= log_w[c];
    if (u <= 0.0) return candidates[c];
  }
  return candidates[n - 1];
}

Pose2 LandmarkRingProposal::Sample(Rng& rng) const {
  if (!pairs_.empty()) {
    if (const std::optional<Pose2> p = SamplePair(rng.UniformInt(pairs_.size()), rng)) return *p;
  }
  return SampleFreePose(*map_, rng);
}

}  // namespace semloc
