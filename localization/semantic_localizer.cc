#include "localization/semantic_localizer.h"

#include <algorithm>
#include <cmath>

namespace semloc {

namespace {

constexpr int kTwinCandidates = 256;  // proposal draws searched for twins per update
constexpr int kMaxTwins = 8;
constexpr double kTwinRadiusM = 0.75;  // a twin's neighbourhood (about one cluster)
constexpr double kTwinYawRad = 0.5;
constexpr double kTwinSeedSigmaM = 0.15;  // seeded particles around a twin
constexpr double kTwinSeedSigmaYawRad = 0.1;
// The guard runs once a cluster dominates: before, the belief is multimodal anyway.
constexpr double kGuardMaxWeight = 0.5;
// A detection supports a pose when it is 3 times likelier there than as clutter.
constexpr double kSupportLogRatio = 1.1;
// Seedings in a row that the next update kills before a twin is forgotten.
constexpr int kMaxTwinStrikes = 2;

// The inverse of a rigid transform: InversePose(p).Compose(p) is the identity.
Pose2 InversePose(const Pose2& p) {
  const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  return {-(c * p.x + s * p.y), -(-s * p.x + c * p.y), NormalizeAngle(-p.yaw_rad)};
}

}  // namespace

SemanticLocalizer::SemanticLocalizer(std::shared_ptr<const LandmarkMap> landmarks,
                                     std::shared_ptr<const AmclMap> map,
                                     const SemanticParams& params, uint64_t seed)
    : map_(map),
      params_(params),
      proposal_(std::move(landmarks), std::move(map), params),
      rng_(seed, 0x5e3a) {}

bool SemanticLocalizer::NeedsFramesEveryUpdate() const {
  return params_.measurement_model || params_.semantic_recovery || params_.ambiguity_guard ||
         params_.late_landmark_part;
}

void SemanticLocalizer::Initialize(Amcl& filter, const std::vector<SemanticObservation>& frame) {
  proposal_.SetObservations(frame);
  const SemanticInitialization init =
      SampleInitialBelief(proposal_, *map_, filter.params().max_particles, params_.epsilon, rng_);
  stats_.landmark_particles = init.landmark_count;
  stats_.fallback_uniform = init.fallback_uniform;
  landmark_part_missing_ = init.fallback_uniform && params_.late_landmark_part;
  filter.SetParticles(init.poses);
}

void SemanticLocalizer::Attach(Amcl& filter, ObservationSource source) {
  source_ = std::move(source);
  if (!NeedsFramesEveryUpdate() || !source_) return;
  // Called inside Reweight, after the motion update: the frame of this very update.
  filter.SetExtraLogLikelihood([this](const ParticleSet& particles, std::span<float> ll) {
    const std::vector<SemanticObservation> frame = source_();
    ++stats_.frames;
    proposal_.SetObservations(frame);
    if (!params_.measurement_model) return;
    semantic_ll_.assign(particles.size(), 0.0f);
    proposal_.model().AddLogLikelihoods(proposal_.observations(), particles, semantic_ll_);
    // Relative to the best the frame could score (every detection explained exactly, nothing
    // missed), so the term is <= 0 and its average under the prior says how well the belief
    // explains the frame: a belief in the wrong one of two similar rooms, which the laser
    // alone fits well, lowers w_fast and Augmented MCL injects (switch e). Relative to
    // clutter instead, every frame with detections would raise w_avg and every frame without
    // lower it, whatever the belief.
    const double best = static_cast<double>(proposal_.observations().size()) *
                        proposal_.model().MaxDetectionLogRatio();
    for (size_t i = 0; i < particles.size(); ++i) {
      ll[i] += static_cast<float>(semantic_ll_[i] - best);
    }
  });
  if (params_.semantic_recovery) {
    filter.SetInjectionSampler([this](Rng& rng) { return proposal_.Sample(rng); });
  }
}

void SemanticLocalizer::AfterUpdate(Amcl& filter) {
  if (landmark_part_missing_ && !proposal_.empty()) {
    AddLateLandmarkPart(filter);
  } else if (params_.ambiguity_guard) {
    GuardTwins(filter);
  }
}

void SemanticLocalizer::AddLateLandmarkPart(Amcl& filter) {
  landmark_part_missing_ = false;
  stats_.late_landmark_iteration = filter.iterations();
  // Algorithm 2 with the current belief as the uniform part gamma: after resampling every
  // particle weighs the same, so epsilon M random ones are replaced by landmark draws.
  const ParticleSet& ps = filter.particles();
  std::vector<Pose2> poses(ps.size());
  for (size_t i = 0; i < ps.size(); ++i) poses[i] = ps.Pose(i);
  const size_t n =
      static_cast<size_t>(std::lround(params_.epsilon * static_cast<double>(ps.size())));
  // A random subset: a partial Fisher-Yates shuffle picks the slots.
  std::vector<uint32_t> slots(ps.size());
  for (size_t i = 0; i < slots.size(); ++i) slots[i] = static_cast<uint32_t>(i);
  size_t pair = 0, drawn = 0, failures = 0;
  while (drawn < n && failures < proposal_.PairCount()) {
    const std::optional<Pose2> p = proposal_.SamplePair(pair, rng_);
    pair = (pair + 1) % proposal_.PairCount();
    if (!p) {
      ++failures;
      continue;
    }
    failures = 0;
    const size_t j = drawn + rng_.UniformInt(slots.size() - drawn);
    std::swap(slots[drawn], slots[j]);
    poses[slots[drawn]] = *p;
    ++drawn;
  }
  stats_.landmark_particles = static_cast<int>(drawn);
  if (drawn > 0) filter.SetParticles(poses);
}

void SemanticLocalizer::FindTwins(const Pose2& estimate) {
  const std::vector<SemanticObservation>& frame = proposal_.observations();
  const SemanticMeasurementModel& model = proposal_.model();
  // Only a pose pinned by two landmarks has twins (one landmark leaves a whole ring).
  if (model.SupportingDetections(frame, estimate, kSupportLogRatio) < 2) return;
  const double estimate_ll = model.FrameLogLikelihood(frame, estimate);
  const Pose2 to_estimate = InversePose(estimate);
  // Poses the frame fits as well as the estimate, far from it: candidates of the proposal.
  for (int c = 0; c < kTwinCandidates; ++c) {
    const std::optional<Pose2> p =
        proposal_.SamplePair(rng_.UniformInt(proposal_.PairCount()), rng_);
    if (!p || PositionError(*p, estimate) < params_.twin_separation_m) continue;
    if (model.FrameLogLikelihood(frame, *p) < estimate_ll - params_.twin_max_log_deficit) continue;
    if (model.SupportingDetections(frame, *p, kSupportLogRatio) < 2) continue;
    bool known = false;
    for (const TwinTransform& t : twins_) {
      known = known || PositionError(t.transform.Compose(estimate), *p) < params_.twin_separation_m;
    }
    if (known || static_cast<int>(twins_.size()) + 2 > kMaxTwins) continue;
    // Remembered as the map transform from the estimate to the twin, and its inverse (should
    // the twin turn out to be the truth, the estimate becomes its twin).
    const Pose2 t = p->Compose(to_estimate);
    twins_.push_back({t, 0});
    twins_.push_back({InversePose(t), 0});
  }
}

void SemanticLocalizer::GuardTwins(Amcl& filter) {
  if (filter.max_weight() < kGuardMaxWeight) return;
  const Pose2 estimate = filter.estimate();
  if (!proposal_.empty()) FindTwins(estimate);
  if (twins_.empty()) return;

  // A remembered twin the belief holds survived the last laser and semantic update: it is
  // still indistinguishable. One that is missing is seeded again, up to kMaxTwinStrikes times
  // in a row; a twin the updates keep killing has been told apart and is forgotten.
  const ParticleSet& ps = filter.particles();
  std::vector<Pose2> missing;
  for (size_t k = 0; k < twins_.size();) {
    const Pose2 twin = twins_[k].transform.Compose(estimate);
    double w = 0.0;
    for (size_t i = 0; i < ps.size(); ++i) {
      if (std::hypot(ps.x_m[i] - twin.x, ps.y_m[i] - twin.y) < kTwinRadiusM &&
          std::abs(NormalizeAngle(ps.yaw_rad[i] - twin.yaw_rad)) < kTwinYawRad) {
        w += ps.weight[i];
      }
    }
    if (w >= 0.25 * params_.twin_share) {
      twins_[k++].strikes = 0;
      continue;
    }
    const OccupancyGrid& g = map_->grid;
    const CellIndex cell = g.WorldToCell(twin.Position());
    const bool free = g.Inside(cell.x, cell.y) && CellFree(g.At(cell.x, cell.y));
    if (!free || ++twins_[k].strikes > kMaxTwinStrikes) {
      twins_.erase(twins_.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    missing.push_back(twin);
    ++k;
  }
  if (missing.empty()) return;
  std::vector<Pose2> poses(ps.size());
  for (size_t i = 0; i < ps.size(); ++i) poses[i] = ps.Pose(i);
  const size_t per_twin = std::max<size_t>(
      1, static_cast<size_t>(std::lround(params_.twin_share * static_cast<double>(ps.size()))));
  for (const Pose2& t : missing) {
    for (size_t k = 0; k < per_twin; ++k) {
      // Replace a random particle: after resampling every particle weighs the same.
      poses[rng_.UniformInt(poses.size())] = {rng_.Normal(t.x, kTwinSeedSigmaM),
                                              rng_.Normal(t.y, kTwinSeedSigmaM),
                                              rng_.Normal(t.yaw_rad, kTwinSeedSigmaYawRad)};
    }
  }
  stats_.twins_seeded += static_cast<int>(missing.size());
  filter.SetParticles(poses);
}

}  // namespace semloc
