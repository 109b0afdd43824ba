#include "localization/log_replay.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "localization/amcl_filter.h"
#include "robot/odometry_motion_model.h"
#include "robot/odometry_reading.h"
#include "worlds/random.h"

namespace semloc {

LogReplayResult ReplayLogGlobal(const CarmenLog& log, std::shared_ptr<const AmclMap> map,
                                const AmclParams& params, const LogReplayParams& replay) {
  if (replay.start_scan >= log.scans.size()) {
    throw std::invalid_argument("ReplayLogGlobal: start_scan " + std::to_string(replay.start_scan) +
                                " but the log has " + std::to_string(log.scans.size()) + " scans");
  }
  const CarmenScan& first = log.scans[replay.start_scan];
  Amcl filter(std::move(map), params, replay.seed);
  if (replay.start_at_truth) {
    filter.InitializeGaussian(first.pose, replay.start_sigma_xy_m, replay.start_sigma_yaw_rad);
  } else {
    filter.InitializeGlobal();
  }
  ConvergenceTracker tracker(first.scan.stamp_s);
  Rng noise(replay.seed, 0x0d0);
  const OdometryMotionModelParams alpha{replay.odom_alpha, replay.odom_alpha, replay.odom_alpha,
                                        replay.odom_alpha};
  LogReplayResult result;
  result.start = first.pose;
  Pose2 odom = first.odom_pose;
  Pose2 prev_truth = first.pose;
  const size_t end = replay.max_scans > 0
                         ? std::min(log.scans.size(), replay.start_scan + replay.max_scans)
                         : log.scans.size();
  int updates = 0;
  for (size_t i = replay.start_scan; i < end; ++i) {
    if (replay.max_iterations > 0 && updates >= replay.max_iterations) break;
    const CarmenScan& s = log.scans[i];
    // The odometry integrates noisy increments of the true pose (table 5.6 applied to the
    // odometry itself); the first scan sets its reference.
    odom = SampleMotionModelOdometry(prev_truth, s.pose, odom, alpha, noise);
    result.distance_m += std::hypot(s.pose.x - prev_truth.x, s.pose.y - prev_truth.y);
    prev_truth = s.pose;
    ++result.scans_replayed;
    OdometryReading r;
    r.stamp_s = s.scan.stamp_s;
    r.pose = odom;
    if (!filter.Update(r, s.scan)) continue;
    tracker.Add(MakeConvergenceSample(filter, s.scan.stamp_s, s.pose));
    result.trace.Add(filter, 0);
    ++updates;
  }
  result.summary = tracker.Summary();
  return result;
}

}  // namespace semloc
