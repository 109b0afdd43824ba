// Semantic observations from one RGB-D frame: per detected instance its label, range r,
// bearing theta (the paper's Eq. 8-10), point count and confidence, plus the instance's
// points on the floor plane for the mapper.
//
// Per instance: the masked pixels with depth are back-projected through K (Eq. 3-4, via
// OpenCV's rgbd depthTo3dSparse), moved to the robot's base frame with the camera mount
// (Eq. 5 with the mount as R, T), and reduced to the dominant cluster along the viewing
// direction: Mask R-CNN masks bleed onto the background (section 3.3, "some of them are
// filtered by clustering"), so pixels past the object's silhouette carry the depth of the
// wall behind it. Dynamic classes (people) are dropped here.
#pragma once

#include <vector>

#include "robot/rgbd_frame.h"
#include "worlds/geometry.h"

namespace semloc {

struct SemanticObservationParams {
  double min_confidence = 0.5;  // Mask R-CNN's usual score threshold (Detectron2 default 0.5)
  int min_points = 30;          // smaller clusters are too unreliable to place
  int pixel_stride = 2;         // back-project every 2nd pixel in u and v (4x fewer points)
  // Depth clustering: sorted ranges split where consecutive points are farther apart than
  // gap_m + gap_fraction * range (the D435's error grows with range).
  double cluster_gap_m = 0.12;
  double cluster_gap_fraction = 0.03;
  // Points above this height are ignored (ceiling lamps, upper wall): objects of interest
  // stand on the floor.
  double max_point_height_m = 2.2;
  // Points below this height are the floor: a mask that bleeds past an object's foot lands
  // on the floor at the object's own depth, where depth clustering cannot tell them apart.
  double min_point_height_m = 0.05;
};

struct SemanticObservation {
  ObjectClass cls = ObjectClass::kTable;
  float confidence = 0.0f;
  double range_m = 0.0;      // Eq. 10: mean planar distance of the cluster's points from the base
  double bearing_rad = 0.0;  // Eq. 9: bearing of the cluster centroid in the base frame
  Vec2 centroid_base;        // cluster centroid in the base frame
  std::vector<Vec2> points_base;  // the cluster's points on the floor plane, base frame
  // The direction the camera looked in when it saw the object, in the base frame: 0 for the
  // current frame; a look-around's observations (observation_panorama.h) were seen at other
  // headings. The measurement model cuts a footprint to the field of view about it.
  double view_yaw_rad = 0.0;
  int truth_object_index = -1;  // copied from the detection, for evaluation only
};

// Sets o's points and the quantities derived from them: the centroid, range r (Eq. 10: the
// mean distance of the points from the base) and bearing theta (Eq. 9: of the centroid).
void SetObservationPoints(SemanticObservation& o, std::vector<Vec2> points_base);

// Observations of one frame, in the frame's detection order. Never includes dynamic classes.
std::vector<SemanticObservation> ExtractSemanticObservations(
    const RgbdFrame& frame, const SemanticObservationParams& params = {});

// The dominant cluster of 1-D values (indices into `values`): sorted, split at gaps larger
// than gap_m + gap_fraction * value, the largest group kept.
std::vector<size_t> DominantCluster(const std::vector<double>& values, double gap_m,
                                    double gap_fraction);

}  // namespace semloc
