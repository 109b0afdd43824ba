// Loop-closure detection for the pose graph (Grisetti et al. 2010, "A tutorial on graph-based
// SLAM", section III: the front end's constraints between non-successive poses): a scan taken
// where the robot has been before is matched against a submap built from the scans of that
// earlier visit, and the match becomes an edge between the two nodes.
//
// For node j (every node_stride-th), the candidate is the nearest node i, by the current
// estimates, that is at least min_separation_s older and within search_radius_m. The submap
// is an occupancy grid (OccupancyMapper) of the nodes a - h .. a + h around the anchor a (the
// candidate rounded to a multiple of h = submap_half_nodes, so that neighbouring nodes share
// one submap), at their current poses; only nodes older than stamp_j - min_separation_s enter.
// Scan j is matched against it with ScanMatcher (correlative search and Gauss-Newton, as the
// front end) around its current estimate, and the closure kept when the match scores at least
// min_score: the edge z_aj = x_a^-1 * x_j(matched), as in Cartographer's constraint builder
// (Hess et al. 2016, "Real-time loop closure in 2D LIDAR SLAM", section V), which matches a
// node against a finished submap within a search window.
#pragma once

#include <string>
#include <vector>

#include "localization/occupancy_mapper.h"
#include "localization/scan_matcher.h"
#include "robot/laser_scan.h"
#include "worlds/geometry.h"

namespace semloc {

struct LoopClosureParams {
  // Candidates within this of the node's estimate (the front end's drift over a revisit is
  // 0.1-0.3 m; the match window below must cover it).
  double search_radius_m = 1.0;
  // Only nodes at least this much older: the front end matched j against everything seen in
  // the last minute already (a room visit takes 1-2 min).
  double min_separation_s = 60.0;
  // Submap: the anchor's nodes either side (15 nodes, 1.5 m of travel or a quarter turn).
  int submap_half_nodes = 15;
  // Every node_stride-th node looks for a closure (Cartographer samples its constraint
  // candidates too, sampling_ratio 0.3).
  int node_stride = 3;
  // A closure is kept from this match score up (front-end matches in mapped rooms score
  // 0.85-0.95; Cartographer's min_score for loop closures is 0.55 on its own score).
  double min_score = 0.8;
  // Information of a closure edge, diag(1/sigma_t^2, 1/sigma_t^2, 1/sigma_r^2): one cell and
  // about 0.3 degree, the spread of repeated front-end matches on a 5 cm grid.
  double sigma_translation_m = 0.05;
  double sigma_rotation_rad = 0.005;
  // The matcher for closures: a wider window than the front end's (drift over a revisit).
  ScanMatcherParams matcher = [] {
    ScanMatcherParams m;
    m.linear_window_m = 0.5;
    m.angular_window_rad = 0.1;
    return m;
  }();
};

// Throws InputError naming `source` and the field (and those of the matcher).
void CheckLoopClosureParams(const LoopClosureParams& params, const std::string& source);

struct LoopClosure {
  int from = 0;    // the anchor node of the submap (older)
  int to = 0;      // the node whose scan was matched
  Pose2 relative;  // z: the matched pose of `to` in the frame of `from`'s estimate
  double score = 0.0;
};

class LoopClosureDetector {
 public:
  // Both parameter structs must pass their checks; `mapper` sets the submaps' grid.
  LoopClosureDetector(const LoopClosureParams& params, const OccupancyMapperParams& mapper);

  // Closures among nodes with estimates `poses`, stamps `stamps` (increasing) and scans
  // `scans` (all three the same length).
  std::vector<LoopClosure> Find(const std::vector<Pose2>& poses, const std::vector<double>& stamps,
                                const std::vector<LaserScan>& scans);

  // Matches scan j against the submap around anchor a; true and *closure set when it scores
  // at least min_score.
  bool TryClose(const std::vector<Pose2>& poses, const std::vector<double>& stamps,
                const std::vector<LaserScan>& scans, int j, int anchor, LoopClosure* closure);

  const LoopClosureParams& params() const { return params_; }

 private:
  LoopClosureParams params_;
  OccupancyMapperParams mapper_params_;
  ScanMatcher matcher_;
  MapWindow window_;
};

}  // namespace semloc
