// The semantic layer of a map (the paper's section 3.4): landmark containers {C_i}, one per
// class, each holding that class's landmarks with centroid, orientation, footprint extent,
// observation count and confidence. Saved as semantic.yaml beside map.yaml and loaded with it
// as one map bundle (map_bundle.h).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "worlds/geometry.h"
#include "worlds/object_class.h"
#include "worlds/world.h"

namespace semloc {

inline constexpr int kSemanticSchemaVersion = 1;

struct Landmark {
  int id = 0;
  ObjectClass cls = ObjectClass::kTable;
  Vec2 centroid;          // map frame, m
  double yaw_rad = 0.0;   // orientation of the footprint's long side
  double length_m = 0.0;  // footprint extent along yaw
  double width_m = 0.0;   // and across
  int observations = 0;   // frames that saw it
  double confidence = 0.0;  // mean detection confidence
};

class LandmarkMap {
 public:
  // Container C_i: every landmark of one class, in id order.
  const std::vector<Landmark>& Container(ObjectClass cls) const {
    return containers_[static_cast<int>(cls)];
  }
  void Add(Landmark l);  // assigns the next id when l.id < 0
  size_t Size() const;
  std::vector<Landmark> All() const;  // every landmark, by class then id

 private:
  std::array<std::vector<Landmark>, kObjectClassCount> containers_;
  int next_id_ = 0;
};

std::string LandmarkMapToYaml(const LandmarkMap& map);
void SaveLandmarkMap(const LandmarkMap& map, const std::string& path);
// Throws InputError naming the file, line and field.
LandmarkMap LoadLandmarkMap(const std::string& path);
LandmarkMap ParseLandmarkMap(const std::string& yaml_text, const std::string& name);

// The world's static objects as landmarks with their true footprints (the footprint polygon's
// centroid and side lengths, the object's heading; observations 1, confidence 1): the layer a
// perfect semantic mapper would build, for localizing on ground truth, tests and benchmarks.
// Dynamic objects (people) are left out.
LandmarkMap LandmarksFromWorld(const World& world);

}  // namespace semloc
