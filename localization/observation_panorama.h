// The semantic observations of a look-around: the frames a robot takes while it turns in place
// before global localization starts, joined into one observation set in the base frame of the
// latest pose, as if one camera with a 360-degree view had taken them.
//
// Algorithm 2 places the landmark particles on rings about the landmarks the robot sees
// (section 3.5): the rings constrain the robot's position only, so frames taken from one
// place at several headings are all valid rings for that place. One frame of a 55-degree camera
// sees no landmark from most random starts (on the paper world 38 of 60), and Algorithm 2 then
// falls back to a uniform belief; a turn in place lets the camera see the room.
//
// Frames are related by their odometry poses (the robot's own readings, never the truth), so a
// log with odometry serves as well as the simulator. An object seen by several frames (the
// fields of view overlap) is one observation: detections of one class whose centroids, in the
// odometry frame, lie within merge_distance_m of each other are taken for the same object, and
// the one with the most points (the fullest view; the others are cut by the image border)
// stands for it. Chairs around a table stand about 0.8 m apart, hence 0.4 m; views of a large
// object whose parts overlap on the floor are one object too. The class is not
// part of that test: a segmentation network confuses classes now and then (a chair seen as a
// sofa in one frame of the turn), and a confused detection is the same object under another
// label. Each view votes for its label with its confidence; the object takes the label with
// the most votes. Detections of one frame are distinct objects whatever their distance (the
// network told them apart).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "localization/semantic_observation.h"
#include "worlds/geometry.h"

namespace semloc {

struct ObservationPanoramaParams {
  double merge_distance_m = 0.4;
  // A large object (a 2 m sofa) seen by two frames at different headings shows each a
  // different part, whose centroids can lie farther apart than merge_distance_m; the parts
  // overlap on the floor plane. A detection that shares at least min_shared_fraction of the
  // smaller point set's cells (a grid of side cell_m) with an object is that object. 0.1 m:
  // several times the D435's depth noise at 2 m (about 1 %), so two views of one surface
  // fall in the same cells, while two objects share cells only where they touch.
  double cell_m = 0.1;
  double min_shared_fraction = 0.2;
};

class ObservationPanorama {
 public:
  explicit ObservationPanorama(const ObservationPanoramaParams& params = {}) : params_(params) {}

  // One frame's observations (base frame) taken at odometry pose `odom`. An observation without
  // points (range and bearing only) stands for one point at its range and bearing.
  void Add(const std::vector<SemanticObservation>& frame, const Pose2& odom);
  // The objects seen so far, each as an observation in the base frame at odometry pose `odom`
  // (Eq. 9-10 recomputed there), in the order they were first seen.
  std::vector<SemanticObservation> Observations(const Pose2& odom) const;
  int frames() const { return frames_; }

 private:
  ObservationPanoramaParams params_;
  // An object: its fullest view, with points and centroid in the odometry frame, and the sum
  // of its views' confidences per label.
  struct Object {
    SemanticObservation view;
    std::array<float, kObjectClassCount> votes{};
    std::vector<int64_t> cells;  // the cells of all its views' points (sorted)
  };
  std::vector<Object> objects_;
  int frames_ = 0;
};

}  // namespace semloc
