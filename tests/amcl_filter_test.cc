// The filter end to end on simulated readings: tracking, global localization, the kidnapped
// robot, update gating, the hooks for other proposals, determinism and thread invariance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "localization/amcl_filter.h"
#include "localization/convergence.h"
#include "tests/amcl_test_support.h"

namespace semloc {
namespace {

using amcl_testing::MakeTestWorld;
using amcl_testing::RandomClearPose;
using amcl_testing::RunTrial;
using amcl_testing::ScanSpec;
using amcl_testing::SimulateScan;
using amcl_testing::TestWorld;
using amcl_testing::TrialLog;
using amcl_testing::WanderingRobot;

const TestWorld& Office() {
  // Six offices of one size, each furnished differently (similarity 0): a building in which
  // what the laser sees identifies the place, given time.
  static const TestWorld w = MakeTestWorld("office", 6, 0.0, 1);
  return w;
}

double Max(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }
double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// The simulated odometry drifts by a few percent (amcl_test_support.h); alphas of 0.05 model
// that, where nav2's 0.2 assume an odometry four times worse.
AmclParams MatchedOdometry(AmclParams p = {}) {
  p.odom_alpha1 = p.odom_alpha2 = p.odom_alpha3 = p.odom_alpha4 = 0.05;
  return p;
}

// Augmented MCL on, at the ROS wiki's suggested rates (recovery_alpha_slow 0.001, fast 0.1);
// nav2's defaults leave it off.
AmclParams WithRecovery(AmclParams p = {}) {
  p.recovery_alpha_slow = 0.001;
  p.recovery_alpha_fast = 0.1;
  return p;
}

TEST(AmclTracking, KnownStartKeepsErrorBelowTenCentimetresOnALongRun) {
  const TestWorld& w = Office();
  Rng pick(5);
  const Pose2 start = RandomClearPose(*w.map, pick);
  AmclParams p;  // nav2 defaults, with the product of beam probabilities
  p.laser_model_type = LaserModelType::kLikelihoodFieldProb;
  Amcl amcl(w.map, p, 42);
  amcl.InitializeGaussian(start, 0.05, 0.05);
  WanderingRobot robot(w.map, start, 3);
  const TrialLog log = RunTrial(amcl, robot, w, 800, 9);
  ASSERT_EQ(log.error_m.size(), 800u);
  EXPECT_GT(robot.distance_m(), 50.0);
  EXPECT_LT(Max(log.error_m), 0.1);
  EXPECT_LT(Max(log.error_yaw), 0.1);
  EXPECT_LT(Mean(log.error_m), 0.05);
}

TEST(AmclTracking, RosWeightingTracksAKnownStart) {
  // ROS's 1 + sum pz^3 is much flatter than the product (a 0.4 m error costs it only ~25 %
  // of the weight on this map), so it tracks more loosely.
  const TestWorld& w = Office();
  Rng pick(5);
  const Pose2 start = RandomClearPose(*w.map, pick);
  Amcl amcl(w.map, MatchedOdometry(), 42);
  amcl.InitializeGaussian(start, 0.05, 0.05);
  WanderingRobot robot(w.map, start, 3);
  const TrialLog log = RunTrial(amcl, robot, w, 300, 9);
  EXPECT_LT(Max(log.error_m), 0.25);
  EXPECT_LT(Mean(log.error_m), 0.1);
}

TEST(AmclGlobal, LocalizesInANonSimilarBuildingFromAUniformStart) {
  const TestWorld& w = Office();
  for (int trial = 0; trial < 2; ++trial) {
    Rng pick(100 + trial);
    const Pose2 start = RandomClearPose(*w.map, pick);
    AmclParams p = MatchedOdometry();  // ROS weighting
    p.max_particles = 8000;
    Amcl amcl(w.map, p, 42 + trial);  // uniform over the free space
    EXPECT_EQ(amcl.particle_count(), 8000u);
    WanderingRobot robot(w.map, start, 3 + trial);
    const TrialLog log = RunTrial(amcl, robot, w, 300, 9 + trial);
    const ConvergenceSummary& s = log.summary;
    EXPECT_TRUE(s.converged) << "trial " << trial;
    EXPECT_TRUE(s.success) << "trial " << trial << " final error " << s.final_error_m;
    EXPECT_GT(*s.converged_iteration, 5) << "a uniform start cannot converge at once";
    EXPECT_LT(s.final_error_m, 0.2);
    EXPECT_LT(log.particle_count.back(), 1000) << "KLD shrinks the converged set";
  }
}

// Tracks for 30 updates, carries the robot 4+ m away, runs `after` updates; returns whether
// the estimate ends within 0.5 m and stayed there for the last 20 updates.
bool RecoversFromKidnapping(int scenario, bool recovery, int after) {
  const TestWorld& w = Office();
  Rng pick(200 + scenario);
  const Pose2 start = RandomClearPose(*w.map, pick);
  AmclParams p = recovery ? WithRecovery(MatchedOdometry()) : MatchedOdometry();
  p.max_particles = 5000;
  Amcl amcl(w.map, p, 42 + scenario);
  amcl.InitializeGaussian(start, 0.1, 0.1);
  WanderingRobot robot(w.map, start, 3 + scenario);
  const TrialLog before = RunTrial(amcl, robot, w, 30, 9 + scenario);
  EXPECT_LT(before.error_m.back(), 0.3) << "tracking before the kidnapping";
  Pose2 there = RandomClearPose(*w.map, pick);
  while (PositionError(there, robot.truth()) < 4.0) there = RandomClearPose(*w.map, pick);
  robot.Teleport(there);
  const TrialLog log = RunTrial(amcl, robot, w, after, 19 + scenario);
  const size_t n = log.error_m.size();
  for (size_t i = n - 20; i < n; ++i) {
    if (log.error_m[i] > 0.5) return false;
  }
  return true;
}

TEST(AmclKidnapped, RecoversWithRecoveryOnAndNotWithout) {
  int recovered_on = 0, recovered_off = 0;
  // Of ten scenarios, recovery brings back five within 300 updates (these three among them)
  // and none recovers without it.
  for (const int scenario : {3, 6, 8}) {
    recovered_on += RecoversFromKidnapping(scenario, true, 300);
    recovered_off += RecoversFromKidnapping(scenario, false, 300);
  }
  EXPECT_GE(recovered_on, 2);
  EXPECT_EQ(recovered_off, 0);
}

TEST(AmclUpdate, RunsOnlyAfterEnoughMotion) {
  const TestWorld& w = Office();
  AmclParams p;
  p.max_particles = 500;
  Amcl amcl(w.map, p, 1);
  Rng rng(2);
  const Pose2 at = RandomClearPose(*w.map, rng);
  const LaserScan scan = SimulateScan(w.grid, at, ScanSpec{}, rng);
  OdometryReading odom;
  EXPECT_TRUE(amcl.Update(odom, scan));  // the first reading weighs the particles
  odom.pose = {0.2, 0.1, 0.0};           // 0.22 m < update_min_d
  EXPECT_FALSE(amcl.Update(odom, scan));
  odom.pose = {0.2, 0.1, 0.15};  // 0.15 rad < update_min_a
  EXPECT_FALSE(amcl.Update(odom, scan));
  EXPECT_EQ(amcl.iterations(), 1);
  odom.pose = {0.25, 0.1, 0.15};  // 0.27 m since the last update
  EXPECT_TRUE(amcl.Update(odom, scan));
  odom.pose = {0.25, 0.1, 0.4};  // 0.25 rad
  EXPECT_TRUE(amcl.Update(odom, scan));
  amcl.ForceUpdate();
  EXPECT_TRUE(amcl.Update(odom, scan));
  EXPECT_FALSE(amcl.Update(odom, scan));
  EXPECT_EQ(amcl.iterations(), 4);
}

TEST(AmclHooks, ReplacedParticlesAndInjectionSampler) {
  const TestWorld& w = Office();
  AmclParams p;
  p.max_particles = 1000;
  Amcl amcl(w.map, p, 1);
  // A proposal concentrated in one 1 m square (as a landmark-guided sampler would be).
  amcl.SetInjectionSampler([](Rng& rng) {
    return Pose2{rng.Uniform(2.0, 3.0), rng.Uniform(4.0, 5.0), rng.Uniform(-M_PI, M_PI)};
  });
  amcl.InitializeGlobal();
  ASSERT_EQ(amcl.particle_count(), 1000u);
  for (size_t i = 0; i < amcl.particle_count(); ++i) {
    const Pose2 q = amcl.particles().Pose(i);
    ASSERT_TRUE(q.x >= 2.0 && q.x <= 3.0 && q.y >= 4.0 && q.y <= 5.0);
  }
  EXPECT_NEAR(amcl.estimate().x, 2.5, 0.1);
  const std::vector<Pose2> poses = {{1, 1, 0}, {1.01, 1, 0}, {1, 1.01, 0.01}};
  amcl.SetParticles(poses);
  EXPECT_EQ(amcl.particle_count(), 3u);
  EXPECT_NEAR(amcl.max_weight(), 1.0, 1e-9);
  EXPECT_NEAR(amcl.estimate().x, 1.0033, 1e-3);
  // An empty sampler restores the uniform free-space one.
  amcl.SetInjectionSampler({});
  amcl.InitializeGlobal();
  double min_x = 1e9, max_x = -1e9;
  for (size_t i = 0; i < amcl.particle_count(); ++i) {
    min_x = std::min<double>(min_x, amcl.particles().x_m[i]);
    max_x = std::max<double>(max_x, amcl.particles().x_m[i]);
  }
  EXPECT_GT(max_x - min_x, 8.0);
}

TEST(AmclHooks, InjectedPosesJoinTheEstimateOnlyOnceWeighed) {
  const TestWorld& w = Office();
  AmclParams p = WithRecovery();
  p.max_particles = 2000;
  Amcl amcl(w.map, p, 3);
  Rng rng(4);
  const Pose2 start = RandomClearPose(*w.map, rng);
  Pose2 far = RandomClearPose(*w.map, rng), other = RandomClearPose(*w.map, rng);
  while (PositionError(far, start) < 3.0) far = RandomClearPose(*w.map, rng);
  while (PositionError(other, start) < 3.0) other = RandomClearPose(*w.map, rng);
  // Every random pose lands within 0.1 m of `far`: the injected ones make a cluster of their own.
  amcl.SetInjectionSampler([&](Rng& r) {
    return Pose2{far.x + r.Uniform(-0.1, 0.1), far.y + r.Uniform(-0.1, 0.1), far.yaw_rad};
  });
  amcl.InitializeGaussian(start, 0.05, 0.02);
  const OdometryReading odom;  // the robot stands still; ForceUpdate runs the updates
  for (int i = 0; i < 20; ++i) {
    amcl.ForceUpdate();
    ASSERT_TRUE(amcl.Update(odom, SimulateScan(w.grid, start, ScanSpec{}, rng)));
  }
  ASSERT_EQ(amcl.injection_probability(), 0.0);
  // The scans now come from elsewhere: the fit drops and Augmented MCL injects, a few percent
  // at the first such update (w_fast moves a tenth of the way).
  amcl.ForceUpdate();
  ASSERT_TRUE(amcl.Update(odom, SimulateScan(w.grid, other, ScanSpec{}, rng)));
  ASSERT_GE(amcl.injection_probability(), 0.03);
  ASSERT_TRUE(amcl.resampled_last_update());
  int near_far = 0;
  for (size_t i = 0; i < amcl.particle_count(); ++i) {
    near_far += PositionError(amcl.particles().Pose(i), far) < 0.5;
  }
  const double injected_share =
      static_cast<double>(near_far) / static_cast<double>(amcl.particle_count());
  EXPECT_GE(injected_share, 0.02);
  // Max_weight and the estimate are the belief's, which stays one cluster about the start;
  // counted at a resampled copy's weight, the random poses would hold it at 1 - their share.
  EXPECT_GT(amcl.max_weight(), 0.99);
  EXPECT_GT(amcl.max_weight(), 1.0 - 0.5 * injected_share);
  EXPECT_LT(PositionError(amcl.estimate(), start), 0.2);
  // The next update weighs them (a bad fit at `far`) and they are in the belief from then on.
  amcl.ForceUpdate();
  ASSERT_TRUE(amcl.Update(odom, SimulateScan(w.grid, other, ScanSpec{}, rng)));
  double weight_near_far = 0.0;
  for (const ParticleCluster& c : amcl.clusters()) {
    if (PositionError(c.mean, far) < 0.5) weight_near_far += c.weight;
  }
  EXPECT_GT(weight_near_far, 0.0);
}

TEST(AmclHooks, LogWAvgIsTheBeliefsMeanLikelihoodAndItsLaserPart) {
  const TestWorld& w = Office();
  AmclParams p = WithRecovery();
  p.max_particles = 500;
  Amcl amcl(w.map, p, 5);
  Rng rng(6);
  const Pose2 start = RandomClearPose(*w.map, rng);
  amcl.InitializeGaussian(start, 0.05, 0.02);
  const OdometryReading odom;
  EXPECT_TRUE(std::isnan(amcl.log_w_avg()));  // nothing weighed yet
  // The laser alone: both are log w_avg, which w_slow and w_fast average (one update: equal).
  amcl.ForceUpdate();
  ASSERT_TRUE(amcl.Update(odom, SimulateScan(w.grid, start, ScanSpec{}, rng)));
  ASSERT_TRUE(std::isfinite(amcl.log_w_avg()));
  EXPECT_EQ(amcl.log_w_avg(), amcl.log_w_avg_laser());
  EXPECT_NEAR(amcl.w_fast().Log(), amcl.log_w_avg(), 1e-9);
  // An extra model that multiplies half of the particles' likelihoods by e^-2 and leaves the
  // rest: log w_avg = laser part + log(mean of the factors) when the laser likelihoods do not
  // depend on which half (the particles alternate, so each half samples the same belief).
  // Checked against the mean computed here from the laser alone.
  std::vector<float> laser;
  std::vector<float> prior;
  amcl.SetExtraLogLikelihood([&](const ParticleSet& ps, std::span<float> ll) {
    laser.assign(ll.begin(), ll.end());
    prior.assign(ps.weight.begin(), ps.weight.end());
    for (size_t i = 0; i < ll.size(); i += 2) ll[i] -= 2.0f;
  });
  amcl.ForceUpdate();
  ASSERT_TRUE(amcl.Update(odom, SimulateScan(w.grid, start, ScanSpec{}, rng)));
  ASSERT_FALSE(laser.empty());
  double lmax = -INFINITY;
  for (const float l : laser) lmax = std::max<double>(lmax, l);
  double sum_w = 0.0, laser_sum = 0.0, both_sum = 0.0;
  for (size_t i = 0; i < laser.size(); ++i) {
    const double e = std::exp(laser[i] - lmax);
    sum_w += prior[i];
    laser_sum += prior[i] * e;
    both_sum += prior[i] * e * (i % 2 == 0 ? std::exp(-2.0) : 1.0);
  }
  EXPECT_NEAR(amcl.log_w_avg_laser(), lmax + std::log(laser_sum / sum_w), 1e-4);
  EXPECT_NEAR(amcl.log_w_avg(), lmax + std::log(both_sum / sum_w), 1e-4);
  // Roughly half the mass loses a factor e^-2: log((1 + e^-2) / 2), -0.57.
  EXPECT_NEAR(amcl.log_w_avg() - amcl.log_w_avg_laser(), std::log((1.0 + std::exp(-2.0)) / 2.0),
              0.1);
}

TEST(AmclHooks, AnInitialBeliefWeighedByAMeasurementBeforeTheFirstUpdate) {
  const TestWorld& w = Office();
  AmclParams p;
  p.max_particles = 1000;
  Amcl amcl(w.map, p, 1);
  // Two places 3 m apart; a measurement taken before the first update favours the second by
  // e^2 per particle.
  const std::vector<Pose2> poses = {{1, 1, 0}, {1.05, 1, 0}, {4, 1, 0}, {4.05, 1, 0}};
  amcl.SetParticles(poses);
  EXPECT_NEAR(amcl.max_weight(), 0.5, 1e-9);
  const std::vector<float> ll = {-7.0f, -7.0f, -5.0f, -5.0f};
  amcl.WeighInitialBelief(ll);
  const double e2 = std::exp(2.0);
  EXPECT_NEAR(amcl.max_weight(), e2 / (1.0 + e2), 1e-6);
  EXPECT_NEAR(amcl.estimate().x, 4.025, 1e-6);
  EXPECT_NEAR(amcl.particles().weight[0], 0.5 / (1.0 + e2), 1e-6);
  // Augmented MCL's averages start with the first update's likelihoods, not with this one.
  EXPECT_TRUE(amcl.w_slow().empty());
  EXPECT_TRUE(amcl.w_fast().empty());
  EXPECT_EQ(amcl.injection_probability(), 0.0);
  // Nothing possible (every log-likelihood -inf): the weights stay as they were.
  const std::vector<float> impossible(4, -INFINITY);
  amcl.WeighInitialBelief(impossible);
  EXPECT_NEAR(amcl.max_weight(), e2 / (1.0 + e2), 1e-6);
}

// A short global-localization run; the final particle set.
ParticleSet ShortRun(uint64_t seed, int threads, LaserModelType model) {
  const TestWorld& w = Office();
  Rng pick(7);
  const Pose2 start = RandomClearPose(*w.map, pick);
  AmclParams p = WithRecovery(MatchedOdometry());  // exercise injection too
  p.max_particles = 3000;                          // three chunks and a remainder
  p.min_particles = 300;
  p.num_threads = threads;
  p.laser_model_type = model;
  Amcl amcl(w.map, p, seed);
  WanderingRobot robot(w.map, start, 8);
  RunTrial(amcl, robot, w, 15, 4);
  return amcl.particles();
}

TEST(AmclDeterminism, SameSeedSameParticlesDifferentSeedDifferent) {
  const ParticleSet a = ShortRun(5, 1, LaserModelType::kLikelihoodField);
  const ParticleSet b = ShortRun(5, 1, LaserModelType::kLikelihoodField);
  const ParticleSet c = ShortRun(6, 1, LaserModelType::kLikelihoodField);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(AmclDeterminism, OneTwoAndThreeThreadsGiveIdenticalResults) {
  for (const LaserModelType model : {LaserModelType::kLikelihoodField,
                                     LaserModelType::kLikelihoodFieldProb, LaserModelType::kBeam}) {
    const ParticleSet one = ShortRun(9, 1, model);
    EXPECT_EQ(one, ShortRun(9, 2, model)) << LaserModelTypeName(model);
    EXPECT_EQ(one, ShortRun(9, 3, model)) << LaserModelTypeName(model);
  }
}

}  // namespace
}  // namespace semloc
