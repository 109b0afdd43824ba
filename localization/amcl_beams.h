// The beams of one scan as the sensor models use them, prepared once per scan and shared by
// every particle: at most laser_max_beams beams evenly spaced over the scan, each usable
// reading as its end point and direction in the robot's base frame (the laser mount folded
// in). Readings that are NaN (dropout), -inf (too close), +inf (no return) or outside the
// range limits are dropped here, so no model ever sees them and a scan without one usable
// beam weighs nothing; of the readings without a return (+inf or at least the range limit)
// only the direction is kept, for the free-space evidence (free_space_evidence.h).
#pragma once

#include <cstddef>
#include <vector>

#include "robot/laser_scan.h"
#include "worlds/geometry.h"

namespace semloc {

struct ScanBeams {
  Pose2 sensor_pose;                    // laser mount in the base frame
  double range_min_m = 0.0;             // the limits the readings were checked against
  double range_max_m = 0.0;             // also z_max of the z_rand and z_max terms
  std::vector<float> end_x_m, end_y_m;  // beam end point, base frame
  std::vector<float> dir_cos, dir_sin;  // beam direction, base frame
  std::vector<float> range_m;           // measured range
  // The selected readings that saw nothing within range_max_m (+inf, or at or beyond the
  // limit): their directions in the base frame. No sensor model scores them (see above);
  // they say the ray was free out to range_max_m (free_space_evidence.h).
  std::vector<float> free_dir_cos, free_dir_sin;

  size_t size() const { return range_m.size(); }
  bool empty() const { return range_m.empty(); }
};

// Fills `out` (reusing its capacity). Beam k of max_beams is scan beam
// floor(k (n - 1) / (max_beams - 1)): the first and last beams and evenly spaced ones
// between, as ROS amcl's step (n - 1) / (max_beams - 1) (which may take a few more than
// max_beams). All beams when n <= max_beams. The range limits are the scan's narrowed by
// min_range_m / max_range_m when those are >= 0 (ROS amcl's laser_min_range /
// laser_max_range). The upper limit must be finite (it is the z_max of the models): a scan
// that reports range_max = inf yields no beam unless max_range_m is given.
void SelectBeams(const LaserScan& scan, int max_beams, double min_range_m, double max_range_m,
                 ScanBeams* out);

}  // namespace semloc
