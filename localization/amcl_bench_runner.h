// The localizer's speed, measured the same way by `semloc bench amcl` (CONTRACT.md) and by
// bench/amcl_bench.cc: on a generated hotel (20 rooms, 0.05 m cells) with a 60-beam scan,
// particles spread uniformly over the free space (global localization, the costly case: no
// cache locality), for the fast filter (Amcl) and, in the same run, the plain reference
// (ReferenceAmcl, amcl_reference.h).
//
//   particle-beam evaluations per second: the likelihood field model alone, 30,000 particles
//   iteration: one filter update, motion + sensor + resample + clusters (Amcl::Update),
//     min_particles = max_particles = N so that the count stays N
//   resample: KLD-sampling systematic resampling alone (Amcl::Resample), N particles
// Each figure is the median of `repetitions` timed runs (std::chrono::steady_clock).
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "localization/amcl_map.h"
#include "robot/laser_scan.h"
#include "worlds/geometry.h"

namespace semloc {

struct AmclBenchSetup {
  std::shared_ptr<const AmclMap> map;
  LaserScan scan;   // 360 beams, every one a return; laser_max_beams 60 keeps 60
  Pose2 scan_pose;  // where the scan was taken
  int beams = 0;    // beams the models use
};
// The hotel map and a scan taken in one of its rooms (deterministic).
AmclBenchSetup MakeAmclBenchSetup();
// n poses uniform over the free space (seeded).
std::vector<Pose2> UniformPoses(const AmclMap& map, size_t n, uint64_t seed);

struct AmclBenchOptions {
  int threads = 1;        // for the fast filter (the reference runs on one thread)
  int beams = 60;         // laser_max_beams: beams of the 360-beam scan the models use
  int repetitions = 5;    // timed runs per figure (the reference: at most 3, 2 at 30,000)
  bool reference = true;  // also measure the reference implementation
};

struct AmclBenchResult {
  int threads = 1;
  int beams = 60;
  int repetitions = 5;
  bool reference = false;  // whether the reference_* figures were measured
  double particle_beam_evals_per_s = 0.0;
  std::map<int, double> iteration_ms;  // by particle count: 2000, 10000, 30000
  std::map<int, double> resample_ms;
  // The reference implementation, single-threaded, the same measurements.
  double reference_particle_beam_evals_per_s = 0.0;
  std::map<int, double> reference_iteration_ms;
  std::map<int, double> reference_resample_ms;
};

inline constexpr int kAmclBenchCounts[] = {2000, 10000, 30000};

// Runs every measurement. Options are checked at the edge: threads >= 1, beams >= 2,
// repetitions >= 1.
AmclBenchResult RunAmclBench(const AmclBenchOptions& options);

}  // namespace semloc
