// The pose graph back end of the scan-matched mapping: the optimiser on synthetic graphs with
// known answers, loop-closure detection on a planted revisit, and a small map build.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include "localization/grid_metrics.h"
#include "localization/loop_closure.h"
#include "localization/pose_graph.h"
#include "localization/pose_graph_mapping.h"
#include "localization/scan_matcher.h"
#include "robot/coverage_tour.h"
#include "sim/simulation.h"
#include "tests/scan_cast.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/random.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

using testing::CastScan;
using testing::Segment;

// A square loop of 4 x 10 steps of 0.5 m with a quarter turn at each corner.
std::vector<Pose2> SquareLoop() {
  std::vector<Pose2> poses{{0.0, 0.0, 0.0}};
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < 10; ++k) {
      const bool corner = k == 9;
      poses.push_back(poses.back().Compose({0.5, 0.0, corner ? M_PI / 2 : 0.0}));
    }
  }
  return poses;  // the last pose is the first again
}

TEST(PoseGraph, ConsistentGraphIsAFixedPoint) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph2D graph;
  for (const Pose2& p : truth) graph.AddNode(p);
  for (size_t k = 1; k < truth.size(); ++k) {
    graph.AddEdge({static_cast<int>(k - 1), static_cast<int>(k),
                   RelativePose(truth[k - 1], truth[k]), EdgeInformation(0.02, 0.002), false});
  }
  const PoseGraphSummary s = graph.Optimize();
  EXPECT_LT(s.final_chi2, 1e-12);
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(graph.Poses()[k].x, truth[k].x, 1e-9);
    EXPECT_NEAR(graph.Poses()[k].yaw_rad, truth[k].yaw_rad, 1e-9);
  }
}

// Odometry with a yaw bias of 0.01 rad per step (0.4 rad around the loop) and one loop
// closure saying that the last node is the first: the optimum spreads the closure's error
// over the chain. With equal chain edges and a closure much stronger than the chain, the
// corrected yaw bias per step is the mean of the injected one (the loop's yaw sum must be
// 2 pi): each odometry edge is corrected by -0.01 rad, so the poses return to the truth.
TEST(PoseGraph, LoopClosureRemovesInjectedDrift) {
  const std::vector<Pose2> truth = SquareLoop();
  const int n = static_cast<int>(truth.size());
  PoseGraph2D graph;
  std::vector<PoseGraphEdge> odometry;
  Pose2 dead_reckoning = truth[0];
  graph.AddNode(dead_reckoning);
  for (int k = 1; k < n; ++k) {
    Pose2 z = RelativePose(truth[static_cast<size_t>(k - 1)], truth[static_cast<size_t>(k)]);
    z.yaw_rad += 0.01;  // the injected drift
    dead_reckoning = dead_reckoning.Compose(z);
    graph.AddNode(dead_reckoning);
    graph.AddEdge({k - 1, k, z, EdgeInformation(0.02, 0.02), false});
  }
  const double drift_before =
      (dead_reckoning.Position() - truth[static_cast<size_t>(n - 1)].Position()).Norm();
  EXPECT_GT(drift_before, 1.0);
  graph.AddEdge({0, n - 1, Pose2{}, EdgeInformation(0.001, 0.0001), true});
  const PoseGraphSummary s = graph.Optimize();
  EXPECT_LT(s.final_chi2, s.initial_chi2 * 0.01);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    worst = std::max(worst, (graph.Poses()[static_cast<size_t>(k)].Position() -
                             truth[static_cast<size_t>(k)].Position())
                                .Norm());
  }
  std::printf("drift %.3f m before, worst node error %.4f m after, %d iterations\n", drift_before,
              worst, s.iterations);
  EXPECT_LT(worst, 0.05);
  // Every odometry edge's yaw is corrected by the injected bias (analytic, see above).
  for (int k = 1; k < n; ++k) {
    const double dyaw = NormalizeAngle(graph.Poses()[static_cast<size_t>(k)].yaw_rad -
                                       graph.Poses()[static_cast<size_t>(k - 1)].yaw_rad);
    const double expected =
        RelativePose(truth[static_cast<size_t>(k - 1)], truth[static_cast<size_t>(k)]).yaw_rad;
    EXPECT_NEAR(dyaw, expected, 2e-3) << "edge " << k;
  }
}

// A wrong loop closure (2 m off) beside a right one: the Huber kernel keeps it from bending
// the chain.
TEST(PoseGraph, WrongRobustClosureIsDownweighted) {
  const std::vector<Pose2> truth = SquareLoop();
  const int n = static_cast<int>(truth.size());
  PoseGraph2D graph;
  for (const Pose2& p : truth) graph.AddNode(p);
  for (int k = 1; k < n; ++k) {
    graph.AddEdge({k - 1, k,
                   RelativePose(truth[static_cast<size_t>(k - 1)], truth[static_cast<size_t>(k)]),
                   EdgeInformation(0.02, 0.002), false});
  }
  graph.AddEdge({0, n - 1, Pose2{}, EdgeInformation(0.05, 0.005), true});
  graph.AddEdge({0, 20, Pose2{2.0, 0.0, 0.0}, EdgeInformation(0.05, 0.005), true});  // wrong
  const PoseGraphSummary s = graph.Optimize();
  EXPECT_EQ(s.downweighted_edges, 1);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    worst = std::max(worst, (graph.Poses()[static_cast<size_t>(k)].Position() -
                             truth[static_cast<size_t>(k)].Position())
                                .Norm());
  }
  EXPECT_LT(worst, 0.15);  // a least-squares closure would pull node 20 by about 1 m
}

TEST(PoseGraph, BadParametersAreNamed) {
  PoseGraphParams p;
  p.huber_delta = 0.0;
  EXPECT_THROW(CheckPoseGraphParams(p, "test"), InputError);
  PoseGraphMappingParams m;
  m.closure.node_stride = 0;
  try {
    CheckPoseGraphMappingParams(m, "test");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("node_stride"), std::string::npos);
  }
  m = {};
  m.chain_sigma_rotation_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CheckPoseGraphMappingParams(m, "test"), InputError);
}

// --- Loop-closure detection -----------------------------------------------------------------

// A 6 m x 3 m room with a pillar and a cabinet: every direction is constrained.
std::vector<Segment> Room() {
  std::vector<Segment> s;
  auto box = [&](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(0.0, 0.0, 6.0, 3.0);
  box(2.0, 1.0, 2.4, 1.4);
  box(4.2, 2.3, 5.0, 3.0);
  return s;
}

// Out along the room and back, 1 node per second; on the way back the estimates carry a
// planted error (0.15 m, 0.02 rad). The detector must find closures from the return leg to
// the outbound nodes, and their relative poses must be the true ones.
TEST(LoopClosure, FindsAPlantedRevisit) {
  const std::vector<Segment> room = Room();
  Rng rng(7, 1);
  std::vector<Pose2> truth, estimate;
  std::vector<double> stamps;
  std::vector<LaserScan> scans;
  const Pose2 planted{0.15, -0.1, 0.02};
  for (int k = 0; k < 80; ++k) {
    const bool back = k >= 40;
    const double x = back ? 5.0 - 0.1 * (k - 40) : 1.0 + 0.1 * k;
    const Pose2 p{x, 0.6 + 0.01 * (k % 7), back ? M_PI : 0.0};
    truth.push_back(p);
    estimate.push_back(back ? Pose2{p.x + planted.x, p.y + planted.y, p.yaw_rad + planted.yaw_rad}
                            : p);
    stamps.push_back(k);
    scans.push_back(CastScan(room, p, rng));
  }
  LoopClosureParams params;
  params.min_separation_s = 20.0;
  params.search_radius_m = 0.5;
  params.submap_half_nodes = 5;
  params.node_stride = 1;
  CheckLoopClosureParams(params, "test");
  LoopClosureDetector detector(params, OccupancyMapperParams{});
  const std::vector<LoopClosure> closures = detector.Find(estimate, stamps, scans);
  ASSERT_GE(closures.size(), 10u);
  for (const LoopClosure& c : closures) {
    EXPECT_LT(c.from, 40);
    EXPECT_GE(c.to, 40);
    const Pose2 want =
        RelativePose(truth[static_cast<size_t>(c.from)], truth[static_cast<size_t>(c.to)]);
    EXPECT_NEAR(c.relative.x, want.x, 0.03) << c.from << " -> " << c.to;
    EXPECT_NEAR(c.relative.y, want.y, 0.03) << c.from << " -> " << c.to;
    EXPECT_NEAR(NormalizeAngle(c.relative.yaw_rad - want.yaw_rad), 0.0, 0.005);
    EXPECT_GE(c.score, params.min_score);
  }
  // With a separation longer than the run, nothing is old enough to close against.
  LoopClosureParams strict = params;
  strict.min_separation_s = 100.0;
  LoopClosureDetector none(strict, OccupancyMapperParams{});
  EXPECT_TRUE(none.Find(estimate, stamps, scans).empty());
}

// --- End to end: the paper world ------------------------------------------------------------

// The coverage tour of the paper world with drifting odometry (as `semloc map build`), mapped
// scan-matched, then by the back end: the grid rebuilt from the optimised poses stays
// accurate (the paper world's front end alone reaches 0.98).
TEST(PoseGraphMapping, PaperWorldMapStaysAccurate) {
  GeneratorParams gp;
  gp.template_name = "paper";
  const World world = GenerateWorld(gp);
  const Pose2 start{6.0, 7.0, 0.0};
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  const OccupancyGrid config_space = ConfigurationSpace(world, sp.robot);
  Simulation sim(world, sp, start, 5);
  sim.SetController(std::make_unique<CoverageTour>(world, config_space, start, sp.robot));
  const OccupancyGrid reference = RasterizeWorld(world);
  ScanMatchedMappingParams mp;
  mp.mapper.lattice_origin = reference.origin.Position();
  mp.keep_scans = true;
  ScanMatchedMapping mapping(mp, start);
  std::vector<Pose2> truth;
  while (sim.TimeS() < 1500.0 && !sim.controller()->Done()) {
    if (!sim.Step()) continue;
    if (mapping.AddScan(sim.OdometryNow(), sim.LastScan())) truth.push_back(sim.TruePose());
  }
  ASSERT_TRUE(sim.controller()->Done());
  const GridMetrics before =
      CompareGrids(mapping.mapper().ToOccupancyGridLike(reference), reference);
  const PoseGraphMappingParams pg;
  const PoseGraphMappingResult r =
      OptimizeTrajectory(mapping.Trajectory(), mapping.Scans(), pg, mp.mapper);
  ASSERT_EQ(r.poses.size(), truth.size());
  mapping.SetPoses(r.poses);
  const GridMetrics after =
      CompareGrids(mapping.mapper().ToOccupancyGridLike(reference), reference);
  double worst = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    worst = std::max(worst, (r.poses[k].Position() - truth[k].Position()).Norm());
  }
  std::printf(
      "paper: F1 %.3f front end, %.3f after %d closures (%.2f s); worst pose error %.3f m\n",
      before.occupied_f1, after.occupied_f1, r.closures, r.seconds, worst);
  EXPECT_GT(r.closures, 0);
  EXPECT_GE(after.occupied_f1, 0.95);
  EXPECT_GE(after.occupied_f1, before.occupied_f1 - 0.01);
  EXPECT_LT(worst, 0.1);
  // SetPoses without kept scans is a programming error, not a crash.
  ScanMatchedMapping bare(ScanMatchedMappingParams{}, start);
  EXPECT_THROW(bare.SetPoses({Pose2{}}), std::logic_error);
}

}  // namespace
}  // namespace semloc
