// `semloc map build WORLD.yaml`: the paper's semantic grid map from a simulated run (its
// section 3.1, figure 3). The robot drives a coverage tour of every room; each lidar scan goes
// to the occupancy mapper, with poses either scan-matched from the drifting odometry (the
// default, as on a real robot) or the ground truth; camera frames at a lower rate go through
// the segmentation model to semantic observations (Eq. 8-10) fused into landmarks at the same
// poses. The result is compared with the world's ground truth.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "localization/grid_metrics.h"
#include "localization/landmark_map.h"
#include "localization/landmark_metrics.h"
#include "localization/pose_graph_mapping.h"
#include "localization/scan_matcher.h"
#include "localization/semantic_mapper.h"
#include "localization/semantic_observation.h"
#include "sim/rgbd_camera.h"
#include "sim/simulation.h"
#include "worlds/world.h"

namespace semloc {

enum class MappingPoses { kScanMatched, kGroundTruth };

struct SemanticMapBuildParams {
  MappingPoses poses = MappingPoses::kScanMatched;
  uint64_t seed = 0;
  double camera_hz = 3.0;                      // frames used for the semantic layer per second
  std::string camera_preset = "d435_320x240";  // what the mapper needs; 640x480 also works
  // A safety cap on the tour against a controller that never finishes; a 100-room hotel
  // takes about 3 h of simulated time (2.5 min of wall time).
  double max_sim_time_s = 86400;
  double resolution_m = 0.05;
  ScanMatchedMappingParams mapping;
  // Scan-matched poses only: the pose graph back end run once the tour is over; the grid is
  // rebuilt from its poses (the landmarks keep the front end's poses of the moment).
  PoseGraphMappingParams pose_graph;
  SemanticObservationParams observation;
  SemanticMapperParams semantic;
  SimulationParams sim;
};

struct SemanticMapBuildResult {
  OccupancyGrid grid;  // in the world frame, on the lattice of the ground-truth raster
  LandmarkMap landmarks;
  GridMetrics grid_metrics;
  LandmarkMetrics landmark_metrics;
  double sim_time_s = 0;
  double wall_time_s = 0;
  int64_t scans = 0;
  int64_t frames = 0;
  int rooms_toured = 0;
  bool tour_complete = true;  // false: max_sim_time_s ended the tour first
  std::string egl_platform;
  // Scan-matched poses only: every integrated scan (its final pose, after any optimisation)
  // and the true base pose at it, for the pose error along the tour.
  std::vector<MappedScan> trajectory;
  std::vector<Pose2> true_poses;
  int loop_closures = 0;      // edges of the pose graph's last round
  double pose_graph_s = 0.0;  // wall time of the back end (closures, optimisation, rebuild)
};

// progress(done, total) is called after every tour stop.
using ProgressFn = std::function<void(size_t done, size_t total, double sim_time_s)>;

SemanticMapBuildResult BuildSemanticMap(const World& world, const SemanticMapBuildParams& params,
                                        const ProgressFn& progress = {});

}  // namespace semloc
