// The scan matcher against range noise: with a noise-free map and zero-mean range noise in
// the scans, the matched pose must be unbiased.
//
// The coverage tour of a 12-room hotel, its scans noise-free and integrated at the true poses
// into an OccupancyMapper (the map a perfect front end would build, so that the cells no beam
// has reached are exactly those behind the furniture, the corners and the walls); at every
// scan of the robot turning in place, a second scan of the same instant with the LDS-01's
// range noise (sigma 0.01 m, with its dropouts and spurious returns), matched from the true pose
// against the map of the scans before. The mean yaw error of those matches is the matcher's bias
// there: the noise alone leaves sigma / sqrt(n), about 3e-5 rad over the tour's 836 such matches.
//
// Scoring no end point in a never-observed cell next to a point obstacle (a corner, a leg)
// or just past a surface's end cut off the half of those beams' noise that lies behind the
// obstacle and pushed the scan towards the sensor: a yaw of -1.9e-4 rad per match here (the
// 40-room hotel: -1.8e-4), the same sign at a viewpoint whichever way the robot turns or
// when it stands still, the slow yaw drift of the scan-matched maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "localization/occupancy_mapper.h"
#include "localization/scan_matcher.h"
#include "robot/coverage_tour.h"
#include "sim/lidar.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "worlds/generator.h"

namespace semloc {
namespace {

struct NoiseBias {
  double mean_yaw_rad = 0.0;
  double standard_error_rad = 0.0;
  int matches = 0;
};

// The mean yaw error of the noisy scans taken turning in place over the whole tour, matched
// from the truth on the noise-free map built so far.
NoiseBias InPlaceMatchBias(const ScanMatcherParams& params) {
  GeneratorParams gp;
  gp.template_name = "hotel";
  gp.rooms = 12;
  gp.seed = 3;
  const World world = GenerateWorld(gp);
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  const LidarParams noisy = sp.lidar;  // the LDS-01 defaults: 0.01 m, dropouts, spurious
  sp.lidar.sigma_range_m = 0.0;
  sp.lidar.dropout_prob = 0.0;
  sp.lidar.spurious_prob = 0.0;
  const PhysicsWorld probe(world, sp.robot);
  Rng start_rng(1, 0x3a9);
  const Pose2 start = DrawFreePose(world, probe, start_rng, 0.1);
  Simulation sim(world, sp, start, 1);
  sim.SetController(
      std::make_unique<CoverageTour>(world, ConfigurationSpace(world, sp.robot), start, sp.robot));
  const Lidar2D noisy_lidar(noisy);
  Rng noise_rng(5, 1);
  LaserScan noisy_scan;

  OccupancyMapper mapper;
  ScanMatcher matcher(params);
  MapWindow window;
  bool started = false;
  Pose2 last;
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  while (!sim.controller()->Done() && sim.TimeS() < 5000.0) {
    if (!sim.Step()) continue;
    const Pose2 truth = sim.TruePose();
    const Pose2 delta = RelativePose(last, truth);
    if (started && std::hypot(delta.x, delta.y) < 0.1 && std::abs(delta.yaw_rad) < 0.1) continue;
    if (started && std::hypot(delta.x, delta.y) < 0.02 && std::abs(delta.yaw_rad) > 0.09) {
      noisy_lidar.Scan(sim.physics(), sim.TimeS(), noise_rng, &noisy_scan);
      const double half = matcher.WindowHalfSizeM(noisy_scan);
      Aabb box;
      box.Extend(Vec2{truth.x - half, truth.y - half});
      box.Extend(Vec2{truth.x + half, truth.y + half});
      mapper.ExtractWindow(box, params.occupied_thresh, &window);
      matcher.SetMap(window);
      const ScanMatchResult r = matcher.Match(noisy_scan, truth);
      const double e = NormalizeAngle(r.pose.yaw_rad - truth.yaw_rad);
      sum += e;
      sum2 += e * e;
      ++n;
    }
    mapper.Integrate(sim.LastScan(), truth);
    last = truth;
    started = true;
  }
  NoiseBias b;
  b.matches = n;
  if (n > 1) {
    b.mean_yaw_rad = sum / n;
    b.standard_error_rad = std::sqrt((sum2 / n - b.mean_yaw_rad * b.mean_yaw_rad) / n);
  }
  return b;
}

TEST(ScanMatcherNoise, RangeNoiseLeavesNoYawBias) {
  const NoiseBias b = InPlaceMatchBias(ScanMatcherParams{});
  std::printf("%d in-place matches: mean yaw error %+.6f rad (standard error %.6f)\n", b.matches,
              b.mean_yaw_rad, b.standard_error_rad);
  ASSERT_GT(b.matches, 500);
  // Measured -1.6e-5 rad, within the noise's standard error.
  EXPECT_LT(std::abs(b.mean_yaw_rad), 8e-5);
}

// Without the reach the same scans are biased: what the test above guards against is there
// to be measured.
TEST(ScanMatcherNoise, WithoutTheUnobservedReachTheNoiseBiasesTheYaw) {
  ScanMatcherParams params;
  params.unobserved_reach_m = 0.0;
  const NoiseBias b = InPlaceMatchBias(params);
  std::printf("reach 0: %d in-place matches: mean yaw error %+.6f rad (standard error %.6f)\n",
              b.matches, b.mean_yaw_rad, b.standard_error_rad);
  // Measured -1.9e-4 rad, 3.5 standard errors.
  EXPECT_GT(std::abs(b.mean_yaw_rad), 1.2e-4);
}

TEST(ScanMatcherNoise, UnobservedReachMustBeAFiniteDistance) {
  ScanMatcherParams params;
  params.unobserved_reach_m = -0.01;
  EXPECT_ANY_THROW(CheckScanMatcherParams(params, "test"));
  params.unobserved_reach_m = std::nan("");
  EXPECT_ANY_THROW(CheckScanMatcherParams(params, "test"));
  params.unobserved_reach_m = 0.0;
  EXPECT_NO_THROW(CheckScanMatcherParams(params, "test"));
}

}  // namespace
}  // namespace semloc
