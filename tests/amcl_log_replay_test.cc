// The filter on a real robot's readings: the Intel Research Lab log (Radish, corrected poses;
// ../shared/data/carmen/README.md), replayed by ReplayLogGlobal with odometry synthesized from
// the pose increments plus motion-model noise. Skipped when the data directory is absent.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/log_replay.h"
#include "localization/occupancy_mapper.h"
#include "robot/carmen_log.h"
#include "tests/test_util.h"
#include "worlds/map_io.h"

namespace semloc {
namespace {

std::string IntelLogPath() {
  return std::string(SEMLOC_SOURCE_DIR) + "/../shared/data/carmen/intel-corrected.log.gz";
}

struct IntelData {
  CarmenLog log;
  std::shared_ptr<const AmclMap> map;
};

// The log and the map `semloc map build --log --poses ground-truth` makes of it (through
// the map server files, as the CLI reads it back).
const IntelData& Intel() {
  static const IntelData d = [] {
    IntelData data;
    data.log = ReadCarmenLog(IntelLogPath());
    OccupancyMapper mapper;
    for (const CarmenScan& s : data.log.scans) mapper.Integrate(s.scan, s.pose);
    testing::TempDir dir("intel_replay");
    SaveMapServer(mapper.ToOccupancyGrid(10), dir.path().string());
    data.map = MakeAmclMap(LoadMapServer(dir.File("map.yaml")), 2.0);
    return data;
  }();
  return d;
}

// The book's product of beam probabilities; filter alphas 0.05 for an odometry of 0.02
// (notes/amcl_results.md: nav2's 1 + sum pz^3 cannot hold the pose at this log's 0.55 m
// between scans).
AmclParams IntelParams(int max_particles) {
  AmclParams p;
  p.laser_model_type = LaserModelType::kLikelihoodFieldProb;
  p.odom_alpha1 = p.odom_alpha2 = p.odom_alpha3 = p.odom_alpha4 = 0.05;
  p.max_particles = max_particles;
  return p;
}

TEST(AmclLogReplay, TracksTheCorrectedPoseOfTheIntelLog) {
  if (!std::filesystem::exists(IntelLogPath())) GTEST_SKIP() << IntelLogPath() << " is absent";
  const IntelData& d = Intel();
  ASSERT_EQ(d.log.scans.size(), 910u);
  for (const size_t start : {0u, 200u, 400u, 600u}) {
    LogReplayParams rp;
    rp.start_scan = start;
    rp.max_scans = 250;
    rp.odom_alpha = 0.02;
    rp.seed = 3;
    rp.start_at_truth = true;
    const LogReplayResult r = ReplayLogGlobal(d.log, d.map, IntelParams(2000), rp);
    EXPECT_EQ(r.scans_replayed, 250u);
    EXPECT_GT(r.distance_m, 80.0) << "start " << start;
    EXPECT_TRUE(r.summary.success) << "start " << start;
    EXPECT_EQ(r.summary.converged_iteration.value_or(0), 1) << "start " << start;
    EXPECT_LT(r.summary.final_error_m, 0.15) << "start " << start;
    EXPECT_LT(r.summary.particle_count.back(), 1000) << "KLD keeps a tracked set small";
  }
}

TEST(AmclLogReplay, GlobalLocalizationOnTheIntelLogFromSeveralStarts) {
  if (!std::filesystem::exists(IntelLogPath())) GTEST_SKIP() << IntelLogPath() << " is absent";
  const IntelData& d = Intel();
  int successes = 0;
  // The 20 starts of scripts/intel_localization.sh: every 30th scan from 0 to 570.
  for (int i = 0; i < 20; ++i) {
    LogReplayParams rp;
    rp.start_scan = static_cast<size_t>(30 * i);
    rp.max_iterations = 300;
    rp.odom_alpha = 0.02;
    rp.seed = 1;
    const LogReplayResult r = ReplayLogGlobal(d.log, d.map, IntelParams(10000), rp);
    const ConvergenceSummary& s = r.summary;
    EXPECT_EQ(s.iterations, 300) << "start " << rp.start_scan;
    EXPECT_EQ(r.start, d.log.scans[rp.start_scan].pose);
    if (s.success) {
      ++successes;
      EXPECT_LT(s.final_error_m, 0.2) << "start " << rp.start_scan;
    }
    std::printf("start %zu: %s at %d, final error %.2f m\n", rp.start_scan,
                s.success ? "success" : (s.converged ? "wrong convergence" : "not converged"),
                s.converged_iteration.value_or(-1), s.final_error_m);
  }
  // 8 of the 20 succeed (notes/amcl_results.md); a filter that lost the pose, or converged
  // on whatever fits the first scan at random, would succeed far less often.
  EXPECT_GE(successes, 5);
}

TEST(AmclLogReplay, StartScanOutsideTheLogIsRefused) {
  CarmenLog log;
  log.scans.resize(3);
  AmclParams p;
  p.max_particles = 100;
  p.min_particles = 50;
  OccupancyGrid g(20, 20, 0.05, {0.0, 0.0, 0.0}, kCellFree);
  LogReplayParams rp;
  rp.start_scan = 3;
  EXPECT_THROW(ReplayLogGlobal(log, MakeAmclMap(g, 2.0), p, rp), std::invalid_argument);
}

}  // namespace
}  // namespace semloc
