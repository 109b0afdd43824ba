// Worlds and poses the simulator and camera benchmarks share: generated hotels (cached per
// size, so a benchmark's setup is not timed twice) and a free pose in a corridor.
#pragma once

#include <map>
#include <stdexcept>
#include <utility>

#include "sim/physics_world.h"
#include "worlds/generator.h"
#include "worlds/world.h"

namespace semloc {

// The `hotel` template with `rooms` rooms and `people` people walking, generate seed 1.
inline const World& BenchHotel(int rooms, int people) {
  static std::map<std::pair<int, int>, World> cache;
  auto it = cache.find({rooms, people});
  if (it == cache.end()) {
    GeneratorParams p;
    p.template_name = "hotel";
    p.rooms = rooms;
    p.people = people;
    p.seed = 1;
    it = cache.emplace(std::make_pair(rooms, people), GenerateWorld(p)).first;
  }
  return it->second;
}

// The first free pose along the centre line of the first corridor, 2 m in, heading along it.
inline Pose2 CorridorPose(const World& w, const PhysicsWorld& physics) {
  for (const Room& room : w.rooms) {
    if (room.type != "corridor") continue;
    const Aabb b = PolygonBounds(room.polygon);
    const bool along_x = b.max.x - b.min.x > b.max.y - b.min.y;
    for (double s = 2.0; s < 30.0; s += 0.1) {
      const Pose2 p = along_x ? Pose2{b.min.x + s, 0.5 * (b.min.y + b.max.y), 0.0}
                              : Pose2{0.5 * (b.min.x + b.max.x), b.min.y + s, M_PI / 2};
      if (physics.PoseIsFree(p, 0.1)) return p;
    }
  }
  throw std::runtime_error("no free corridor pose in the hotel");
}

}  // namespace semloc
