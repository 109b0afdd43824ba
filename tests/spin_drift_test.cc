// Issue 4: a slow, rotation-proportional yaw drift of the scan-matched front end. These tests
// pin down the simulator-side candidates that were ruled out, so that a later change to the
// lidar, the scan timing or the odometry pairing that does introduce such a drift fails here:
//  - the beam angles: beam i of a scan points at angle_min_rad + i * angle_increment_rad from
//    the sensor's +x (REP 117), no half-beam offset, no 2 pi / (n - 1) increment;
//  - the scan and the pose it is paired with: a scan taken while the robot turns at full rate
//    is the scan of the true pose returned at the same step (an instantaneous sweep, taken
//    after the physics step, as is the odometry reading);
//  - the decisive experiment: the robot spinning in place many turns in a room, scan-matched
//    with perfect odometry and with the drifting wheel odometry; the yaw must not drift.
// The drift's cause was the matcher's handling of range noise next to obstacles whose
// surroundings no beam has reached, not the turning: tests/scan_matcher_noise_test.cc.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "localization/scan_matcher.h"
#include "robot/command_sequence.h"
#include "sim/lidar.h"
#include "sim/physics_world.h"
#include "sim/simulation.h"
#include "worlds/generator.h"

namespace semloc {
namespace {

const World& PaperWorld() {
  static const World world = [] {
    GeneratorParams gp;
    gp.template_name = "paper";
    return GenerateWorld(gp);
  }();
  return world;
}

// Noise-free lidar (ranges exactly the ray casts).
SimulationParams ExactLidar() {
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  sp.lidar.sigma_range_m = 0.0;
  sp.lidar.dropout_prob = 0.0;
  sp.lidar.spurious_prob = 0.0;
  return sp;
}

// The mean absolute range difference between `scan` and independent ray casts from the
// sensor at `base`, each beam turned by delta_rad; beams without a return on either are left
// out.
double RangeMismatch(const PhysicsWorld& physics, const LaserScan& scan, const Pose2& base,
                     double delta_rad) {
  const Pose2 sensor = base.Compose(scan.sensor_pose);
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (!std::isfinite(scan.ranges_m[i])) continue;
    const double a = sensor.yaw_rad + scan.angle_min_rad +
                     static_cast<double>(i) * (2.0 * M_PI / 360.0) + delta_rad;
    const RayHit h =
        physics.CastScanRay(sensor.Position(), {std::cos(a), std::sin(a)}, scan.range_max_m);
    if (!std::isfinite(h.range_m)) continue;
    sum += std::abs(h.range_m - scan.ranges_m[i]);
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

TEST(SpinDrift, BeamAnglesFollowTheLaserScanConvention) {
  SimulationParams sp = ExactLidar();
  Simulation sim(PaperWorld(), sp, {3.0, 3.0, 0.3}, 1);
  sim.Step();
  const LaserScan& scan = sim.LastScan();
  ASSERT_EQ(scan.ranges_m.size(), 360u);
  EXPECT_DOUBLE_EQ(scan.angle_min_rad, 0.0);
  EXPECT_NEAR(scan.angle_increment_rad, 2.0 * M_PI / 360.0, 1e-15);
  // Exactly the casts of the header's angles; half a beam either way is far off.
  EXPECT_LT(RangeMismatch(sim.physics(), scan, sim.TruePose(), 0.0), 1e-5);
  const double half_beam = 0.5 * scan.angle_increment_rad;
  EXPECT_GT(RangeMismatch(sim.physics(), scan, sim.TruePose(), half_beam), 0.01);
  EXPECT_GT(RangeMismatch(sim.physics(), scan, sim.TruePose(), -half_beam), 0.01);
}

TEST(SpinDrift, AScanWhileTurningIsTheScanOfThePoseItIsPairedWith) {
  for (const double w : {1.8, -1.8}) {
    SimulationParams sp = ExactLidar();
    Simulation sim(PaperWorld(), sp, {3.0, 3.0, 0.3}, 2);
    sim.SetController(
        std::make_unique<CommandSequence>(std::vector<TimedCommand>{{6.0, {0.0, w}}}));
    int scans = 0;
    double worst = 0.0;
    while (!sim.controller()->Done()) {
      if (!sim.Step()) continue;
      ++scans;
      // Turning at 1.8 rad/s the robot turns 0.018 rad per physics step: a scan paired with
      // the pose of the step before or after would be off by a whole beam.
      worst = std::max(worst, RangeMismatch(sim.physics(), sim.LastScan(), sim.TruePose(), 0.0));
      EXPECT_NEAR(sim.OdometryNow().stamp_s, sim.LastScan().stamp_s, 1e-12);
    }
    EXPECT_GT(scans, 25);
    EXPECT_LT(worst, 1e-5) << "w " << w;
  }
}

// Spinning in place `turns` turns at w_radps at a room's centre, scan-matched: the yaw error
// of the last integrated scan.
double SpinYawError(double w_radps, double turns, bool perfect_odometry) {
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  const Pose2 start{3.0, 3.0, 0.3};
  Simulation sim(PaperWorld(), sp, start, 1);
  sim.SetController(std::make_unique<CommandSequence>(
      std::vector<TimedCommand>{{turns * 2.0 * M_PI / std::abs(w_radps), {0.0, w_radps}}}));
  ScanMatchedMapping mapping(ScanMatchedMappingParams{}, start);
  double error = 0.0, odometry_error = 0.0;
  while (!sim.controller()->Done()) {
    if (!sim.Step()) continue;
    OdometryReading odometry = sim.OdometryNow();
    if (perfect_odometry) odometry.pose = RelativePose(start, sim.TruePose());
    if (mapping.AddScan(odometry, sim.LastScan())) {
      error = NormalizeAngle(mapping.Trajectory().back().pose.yaw_rad - sim.TruePose().yaw_rad);
      odometry_error =
          NormalizeAngle(start.Compose(sim.OdometryNow().pose).yaw_rad - sim.TruePose().yaw_rad);
    }
  }
  std::printf("spin %+.2f rad/s, %.0f turns, %s odometry: yaw error %+.5f rad (odometry %+.4f)\n",
              w_radps, turns, perfect_odometry ? "perfect" : "wheel", error, odometry_error);
  return error;
}

// A drift of 1e-4 rad per radian turned is 0.006 rad over these 10 turns (63 rad), both ways.
TEST(SpinDrift, SpinningInPlaceOnTrueOdometryDoesNotDrift) {
  EXPECT_LT(std::abs(SpinYawError(1.0, 10.0, true)), 0.004);
  EXPECT_LT(std::abs(SpinYawError(-1.0, 10.0, true)), 0.004);
}

// The wheel odometry over-turns by a few milliradians per turn here (its wheel base is off);
// the matcher must take that out, not follow it.
TEST(SpinDrift, SpinningInPlaceWithWheelOdometryDoesNotDrift) {
  EXPECT_LT(std::abs(SpinYawError(1.0, 10.0, false)), 0.004);
  EXPECT_LT(std::abs(SpinYawError(-1.0, 10.0, false)), 0.004);
}

}  // namespace
}  // namespace semloc
