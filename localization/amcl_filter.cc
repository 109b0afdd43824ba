#include "localization/amcl_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "localization/fast_rng.h"
#include "localization/kld_sampling.h"
#include "localization/resampling.h"

namespace semloc {

Amcl::Amcl(std::shared_ptr<const AmclMap> map, const AmclParams& params, uint64_t seed)
    : map_(std::move(map)),
      params_(params),
      seed_(seed),
      rng_(seed, 0),
      motion_(OdometryMotionModelParams{params.odom_alpha1, params.odom_alpha2, params.odom_alpha3,
                                        params.odom_alpha4}),
      w_slow_(params.recovery_alpha_slow),
      w_fast_(params.recovery_alpha_fast) {
  CheckAmclParams(params_, "AmclParams");
  if (map_->max_distance_m != params_.laser_likelihood_max_dist) {
    throw std::invalid_argument(
        "Amcl: the map's distance field is capped at " + std::to_string(map_->max_distance_m) +
        " m but laser_likelihood_max_dist is " + std::to_string(params_.laser_likelihood_max_dist) +
        " m; build the map with MakeAmclMap(grid, params.laser_likelihood_max_dist)");
  }
  if (params_.num_threads > 1) workers_ = std::make_unique<AmclWorkers>(params_.num_threads);
  switch (params_.laser_model_type) {
    case LaserModelType::kLikelihoodField:
    case LaserModelType::kLikelihoodFieldProb:
      likelihood_field_ = std::make_unique<LikelihoodFieldModel>(
          map_,
          LikelihoodFieldParams{params_.laser_z_hit, params_.laser_z_rand, params_.laser_sigma_hit,
                                params_.laser_model_type == LaserModelType::kLikelihoodFieldProb});
      break;
    case LaserModelType::kBeam:
      beam_model_ = std::make_unique<BeamModel>(
          map_, BeamModelParams{params_.laser_z_hit, params_.laser_z_short, params_.laser_z_rand,
                                params_.laser_sigma_hit, params_.laser_lambda_short});
      break;
  }
  kld_ = KldParams{params_.kld_err, InverseNormalCdf(params_.kld_z), params_.min_particles,
                   params_.max_particles};
  const size_t capacity = static_cast<size_t>(params_.max_particles);
  particles_.Reserve(capacity);
  next_.Reserve(capacity);
  log_likelihood_.reserve(capacity);
  injected_.reserve(capacity);
  next_injected_.reserve(capacity);
  draws_.resize(capacity);
  copies_.reserve(capacity);
  source_bin_.reserve(capacity);
  injected_poses_.reserve(capacity);
  InitializeGlobal();
}

Amcl::Amcl(const OccupancyGrid& grid, const AmclParams& params, uint64_t seed)
    : Amcl(MakeAmclMap(grid, params.laser_likelihood_max_dist), params, seed) {}

Amcl::~Amcl() = default;

// --- The initial belief ----------------------------------------------------------------

Pose2 Amcl::SampleInjectedPose() {
  return injection_sampler_ ? injection_sampler_(rng_) : SampleFreePose(*map_, rng_);
}

void Amcl::InitializeGlobal() {
  particles_.Resize(static_cast<size_t>(params_.max_particles));
  for (size_t i = 0; i < particles_.size(); ++i) particles_.SetPose(i, SampleInjectedPose());
  BeliefReplaced();
}

void Amcl::InitializeGaussian(const Pose2& mean, double sigma_xy_m, double sigma_yaw_rad) {
  particles_.Resize(static_cast<size_t>(params_.max_particles));
  for (size_t i = 0; i < particles_.size(); ++i) {
    const double x = rng_.Normal(mean.x, sigma_xy_m);
    const double y = rng_.Normal(mean.y, sigma_xy_m);
    const double yaw = rng_.Normal(mean.yaw_rad, sigma_yaw_rad);
    particles_.SetPose(i, {x, y, yaw});
  }
  BeliefReplaced();
}

void Amcl::SetParticles(std::span<const Pose2> poses) {
  assert(!poses.empty());
  const size_t n = poses.size();
  particles_.Resize(n);
  for (size_t i = 0; i < n; ++i) particles_.SetPose(i, poses[i]);
  BeliefReplaced();
}

void Amcl::WeighInitialBelief(std::span<const float> log_likelihood) {
  const size_t n = particles_.size();
  assert(log_likelihood.size() == n);
  float max_ll = -INFINITY;
  for (const float l : log_likelihood) max_ll = std::max(max_ll, l);
  if (!std::isfinite(max_ll)) return;
  double total = 0.0;
  float* const w = particles_.weight.data();
  for (size_t i = 0; i < n; ++i) {
    w[i] = std::exp(log_likelihood[i] - max_ll);
    total += w[i];
  }
  const float inv_total = static_cast<float>(1.0 / total);  // total >= 1: the maximum's term
  for (size_t i = 0; i < n; ++i) w[i] *= inv_total;
  ComputeEstimate();
}

void Amcl::BeliefReplaced() {
  particles_.SetUniformWeights();
  injected_.assign(particles_.size(), 0);
  injected_unweighed_ = false;
  w_slow_.Reset();
  w_fast_.Reset();
  injection_probability_ = 0.0;
  ComputeEstimate();
}

void Amcl::SetInjectionSampler(PoseSampler sampler) { injection_sampler_ = std::move(sampler); }

// --- The filter --------------------------------------------------------------------------

bool Amcl::Update(const OdometryReading& odom, const LaserScan& scan) {
  if (has_odom_) {
    const double dx = odom.pose.x - odom_ref_.x;
    const double dy = odom.pose.y - odom_ref_.y;
    const double dyaw = NormalizeAngle(odom.pose.yaw_rad - odom_ref_.yaw_rad);
    const bool moved =
        std::hypot(dx, dy) > params_.update_min_d || std::abs(dyaw) > params_.update_min_a;
    if (!moved && !force_update_) return false;
    Propagate(odom_ref_, odom.pose);
  }
  has_odom_ = true;
  force_update_ = false;
  odom_ref_ = odom.pose;

  Reweight(scan);
  resampled_ = false;
  if (++updates_since_resample_ >= params_.resample_interval) {
    Resample();
    updates_since_resample_ = 0;
    resampled_ = true;
  }
  ComputeEstimate();
  ++iterations_;
  return true;
}

uint64_t Amcl::MotionStreamSeed() const {
  uint64_t s = seed_ ^ (0xA0761D6478BD642Full * (motion_updates_ + 1));
  return FastRng::SplitMix64(s);
}

void Amcl::Propagate(const Pose2& odom_prev, const Pose2& odom_now) {
  motion_.Propagate(odom_prev, odom_now, MotionStreamSeed(), particles_, workers_.get());
  ++motion_updates_;
}

void Amcl::Reweight(const LaserScan& scan) {
  SelectBeams(scan, params_.laser_max_beams, params_.laser_min_range, params_.laser_max_range,
              &beams_);
  log_w_avg_ = log_w_avg_laser_ = NAN;  // stay so when nothing is measured
  if (beams_.empty()) return;           // nothing was measured: the belief stays as it is
  log_likelihood_.resize(particles_.size());
  if (likelihood_field_) {
    likelihood_field_->LogLikelihoods(beams_, particles_, log_likelihood_, workers_.get());
  } else {
    beam_model_->LogLikelihoods(beams_, particles_, log_likelihood_, workers_.get());
  }
  if (extra_log_likelihood_) {
    laser_log_likelihood_.assign(log_likelihood_.begin(), log_likelihood_.end());
    extra_log_likelihood_(particles_, log_likelihood_);
  }
  double log_reference = 0.0;
  if (recovery_relative_fit_) {
    log_reference = likelihood_field_ ? likelihood_field_->PerfectFitLogLikelihood(beams_)
                                      : beam_model_->PerfectFitLogLikelihood(beams_);
  }
  // The laser's own w_avg, on the prior weights (before ApplyLogLikelihoods replaces them).
  const double log_w_avg_laser =
      extra_log_likelihood_ ? BeliefLogMeanLikelihood(laser_log_likelihood_) - log_reference : NAN;
  ApplyLogLikelihoods(log_likelihood_, log_reference);
  if (extra_log_likelihood_) log_w_avg_laser_ = log_w_avg_laser;
}

double Amcl::BeliefLogMeanLikelihood(std::span<const float> log_likelihood) const {
  // log (sum_i w_i exp(l_i) / sum_i w_i) over the particles not just injected.
  const size_t n = particles_.size();
  float max_ll = -INFINITY;
  for (size_t i = 0; i < n; ++i) {
    if (!injected_[i]) max_ll = std::max(max_ll, log_likelihood[i]);
  }
  if (!std::isfinite(max_ll)) return NAN;
  double prior = 0.0, posterior = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (injected_[i]) continue;
    prior += particles_.weight[i];
    posterior += particles_.weight[i] * std::exp(log_likelihood[i] - max_ll);
  }
  if (!(prior > 0.0 && posterior > 0.0)) return NAN;
  return static_cast<double>(max_ll) + std::log(posterior) - std::log(prior);
}

void Amcl::ApplyLogLikelihoods(std::span<const float> log_likelihood) {
  ApplyLogLikelihoods(log_likelihood, 0.0);
}

void Amcl::ApplyLogLikelihoods(std::span<const float> log_likelihood, double log_reference) {
  const size_t n = particles_.size();
  assert(log_likelihood.size() == n);
  log_w_avg_ = log_w_avg_laser_ = NAN;
  // w_i <- w_i p_i / sum_j w_j p_j, with p_i = exp(l_i) scaled by exp(-max l) first.
  float max_ll = -INFINITY;
  for (const float l : log_likelihood) max_ll = std::max(max_ll, l);
  if (!std::isfinite(max_ll)) return;  // every particle impossible: no information to use
  injected_unweighed_ = false;         // the poses injected last have a weight of their own
  double total = 0.0;
  double belief_prior = 0.0, belief_posterior = 0.0;  // over the non-injected particles
  float* const w = particles_.weight.data();
  for (size_t i = 0; i < n; ++i) {
    const float prior = w[i];
    w[i] = prior * std::exp(log_likelihood[i] - max_ll);
    total += w[i];
    if (!injected_[i]) {
      belief_prior += prior;
      belief_posterior += w[i];
    }
  }
  if (!(total > 0.0)) {
    // All prior weight sat on particles the scan rules out: start over from equal weights
    // (ROS amcl does the same for a zero total).
    particles_.SetUniformWeights();
    return;
  }
  const float inv_total = static_cast<float>(1.0 / total);
  for (size_t i = 0; i < n; ++i) w[i] *= inv_total;

  // Lines 7, 9, 10 in the log domain: log w_avg = max l + log (sum_i w_i exp(l_i - max l)
  // / sum_i w_i) over the belief's particles.
  if (belief_posterior > 0.0 && belief_prior > 0.0) {
    const double log_w_avg = static_cast<double>(max_ll) + std::log(belief_posterior) -
                             std::log(belief_prior) - log_reference;
    w_slow_.Add(log_w_avg);
    w_fast_.Add(log_w_avg);
    log_w_avg_ = log_w_avg;
    if (!extra_log_likelihood_) log_w_avg_laser_ = log_w_avg;
  }
  injection_probability_ = InjectionProbability(w_slow_, w_fast_);
}

void Amcl::Resample() {
  const size_t n = particles_.size();
  const size_t max_n = static_cast<size_t>(params_.max_particles);
  const double p_inject = injection_probability_;

  // One systematic pass yields the maximum number of copies (table 4.4); copies of one
  // particle are adjacent, so the copy counts come out of a sequential scan.
  SystematicResample(particles_.weight, rng_, std::span<uint32_t>(draws_.data(), max_n));
  copies_.assign(n, 0);
  for (size_t k = 0; k < max_n; ++k) ++copies_[draws_[k]];
  source_bin_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    source_bin_[i] = PoseBin(particles_.x_m[i], particles_.y_m[i], particles_.yaw_rad[i]);
  }

  // The draws, in random order (a partial Fisher-Yates shuffle), fill the new set until the
  // KLD bound for the bins occupied so far is met (table 8.4); each slot is instead a random
  // pose with probability p_inject (Algorithm 1 lines 12-13).
  FastRng order(rng_.Bits(), 0x5eed);
  kld_bins_.Reset();
  injected_poses_.clear();
  int limit = KldSampleLimit(0, kld_);
  size_t m = 0, drawn = 0;
  while (m < max_n) {
    uint64_t bin;
    if (p_inject > 0.0 && rng_.Uniform() < p_inject) {
      const Pose2 p = SampleInjectedPose();  // line 13
      const Pose2 stored{static_cast<float>(p.x), static_cast<float>(p.y),
                         static_cast<float>(NormalizeAngle(p.yaw_rad))};
      injected_poses_.push_back(stored);
      bin = PoseBin(static_cast<float>(stored.x), static_cast<float>(stored.y),
                    static_cast<float>(stored.yaw_rad));
    } else {
      // Uniform in [drawn, max_n) by Lemire's multiply-shift on 32 random bits.
      const uint64_t range = max_n - drawn;
      const size_t pick = drawn + static_cast<size_t>(((order.Bits() >> 32) * range) >> 32);
      std::swap(draws_[drawn], draws_[pick]);
      bin = source_bin_[draws_[drawn]];  // lines 15-16
      ++drawn;
    }
    kld_bins_.Insert(bin);
    ++m;
    // The bound only grows with the number of bins, so a stale bound that m has not reached
    // yet is not reached by the current one either: recompute only when m catches up.
    if (m >= static_cast<size_t>(limit)) {
      limit = KldSampleLimit(static_cast<int>(kld_bins_.size()), kld_);
      if (m >= static_cast<size_t>(limit)) break;
    }
  }

  // The new set: the drawn copies grouped by source (a sequential copy; all draws taken:
  // exactly the systematic counts), then the injected poses.
  if (drawn < max_n) {
    std::fill(copies_.begin(), copies_.end(), 0);
    for (size_t k = 0; k < drawn; ++k) ++copies_[draws_[k]];
  }
  next_.Resize(m);
  next_injected_.resize(m);
  size_t out = 0;
  for (size_t j = 0; j < n; ++j) {
    for (uint32_t c = copies_[j]; c > 0; --c, ++out) {
      next_.x_m[out] = particles_.x_m[j];
      next_.y_m[out] = particles_.y_m[j];
      next_.yaw_rad[out] = particles_.yaw_rad[j];
      next_injected_[out] = 0;
    }
  }
  for (const Pose2& p : injected_poses_) {
    next_.x_m[out] = static_cast<float>(p.x);
    next_.y_m[out] = static_cast<float>(p.y);
    next_.yaw_rad[out] = static_cast<float>(p.yaw_rad);
    next_injected_[out] = 1;
    ++out;
  }
  assert(out == m);
  next_.SetUniformWeights();
  std::swap(particles_, next_);
  std::swap(injected_, next_injected_);
  injected_unweighed_ = !injected_poses_.empty();
}

void Amcl::ComputeEstimate() {
  // The estimate and Max_weight are the belief's. The random poses injected at the last
  // resampling are a search that no measurement has weighed yet (as for w_avg); counted now
  // at the weight of a resampled copy, 2 % of them would hold Max_weight at 0.98 whatever
  // the belief. They join it when the next update weighs them and resampling copies the
  // ones that fit.
  const size_t n = particles_.size();
  const size_t injected = injected_unweighed_ ? injected_poses_.size() : 0;
  if (injected == 0 || injected == n) {  // nothing to leave out, or nothing else
    clusterer_.Cluster(particles_, &clusters_);
    return;
  }
  belief_view_.Resize(n - injected);
  size_t out = 0;
  for (size_t i = 0; i < n; ++i) {
    if (injected_[i]) continue;
    belief_view_.x_m[out] = particles_.x_m[i];
    belief_view_.y_m[out] = particles_.y_m[i];
    belief_view_.yaw_rad[out] = particles_.yaw_rad[i];
    belief_view_.weight[out] = particles_.weight[i];
    ++out;
  }
  clusterer_.Cluster(belief_view_, &clusters_);
}

ConvergenceSample MakeConvergenceSample(const Amcl& amcl, double sim_time_s, const Pose2& truth) {
  ConvergenceSample s;
  s.sim_time_s = sim_time_s;
  s.max_weight = amcl.max_weight();
  s.spread_m = PositionSpread(amcl.best_cluster());
  s.estimate = amcl.estimate();
  s.truth = truth;
  s.particle_count = static_cast<int>(amcl.particle_count());
  return s;
}

}  // namespace semloc
