// Landmark accuracy of a semantic map against a world's ground truth (report.json
// "landmarks": recall, precision, median_centroid_error_m, dynamic_in_map, count).
#pragma once

#include <vector>

#include "localization/landmark_map.h"
#include "worlds/world.h"

namespace semloc {

// One class's share of the matching (classes with objects or landmarks only).
struct ClassLandmarkMetrics {
  ObjectClass cls = ObjectClass::kTable;
  int static_objects = 0;
  int count = 0;  // landmarks of the class
  int matched = 0;
  double recall = 0.0;
  double precision = 0.0;
  double median_centroid_error_m = 0.0;
};

struct LandmarkMetrics {
  double recall = 0.0;                   // static objects matched by a landmark of their class
  double precision = 0.0;                // landmarks that match a static object of their class
  double median_centroid_error_m = 0.0;  // over matched pairs
  int dynamic_in_map = 0;  // landmarks of a dynamic class or standing where only people were
  int count = 0;           // landmarks in the map
  int static_objects = 0;
  int matched = 0;
  double class_accuracy = 0.0;  // landmarks whose nearest static object has their class
  std::vector<ClassLandmarkMetrics> per_class;  // in class order
};

// Greedy one-to-one matching, closest pairs first, of landmarks to static objects of the same
// class whose footprint centre lies within match_radius_m.
LandmarkMetrics EvaluateLandmarks(const LandmarkMap& map, const World& world,
                                  double match_radius_m = 0.5);

}  // namespace semloc
