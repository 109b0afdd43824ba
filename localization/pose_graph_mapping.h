// The back end of the scan-matched mapping (Grisetti et al. 2010, "A tutorial on graph-based
// SLAM", figure 2: front end builds the graph, back end optimises it): the front end's poses
// (ScanMatchedMapping, incremental scan-to-map matching) become the nodes of a pose graph,
// successive nodes joined by the front end's relative poses, revisits joined by loop closures
// (LoopClosureDetector); the graph is optimised (PoseGraph2D) and the closures searched again
// from the corrected poses, rounds times. The map is then rebuilt from the optimised poses
// (ScanMatchedMapping::SetPoses).
#pragma once

#include <string>
#include <vector>

#include "localization/loop_closure.h"
#include "localization/pose_graph.h"
#include "localization/scan_matcher.h"

namespace semloc {

struct PoseGraphMappingParams {
  bool enabled = true;
  // Rounds of closure search and optimisation (the second finds closures the first round's
  // corrections brought within the search radius).
  int rounds = 2;
  // Information of a chain edge (successive front-end poses), diag(1/sigma_t^2, 1/sigma_t^2,
  // 1/sigma_r^2): a scan-to-map match is good to about 2 cm and 0.1 degree between two scans
  // 0.1 m or 0.1 rad apart (the spread of the front end's per-step errors on the hotel).
  double chain_sigma_translation_m = 0.02;
  double chain_sigma_rotation_rad = 0.002;
  LoopClosureParams closure;
  PoseGraphParams graph;
};

// Throws InputError naming `source` and the field (and those of the nested structs).
void CheckPoseGraphMappingParams(const PoseGraphMappingParams& params, const std::string& source);

struct PoseGraphMappingResult {
  std::vector<Pose2> poses;  // one per trajectory entry
  int closures = 0;          // loop-closure edges in the last round
  int downweighted = 0;      // of them, beyond the Huber threshold at the end
  PoseGraphSummary summary;  // the last round's optimisation
  double seconds = 0.0;      // wall time, closure search included
};

// The optimised poses of `trajectory` (with `scans`, one per entry); `mapper` is the grid of
// the loop-closure submaps.
PoseGraphMappingResult OptimizeTrajectory(const std::vector<MappedScan>& trajectory,
                                          const std::vector<LaserScan>& scans,
                                          const PoseGraphMappingParams& params,
                                          const OccupancyMapperParams& mapper);

}  // namespace semloc
