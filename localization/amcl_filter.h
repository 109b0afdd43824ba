// Adaptive Monte Carlo localization: Augmented MCL (Probabilistic Robotics table 8.3; the
// paper's Algorithm 1) with KLD-sampling (table 8.4), as ROS amcl and nav2_amcl combine them.
// One filter update reads like the math:
//
//   Propagate  x_t[i] ~ p(x_t | u_t, x_t-1[i])                 Algorithm 1 line 4
//   Reweight   w_t[i] = w_t-1[i] p(z_t | x_t[i]); normalize;   lines 5-7
//              w_avg = sum_i w_t-1[i] p(z_t | x_t[i]) (weights summing to 1);
//              w_slow += a_slow (w_avg - w_slow), w_fast += a_fast (w_avg - w_fast)   lines 9-10
//   Resample   every resample_interval updates: each new particle is a random pose with
//              probability max(0, 1 - w_fast / w_slow), else a copy drawn with probability
//              proportional to weight (lines 11-18), until the KLD bound for the number of
//              occupied bins is met (table 8.4)
//   Estimate   the particle clusters (particle_clusters.h) of the belief, less the random
//              poses just injected (no measurement has weighed them yet); the estimate is
//              the heaviest cluster's mean and Max_weight its weight
//
// Choices the book leaves open; ROS amcl / nav2_amcl make the same ones unless said otherwise:
//  - An update runs only once the odometry moved more than update_min_d (Euclidean; ROS
//    compares |dx| and |dy| separately) or turned more than update_min_a since the last one.
//    The first reading sets the odometry reference and, without a motion step, weighs the
//    particles (and resamples, with resample_interval 1).
//  - w_avg is the marginal likelihood sum_i w_t-1[i] p(z | x[i]) / sum_i w_t-1[i] of the
//    normalized prior weights; with equal weights this is table 8.3's (1/M) sum p. (ROS
//    divides once more by the particle count, which makes w_fast / w_slow jump whenever KLD
//    changes the count.) The sum runs over the particles of the belief only, not over the
//    random poses injected at the last resampling: those are a search, not a prediction, and
//    counting their poor fit would lower w_fast, inject more, lower it further and spiral
//    into randomness. (ROS breaks that loop differently, by resetting both averages after
//    every injection; then a robot carried off gets one burst of random poses and, if that
//    misses, never another.) The averages' start-up bias is corrected (amcl_recovery.h).
//  - The estimate and Max_weight leave out the random poses injected at the last resampling,
//    for the same reason: ROS amcl clusters them with the copies at equal weight, so an
//    injection of 2 % holds Max_weight at 0.98 however the belief has collapsed. They count
//    from the next update on, once weighed and resampled.
//  - Resampling is systematic (table 4.4, O(N)): the maximum number of draws is taken by one
//    systematic pass and visited in random order (a partial Fisher-Yates shuffle) while the
//    KLD bound grows, so the first M of them are an unbiased sample for whatever M the bound
//    settles on, and exactly the systematic sample when M reaches max_particles. The random
//    order only decides which draws are taken; the copies are then written grouped by
//    source particle, a sequential pass (order within the set carries no meaning).
//  - KLD: z is the proper normal quantile of kld_z, and one occupied bin gives min_particles
//    (kld_sampling.h).
//
// Hooks for other proposal distributions (the semantic method): SetParticles replaces the
// belief, SetInjectionSampler replaces the sampler of random poses (initialisation and
// injection). Everything random is drawn from streams fixed by the seed: same seed, same
// readings, same particles, for any num_threads.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "localization/amcl_beams.h"
#include "localization/amcl_map.h"
#include "localization/amcl_parallel.h"
#include "localization/amcl_params.h"
#include "localization/amcl_recovery.h"
#include "localization/beam_model.h"
#include "localization/convergence.h"
#include "localization/kld_sampling.h"
#include "localization/likelihood_field_model.h"
#include "localization/motion_model_odometry.h"
#include "localization/particle_bins.h"
#include "localization/particle_clusters.h"
#include "localization/particle_set.h"
#include "robot/laser_scan.h"
#include "robot/odometry_reading.h"
#include "worlds/geometry.h"
#include "worlds/occupancy_grid.h"
#include "worlds/random.h"

namespace semloc {

// Draws one pose of a proposal distribution from the filter's random stream.
using PoseSampler = std::function<Pose2(Rng&)>;
// A second measurement model beside the laser (e.g. semantic landmarks): given the particles
// after the motion update, adds its log-likelihood log p(z' | x[i]) to log_likelihood[i],
// which holds the laser's. Sensors independent given the pose multiply (Probabilistic
// Robotics 6.2), so the filter weighs, averages (w_slow, w_fast) and resamples on the joint.
using ExtraLogLikelihood = std::function<void(const ParticleSet&, std::span<float>)>;

class Amcl {
 public:
  // Throws InputError (CheckAmclParams) for parameters out of range, and
  // std::invalid_argument when the map's distance cap is not laser_likelihood_max_dist.
  // The belief starts
  // uniform over the free space with max_particles particles (global localization);
  // InitializeGaussian tracks a known start instead.
  Amcl(std::shared_ptr<const AmclMap> map, const AmclParams& params, uint64_t seed);
  // Builds the map's distance field (MakeAmclMap) first.
  Amcl(const OccupancyGrid& grid, const AmclParams& params, uint64_t seed);
  ~Amcl();
  Amcl(const Amcl&) = delete;
  Amcl& operator=(const Amcl&) = delete;

  // --- The initial belief -------------------------------------------------------------
  // max_particles poses from the injection sampler (by default uniform over free cells).
  void InitializeGlobal();
  // max_particles poses around `mean`, independent normals in x, y and yaw. Defaults: ROS
  // amcl's initial_cov_xx = initial_cov_yy = 0.25 m^2, initial_cov_aa = (pi/12)^2.
  void InitializeGaussian(const Pose2& mean, double sigma_xy_m = 0.5,
                          double sigma_yaw_rad = M_PI / 12.0);
  // Replaces the belief by these poses with equal weights (any count >= 1; KLD-sampling
  // brings it within [min_particles, max_particles] at the next resampling).
  void SetParticles(std::span<const Pose2> poses);
  // Weighs the belief just set (SetParticles) by a measurement taken before the first update,
  // w_i proportional to exp(l_i), one log-likelihood per particle, and recomputes the estimate.
  // Unlike ApplyLogLikelihoods it leaves w_slow / w_fast alone: Augmented MCL's averages
  // start with the first filter update's likelihoods, whatever the initial belief was. A
  // non-finite maximum (nothing possible) keeps the weights equal.
  void WeighInitialBelief(std::span<const float> log_likelihood);
  // Replaces the sampler of random poses used by InitializeGlobal and by Augmented MCL's
  // injection; an empty function restores the uniform free-space sampler.
  void SetInjectionSampler(PoseSampler sampler);
  // Adds a measurement model to every Reweight (called once per filter update, only when the
  // scan has a usable beam); an empty function removes it.
  void SetExtraLogLikelihood(ExtraLogLikelihood model) { extra_log_likelihood_ = std::move(model); }
  // Augmented MCL's w_avg measured against the scan's perfect fit (the model's
  // PerfectFitLogLikelihood for the beams of the update) instead of absolutely. The absolute
  // likelihood of a right pose falls wherever fewer beams return (from a room into a long
  // corridor), which w_fast / w_slow cannot tell from a kidnapping; relative to the perfect
  // fit it falls only when the particles explain the scan worse than they could. Off by
  // default (ROS amcl's absolute w_avg); SemanticParams::recovery_relative_fit turns it on.
  void SetRecoveryRelativeFit(bool relative) { recovery_relative_fit_ = relative; }

  // --- The filter ---------------------------------------------------------------------
  // One filter update from the odometry and scan of the same instant, when the motion since
  // the last update passes update_min_d / update_min_a (or ForceUpdate was called). Returns
  // whether the filter updated; if not, nothing changed.
  bool Update(const OdometryReading& odom, const LaserScan& scan);
  // The next Update runs whatever the motion (ROS amcl's m_force_update).
  void ForceUpdate() { force_update_ = true; }

  // The steps of Update, for callers that drive them one by one (benchmarks, a replay).
  void Propagate(const Pose2& odom_prev, const Pose2& odom_now);
  // Weighs the particles with the scan, normalizes and updates w_slow / w_fast. A scan with
  // no usable beam changes nothing.
  void Reweight(const LaserScan& scan);
  // The same for log-likelihoods from any sensor model (one per particle): w_i *= exp(l_i),
  // normalize, update w_slow / w_fast. A hook for other measurements (semantic landmarks).
  void ApplyLogLikelihoods(std::span<const float> log_likelihood);
  void Resample();
  void ComputeEstimate();

  // --- Results ------------------------------------------------------------------------
  const ParticleSet& particles() const { return particles_; }
  size_t particle_count() const { return particles_.size(); }
  // Heaviest first; never empty once the belief is set.
  const std::vector<ParticleCluster>& clusters() const { return clusters_; }
  const ParticleCluster& best_cluster() const { return clusters_.front(); }
  Pose2 estimate() const { return best_cluster().mean; }
  // The paper's Max_weight: the heaviest cluster's share of the weight.
  double max_weight() const { return best_cluster().weight; }
  int iterations() const { return iterations_; }  // filter updates so far
  bool resampled_last_update() const { return resampled_; }
  // max(0, 1 - w_fast / w_slow) after the last reweighting (the injection probability).
  double injection_probability() const { return injection_probability_; }
  // log w_avg of the last reweighting (table 8.3 line 7, over the belief without the poses
  // just injected; relative to the scan's perfect fit with SetRecoveryRelativeFit): what
  // w_slow and w_fast averaged. NaN when the last update weighed nothing.
  double log_w_avg() const { return log_w_avg_; }
  // The same with the laser's likelihood alone, without the extra model (equal to log_w_avg
  // when there is none): the part of an alarm the extra model (the camera) did not raise.
  double log_w_avg_laser() const { return log_w_avg_laser_; }
  // The running averages of the likelihood (empty before the first reweighting).
  const LikelihoodAverage& w_slow() const { return w_slow_; }
  const LikelihoodAverage& w_fast() const { return w_fast_; }
  const AmclParams& params() const { return params_; }
  // The beams the last update weighed the particles with (empty before the first).
  const ScanBeams& last_beams() const { return beams_; }
  const AmclMap& map() const { return *map_; }
  const std::shared_ptr<const AmclMap>& shared_map() const { return map_; }

 private:
  Pose2 SampleInjectedPose();
  // ApplyLogLikelihoods with w_avg taken relative to exp(log_reference).
  void ApplyLogLikelihoods(std::span<const float> log_likelihood, double log_reference);
  // log of the belief's mean likelihood exp(l_i) under the current weights, over the
  // particles not just injected; NaN when none is possible.
  double BeliefLogMeanLikelihood(std::span<const float> log_likelihood) const;
  // A new belief: equal weights, no injected particles, fresh averages, new estimate.
  void BeliefReplaced();
  uint64_t MotionStreamSeed() const;

  std::shared_ptr<const AmclMap> map_;
  AmclParams params_;
  uint64_t seed_;
  Rng rng_;  // initialisation, resampling and injection (sequential)
  std::unique_ptr<AmclWorkers> workers_;
  OdometryMotionModelSoa motion_;
  std::unique_ptr<LikelihoodFieldModel> likelihood_field_;
  std::unique_ptr<BeamModel> beam_model_;
  KldParams kld_;
  PoseSampler injection_sampler_;
  ExtraLogLikelihood extra_log_likelihood_;

  ParticleSet particles_, next_;
  ParticleSet belief_view_;  // the particles less the injected ones (ComputeEstimate)
  std::vector<float> log_likelihood_;
  std::vector<float> laser_log_likelihood_;  // the laser's part, kept when an extra model adds
  std::vector<uint32_t> draws_;       // systematic draws (particle indices), then in random order
  std::vector<uint32_t> copies_;      // copies of each particle in the new set
  std::vector<uint64_t> source_bin_;  // histogram bin of each particle
  std::vector<Pose2> injected_poses_;
  ScanBeams beams_;
  BinSet kld_bins_;  // bins occupied by the new set (KLD's k)
  ParticleClusterer clusterer_;
  std::vector<ParticleCluster> clusters_;

  bool has_odom_ = false;
  Pose2 odom_ref_;
  bool force_update_ = false;
  int iterations_ = 0;
  uint64_t motion_updates_ = 0;
  int updates_since_resample_ = 0;
  bool resampled_ = false;
  LikelihoodAverage w_slow_, w_fast_;
  bool recovery_relative_fit_ = false;
  double injection_probability_ = 0.0;
  double log_w_avg_ = NAN, log_w_avg_laser_ = NAN;  // of the last reweighting
  // 1 for the particles that are random poses injected at the last resampling.
  std::vector<uint8_t> injected_, next_injected_;
  // Whether those poses (injected_poses_) are still unweighed: no update since the
  // resampling that drew them (with resample_interval > 1 later updates weigh them first).
  bool injected_unweighed_ = false;
};

// What a ConvergenceTracker is fed after an update: the heaviest cluster's weight, spread
// and mean, and the particle count, with the time and ground truth of the update.
ConvergenceSample MakeConvergenceSample(const Amcl& amcl, double sim_time_s, const Pose2& truth);

}  // namespace semloc
