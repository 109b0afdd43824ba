#include "localization/semantic_localizer.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "localization/free_space_evidence.h"

namespace semloc {

namespace {

// The guard runs once a cluster dominates: before, the belief is multimodal anyway.
constexpr double kGuardMaxWeight = 0.5;
// An estimate that moves farther than this between two updates has jumped (a recovery, a
// switch of clusters): its twins are those of another place and are opened afresh.
constexpr double kEstimateJumpM = 1.0;
// Refinement of a hypothesis pose: coarse steps of two map cells and 0.04 rad, kRefineSteps
// each way (+-0.3 m, +-0.12 rad at 0.05 m cells: about three standard deviations of a
// transform fitted to five landmark centroids with 0.08 m errors, the built maps' median),
// then one cell and 0.02 rad.
constexpr double kRefineStepRad = 0.02;
constexpr int kRefineSteps = 3;
constexpr size_t kMaxTwins = 64;
// How far a refined pose can move from where it started (kRefineSteps coarse steps of two
// 0.05 m cells, plus one fine step).
constexpr double kRefineReachM = 0.35;
// The log odds given to a hypothesis whose pose is impossible (no free cell near it): far
// beyond any twin_told_apart_log_ratio in use.
constexpr double kImpossibleLogOdds = 1000.0;

}  // namespace

SemanticLocalizer::SemanticLocalizer(std::shared_ptr<const LandmarkMap> landmarks,
                                     std::shared_ptr<const AmclMap> map,
                                     const SemanticParams& params, uint64_t seed,
                                     std::shared_ptr<const LandmarkSymmetries> symmetries,
                                     std::shared_ptr<const GridSymmetries> grid_symmetries)
    : map_(map),
      params_(params),
      proposal_(std::move(landmarks), std::move(map), params),
      rng_(seed, 0x5e3a) {
  if (!params_.ambiguity_guard) return;
  symmetries_ = symmetries
                    ? std::move(symmetries)
                    : std::make_shared<const LandmarkSymmetries>(proposal_.model().landmarks());
  if (!params_.grid_twins) return;
  grid_symmetries_ =
      grid_symmetries ? std::move(grid_symmetries) : std::make_shared<const GridSymmetries>(map_);
}

bool SemanticLocalizer::NeedsFramesEveryUpdate() const {
  return params_.measurement_model || params_.semantic_recovery || params_.ambiguity_guard ||
         params_.late_landmark_part;
}

void SemanticLocalizer::Initialize(Amcl& filter, const std::vector<SemanticObservation>& frame) {
  reported_estimate_.reset();
  proposal_.SetObservations(frame);
  const SemanticInitialization init =
      SampleInitialBelief(proposal_, *map_, filter.params().max_particles, params_.epsilon, rng_);
  stats_.landmark_particles = init.landmark_count;
  stats_.fallback_uniform = init.fallback_uniform;
  landmark_part_missing_ = init.fallback_uniform && params_.late_landmark_part;
  filter.SetParticles(init.poses);
  if (params_.initial_weights && params_.measurement_model && !proposal_.observations().empty()) {
    const ParticleSet& particles = filter.particles();
    semantic_ll_.assign(particles.size(), 0.0f);
    proposal_.model().AddLogLikelihoods(proposal_.observations(), particles, semantic_ll_);
    filter.WeighInitialBelief(semantic_ll_);
  }
}

void SemanticLocalizer::Attach(Amcl& filter, ObservationSource source) {
  source_ = std::move(source);
  if (!source_) {  // detach
    filter.SetExtraLogLikelihood({});
    filter.SetInjectionSampler({});
    return;
  }
  const bool frames = NeedsFramesEveryUpdate();
  if (!frames && !params_.free_space_model) return;
  // Called inside Reweight, after the motion update: the frame of this very update.
  filter.SetExtraLogLikelihood([this, frames, &filter](const ParticleSet& particles,
                                                       std::span<float> ll) {
    if (params_.free_space_model) {
      AddFreeSpaceLogLikelihoods(map_->grid, filter.last_beams(), particles,
                                 params_.free_space_beams, params_.twin_free_space_margin_m,
                                 params_.twin_free_space_spread_rad, params_.free_space_lateral_m,
                                 params_.free_space_log_penalty, ll);
    }
    if (!frames) return;
    const std::vector<SemanticObservation> frame = source_();
    ++stats_.frames;
    proposal_.SetObservations(frame);
    frame_detections_ = static_cast<int>(proposal_.observations().size());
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
    filter.SetRecoveryRelativeFit(params_.recovery_relative_fit);
  }
}

void SemanticLocalizer::AfterUpdate(Amcl& filter) {
  frame_detections_ = 0;
  // The place reported for the update just weighed: the next update's estimate stays there
  // unless another cluster outweighs it (estimate_hysteresis).
  if (params_.estimate_hysteresis) reported_estimate_ = ReportedCluster(filter).mean;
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

const ParticleCluster& SemanticLocalizer::ReportedCluster(const Amcl& filter) const {
  const std::vector<ParticleCluster>& clusters = filter.clusters();
  const ParticleCluster& heaviest = clusters.front();
  if (!params_.estimate_hysteresis || !reported_estimate_) return heaviest;
  const ParticleCluster* here = nullptr;
  for (const ParticleCluster& c : clusters) {
    if (PositionError(c.mean, *reported_estimate_) < params_.twin_separation_m &&
        (here == nullptr || c.weight > here->weight)) {
      here = &c;
    }
  }
  if (here == nullptr || !(here->weight > 0.0) ||
      std::log(heaviest.weight / here->weight) > params_.twin_switch_log_ratio) {
    return heaviest;
  }
  return *here;
}

double SemanticLocalizer::ReportedMaxWeight(const Amcl& filter) const {
  double odds = 1.0;
  for (const TwinHypothesis& t : twins_) odds += std::exp(std::min(t.log_odds, 50.0));
  return ReportedCluster(filter).weight / odds;
}

std::vector<Pose2> SemanticLocalizer::TwinPoses(const Pose2& estimate) const {
  std::vector<Pose2> out;
  for (const TwinHypothesis& t : twins_) out.push_back(t.transform.Compose(estimate));
  return out;
}

bool SemanticLocalizer::Covered(const std::vector<Pose2>& list, const Pose2& t,
                                const Pose2& estimate) const {
  const Pose2 twin = t.Compose(estimate);
  for (const Pose2& k : list) {
    if (PositionError(k.Compose(estimate), twin) < params_.twin_separation_m) return true;
  }
  return false;
}

void SemanticLocalizer::OpenTwins(const Pose2& estimate) {
  std::vector<Pose2> open;
  for (const TwinHypothesis& t : twins_) open.push_back(t.transform);
  const OccupancyGrid& g = map_->grid;
  // Whether a symmetry t is a place not yet held: away from the estimate, no open or closed
  // hypothesis there.
  const auto unheld = [&](const Pose2& t) {
    return PositionError(t.Compose(estimate), estimate) >= params_.twin_separation_m &&
           !Covered(open, t, estimate) && !Covered(told_apart_, t, estimate);
  };
  // Opens t as a twin if its image of the estimate stands in a free cell.
  const auto open_twin = [&](const Pose2& t) {
    const CellIndex cell = g.WorldToCell(t.Compose(estimate).Position());
    if (!g.Inside(cell.x, cell.y) || !CellFree(g.At(cell.x, cell.y))) return false;
    twins_.push_back({t, 0.0});
    open.push_back(t);
    ++stats_.twins_found;
    return true;
  };
  for (const Pose2& found : symmetries_->transforms()) {
    if (twins_.size() >= kMaxTwins) break;
    if (!unheld(found)) continue;
    if (const std::optional<Pose2> t = symmetries_->FitAt(found, estimate.Position())) {
      open_twin(*t);
    }
  }
  if (!grid_symmetries_) return;
  std::optional<GridSymmetries::WallView> view;  // seen once, for the first unheld candidate
  for (const Pose2& t : grid_symmetries_->transforms()) {
    if (twins_.size() >= kMaxTwins) break;
    if (!unheld(t)) continue;
    if (!view) view = grid_symmetries_->See(estimate.Position());
    if (grid_symmetries_->TwinAt(t, *view) && open_twin(t)) ++stats_.grid_twins;
  }
}

void SemanticLocalizer::OpenRivals(const Amcl& filter, const Pose2& estimate) {
  if (params_.rival_min_weight <= 0.0) return;
  const std::vector<ParticleCluster>& clusters = filter.clusters();
  if (clusters.empty()) return;
  const double estimate_weight = clusters.front().weight;
  const Pose2 inverse_estimate = InversePose(estimate);
  std::vector<Pose2> open;
  for (const TwinHypothesis& t : twins_) open.push_back(t.transform);
  for (size_t k = 1; k < clusters.size() && twins_.size() < kMaxTwins; ++k) {
    const ParticleCluster& c = clusters[k];
    if (c.weight < params_.rival_min_weight) continue;
    if (PositionError(c.mean, estimate) < params_.twin_separation_m) continue;
    const Pose2 t = c.mean.Compose(inverse_estimate);
    if (Covered(open, t, estimate) || Covered(told_apart_, t, estimate)) continue;
    twins_.push_back({t, std::log(c.weight / estimate_weight), true});
    open.push_back(t);
    ++stats_.twins_found;
  }
}

void SemanticLocalizer::CommonBeams(const Evidence& e, const Pose2& x, const Pose2& y) {
  const ScanBeams& beams = *e.beams;
  const OccupancyGrid& g = map_->grid;
  auto known = [&](const Pose2& pose, size_t k) {
    const CellIndex c = g.WorldToCell(pose.Transform({beams.end_x_m[k], beams.end_y_m[k]}));
    if (!g.Inside(c.x, c.y)) return false;
    const int8_t v = g.At(c.x, c.y);
    return CellOccupied(v) || CellFree(v);
  };
  common_beams_.clear();
  for (size_t k = 0; k < beams.size(); ++k) {
    if (known(x, k) && known(y, k)) common_beams_.push_back(static_cast<uint32_t>(k));
  }
}

double SemanticLocalizer::LogLikelihoodOnCommonBeams(const AmclParams& p, const Evidence& e,
                                                     const Pose2& x) const {
  // The filter's likelihood field (likelihood_field_model.h) on the update's beams.
  const ScanBeams& beams = *e.beams;
  const OccupancyGrid& g = map_->grid;
  const bool product = p.laser_model_type == LaserModelType::kLikelihoodFieldProb;
  const double inv_2s2 = 1.0 / (2.0 * p.laser_sigma_hit * p.laser_sigma_hit);
  const double rand_term = beams.range_max_m > 0.0 ? p.laser_z_rand / beams.range_max_m : 0.0;
  double sum = 0.0;
  for (const uint32_t k : common_beams_) {
    const CellIndex c = g.WorldToCell(x.Transform({beams.end_x_m[k], beams.end_y_m[k]}));
    const double d =
        g.Inside(c.x, c.y)
            ? map_->distance_m[static_cast<size_t>(c.y) * static_cast<size_t>(g.width) +
                               static_cast<size_t>(c.x)]
            : map_->max_distance_m;
    const double pz = p.laser_z_hit * std::exp(-d * d * inv_2s2) + rand_term;
    sum += product ? std::log(pz) : pz * pz * pz;
  }
  double ll = product ? sum : std::log1p(sum);
  if (params_.measurement_model) {
    ll += proposal_.model().FrameLogLikelihood(e.frame, x, &near_landmarks_);
  }
  return ll;
}

Pose2 SemanticLocalizer::Refine(const AmclParams& p, const Evidence& e, const Pose2& x) const {
  // Coarse to fine: steps of two cells and 0.04 rad over +-3 steps, then one cell and 0.02
  // rad around the best.
  const double cell = map_->grid.resolution_m;
  Pose2 best = x;
  double best_ll = -INFINITY;
  for (const double scale : {2.0, 1.0}) {
    const int n = scale > 1.0 ? kRefineSteps : 1;
    const Pose2 centre = best;
    for (int i = -n; i <= n; ++i) {
      for (int j = -n; j <= n; ++j) {
        for (int k = -n; k <= n; ++k) {
          const Pose2 c{centre.x + i * scale * cell, centre.y + j * scale * cell,
                        NormalizeAngle(centre.yaw_rad + k * scale * kRefineStepRad)};
          const double ll = LogLikelihoodOnCommonBeams(p, e, c);
          if (ll > best_ll) {
            best_ll = ll;
            best = c;
          }
        }
      }
    }
  }
  return best;
}

bool SemanticLocalizer::NearFreeCell(const Vec2& p) const {
  const OccupancyGrid& g = map_->grid;
  const CellIndex c = g.WorldToCell(p);
  const int r = static_cast<int>(std::ceil(kRefineReachM / g.resolution_m));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      if (g.Inside(c.x + dx, c.y + dy) && CellFree(g.At(c.x + dx, c.y + dy))) return true;
    }
  }
  return false;
}

double SemanticLocalizer::EvidenceLogOdds(const AmclParams& p, const Evidence& e, const Pose2& x,
                                          const Pose2& y, Pose2* y_fit) {
  // A twin pose with no free cell within the refinement's reach is inside a wall or off the
  // map: the robot cannot be (or have been) there.
  if (!NearFreeCell(y.Position())) {
    if (y_fit) *y_fit = y;
    return -kImpossibleLogOdds;
  }
  CommonBeams(e, x, y);
  const Pose2 fit = Refine(p, e, y);
  if (y_fit) *y_fit = fit;
  const Pose2 x_fit = Refine(p, e, x);
  return LogLikelihoodOnCommonBeams(p, e, fit) - LogLikelihoodOnCommonBeams(p, e, x_fit) +
         FreeSpaceLogOdds(e, x_fit, fit);
}

double SemanticLocalizer::FreeSpaceLogOdds(const Evidence& e, const Pose2& x,
                                           const Pose2& y) const {
  if (!(params_.twin_free_space_log_ratio > 0.0)) return 0.0;
  const double margin = params_.twin_free_space_margin_m;
  const double spread = params_.twin_free_space_spread_rad;
  const OccupancyGrid& g = map_->grid;
  const FreeSpaceCount at_x = CountBeamsThroughWalls(g, *e.beams, x, margin, spread);
  const FreeSpaceCount at_y = CountBeamsThroughWalls(g, *e.beams, y, margin, spread);
  const double checked = std::max(at_x.checked, at_y.checked);
  // Only a clear case speaks: one pose sends (almost) no beam through a wall, the other
  // many. Two poses that both send some are both off (a cluster's mean early on, a pose
  // beyond the refinement's reach), and their counts say how far off, not which is the place.
  const auto clean = [&](const FreeSpaceCount& c) {
    return c.through_walls <= params_.twin_free_space_consistent_fraction * checked;
  };
  const auto crossed = [&](const FreeSpaceCount& c) {
    return c.through_walls > 0 &&  // a scan without a beam to check says nothing
           c.through_walls >= params_.twin_free_space_violating_fraction * checked;
  };
  if (clean(at_x) && crossed(at_y)) return -params_.twin_free_space_log_ratio;
  if (clean(at_y) && crossed(at_x)) return params_.twin_free_space_log_ratio;
  return 0.0;
}

double SemanticLocalizer::ReplayLogOdds(const AmclParams& p, const Pose2& t) {
  double sum = 0.0;
  for (const PastUpdate& u : history_) {
    sum += EvidenceLogOdds(p, {&u.beams, u.frame}, u.estimate, t.Compose(u.estimate));
  }
  return sum;
}

void SemanticLocalizer::RememberUpdate(const Amcl& filter, const Pose2& estimate) {
  if (params_.twin_history_updates <= 0) return;
  PastUpdate u;
  u.estimate = estimate;
  u.beams = filter.last_beams();
  for (const SemanticObservation& z : proposal_.observations()) {
    SemanticObservation kept = z;
    kept.points_base.clear();
    u.frame.push_back(std::move(kept));
  }
  history_.push_back(std::move(u));
  while (history_.size() > static_cast<size_t>(params_.twin_history_updates)) {
    history_.pop_front();
  }
}

void SemanticLocalizer::GuardTwins(Amcl& filter) {
  if (!symmetries_ || filter.max_weight() < kGuardMaxWeight) return;
  Pose2 estimate = filter.estimate();
  if (tracking_ && PositionError(estimate, last_estimate_) > kEstimateJumpM) {
    twins_.clear();
    told_apart_.clear();
    history_.clear();
  }
  tracking_ = true;
  const size_t before = twins_.size();
  OpenTwins(estimate);
  const AmclParams& p = filter.params();
  for (size_t k = before; k < twins_.size() && !history_.empty(); ++k) {
    twins_[k].log_odds += ReplayLogOdds(p, twins_[k].transform);
  }
  OpenRivals(filter, estimate);

  // The evidence of this update: each hypothesis and the estimate at their best fit nearby.
  // Both on the beams that end on known cells at both poses, so that the two are scored on
  // the same evidence; each refined around its own pose on those beams. The twin is refined
  // around the symmetry's image each time, never from the last refinement: a twin that
  // followed its own best fit would random-walk off the copy.
  // A rival, with no exact transform, follows its refined fit.
  const Pose2 inverse_estimate = InversePose(estimate);
  const Evidence now = CurrentEvidence(filter);
  for (TwinHypothesis& t : twins_) {
    Pose2 fit;
    t.log_odds += EvidenceLogOdds(p, now, estimate, t.transform.Compose(estimate), &fit);
    if (t.rival) t.transform = fit.Compose(inverse_estimate);
  }
  for (size_t k = 0; k < twins_.size();) {
    // A rival follows its own fit and may walk onto the estimate: then it is the estimate,
    // not another place, and would hold convergence forever at its prior log odds.
    if (twins_[k].rival && PositionError(twins_[k].transform.Compose(estimate), estimate) <
                               params_.twin_separation_m) {
      twins_.erase(twins_.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    if (twins_[k].log_odds < -params_.twin_told_apart_log_ratio) {
      told_apart_.push_back(twins_[k].transform);
      twins_.erase(twins_.begin() + static_cast<std::ptrdiff_t>(k));
      ++stats_.twins_told_apart;
    } else {
      ++k;
    }
  }

  // A twin the updates prefer takes the belief: every particle moves by its transform, and
  // the hypotheses are re-expressed from the new estimate (the old one among them).
  size_t best = twins_.size();
  for (size_t k = 0; k < twins_.size(); ++k) {
    if (twins_[k].log_odds > params_.twin_switch_log_ratio &&
        (best == twins_.size() || twins_[k].log_odds > twins_[best].log_odds)) {
      best = k;
    }
  }
  // Among several twins the updates prefer, only one that outweighs every other by the same
  // margin: copies the evidence cannot yet tell apart from each other keep the belief where
  // it is, with its reported weight their share.
  if (best < twins_.size()) {
    for (size_t k = 0; k < twins_.size(); ++k) {
      if (k != best &&
          twins_[best].log_odds - twins_[k].log_odds <= params_.twin_switch_log_ratio) {
        best = twins_.size();
        break;
      }
    }
  }
  if (best < twins_.size()) {
    const Pose2 t = twins_[best].transform;
    const double l = twins_[best].log_odds;
    const Pose2 back = InversePose(t);
    const ParticleSet& ps = filter.particles();
    std::vector<Pose2> poses(ps.size());
    for (size_t i = 0; i < ps.size(); ++i) poses[i] = t.Compose(ps.Pose(i));
    std::vector<TwinHypothesis> moved;
    for (size_t k = 0; k < twins_.size(); ++k) {
      if (k != best) {
        moved.push_back(
            {twins_[k].transform.Compose(back), twins_[k].log_odds - l, twins_[k].rival});
      }
    }
    moved.push_back({back, -l, twins_[best].rival});
    for (Pose2& c : told_apart_) c = c.Compose(back);
    for (PastUpdate& u : history_) u.estimate = t.Compose(u.estimate);
    twins_ = std::move(moved);
    filter.SetParticles(poses);
    // The reported place (estimate_hysteresis) moves with the particles.
    if (reported_estimate_) reported_estimate_ = filter.estimate();
    estimate = t.Compose(estimate);
    ++stats_.twin_switches;
  }
  last_estimate_ = estimate;
  RememberUpdate(filter, estimate);
}

}  // namespace semloc
