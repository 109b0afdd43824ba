// Global localization on a recorded CARMEN log (robot/carmen_log.h): the same filter that runs
// in the simulator, fed the log's scans in file order.
//
// Corrected logs (the Radish intel, fhw and csail logs) carry no separate odometry: odom_*
// repeats the scan-matched pose. The odometry is then synthesized from the increments of
// that pose between consecutive scans, each corrupted by the odometry motion model
// (Probabilistic Robotics table 5.6, robot/odometry_motion_model.h) with alpha1..4 =
// odom_alpha, and integrated: it drifts as real odometry does. The scan-matched pose is the
// ground truth the convergence tracker (convergence.h) compares the estimate with.
//
// The replay begins at scan start_scan: the filter starts uniform over the free space there
// (global localization; or, for position tracking, around the true pose) and sees every
// later scan, until the log ends or max_scans scans or
// max_iterations filter updates were replayed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/convergence.h"
#include "localization/filter_trace.h"
#include "robot/carmen_log.h"
#include "worlds/geometry.h"

namespace semloc {

struct LogReplayParams {
  size_t start_scan = 0;   // index into CarmenLog::scans of the first scan replayed
  size_t max_scans = 0;    // scans replayed at most; 0: to the end of the log
  int max_iterations = 0;  // filter updates at most; 0: no cap
  // alpha1..4 of the noise on the pose increments (variances, table 5.6). 0.02: a standard
  // deviation of 14 % of each increment's translation and rotation, a poor wheel odometry.
  double odom_alpha = 0.02;
  uint64_t seed = 0;  // the filter's and the odometry noise's streams
  // Position tracking instead of global localization: the belief starts as independent
  // normals around the true pose of the first scan (standard deviations below).
  bool start_at_truth = false;
  double start_sigma_xy_m = 0.1;
  double start_sigma_yaw_rad = 0.05;
};

struct LogReplayResult {
  ConvergenceSummary summary;
  FilterTrace trace;
  Pose2 start;  // ground truth at the first scan replayed
  size_t scans_replayed = 0;
  double distance_m = 0.0;  // ground-truth path length over the replayed scans
};

// Runs one global-localization trial on `log`. Throws std::invalid_argument when start_scan
// is not the index of a scan of the log (callers check it at the edge); parameters as for
// Amcl's constructor.
LogReplayResult ReplayLogGlobal(const CarmenLog& log, std::shared_ptr<const AmclMap> map,
                                const AmclParams& params, const LogReplayParams& replay);

}  // namespace semloc
