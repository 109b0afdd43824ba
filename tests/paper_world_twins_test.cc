// Whether the `paper` world's rooms can be told apart by the lidar at all (issue 7 item 5).
// The paper's AMCL finds the true room when it has enough particles (its figure 11), so its
// rooms, though of one size and door, differ to a 2D lidar. The test starts the filter with
// equal mass on the true pose and on its twins (the same pose carried into every other room
// of the same shell and door) and lets the robot wander: the filter must end on the truth
// far more often than the one-in-four a world of identical-looking rooms gives.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "sim/experiment.h"
#include "sim/lidar.h"
#include "sim/localization_trial.h"
#include "worlds/generator.h"
#include "worlds/geometry.h"
#include "worlds/random.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

Vec2 Centroid(const Polygon& p) {
  Vec2 c{0, 0};
  for (const Vec2& v : p) c = {c.x + v.x / p.size(), c.y + v.y / p.size()};
  return c;
}

Vec2 DoorCentre(const World& w, const Door& d) {
  const Wall& wall = w.walls[d.wall_id];
  const double len = std::hypot(wall.b.x - wall.a.x, wall.b.y - wall.a.y);
  return {wall.a.x + (wall.b.x - wall.a.x) * d.offset_m / len,
          wall.a.y + (wall.b.y - wall.a.y) * d.offset_m / len};
}

// The door of a room: the one whose centre lies on the room's outline.
Vec2 RoomDoor(const World& w, const Room& r) {
  for (const Door& d : w.doors) {
    const Vec2 c = DoorCentre(w, d);
    for (size_t i = 0; i < r.polygon.size(); ++i) {
      const Vec2 a = r.polygon[i], b = r.polygon[(i + 1) % r.polygon.size()];
      const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const double t = ((c.x - a.x) * (b.x - a.x) + (c.y - a.y) * (b.y - a.y)) / (len * len);
      if (std::abs(cross) / len < 0.1 && t > 0 && t < 1) return c;
    }
  }
  ADD_FAILURE() << "room " << r.id << " has no door";
  return {0, 0};
}

// Rigid maps (rotation by k * 90 degrees about the room centre, then a translation) that
// carry room `from` with its door onto each other room of the same shell.
std::vector<Pose2> TwinTransforms(const World& w, const Room& from) {
  const Vec2 c0 = Centroid(from.polygon), d0 = RoomDoor(w, from);
  std::vector<Pose2> out;
  for (const Room& to : w.rooms) {
    if (to.id == from.id || to.type == "corridor") continue;
    const Vec2 c1 = Centroid(to.polygon), d1 = RoomDoor(w, to);
    for (int k = 0; k < 4; ++k) {
      const double a = k * M_PI / 2;
      const Vec2 v{d0.x - c0.x, d0.y - c0.y};
      const Vec2 rv{std::cos(a) * v.x - std::sin(a) * v.y, std::sin(a) * v.x + std::cos(a) * v.y};
      if (std::hypot(c1.x + rv.x - d1.x, c1.y + rv.y - d1.y) < 0.05) {
        // p -> c1 + R(a) (p - c0), written as a pose: translation c1 - R(a) c0, yaw a.
        out.push_back({c1.x - (std::cos(a) * c0.x - std::sin(a) * c0.y),
                       c1.y - (std::sin(a) * c0.x + std::cos(a) * c0.y), a});
      }
    }
  }
  return out;
}

Pose2 Apply(const Pose2& t, const Pose2& p) {
  return {t.x + std::cos(t.yaw_rad) * p.x - std::sin(t.yaw_rad) * p.y,
          t.y + std::sin(t.yaw_rad) * p.x + std::cos(t.yaw_rad) * p.y,
          NormalizeAngle(p.yaw_rad + t.yaw_rad)};
}

TEST(PaperWorldTwins, LidarTellsTheTrueRoomFromItsTwinsGivenEqualStartingMass) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 1;
  const World world = GenerateWorld(gp);
  const auto map = MakeAmclMap(RasterizeWorld(world), 2.0);
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  AmclParams ap;  // nav2 defaults, as the experiments' baseline
  ap.max_particles = 2000;
  TrialParams tp;
  tp.max_iterations = 200;

  int trials = 0, truth_wins = 0, twin_wins = 0;
  for (int i = 0; trials < 30; ++i) {
    const uint64_t seed = TrialSeed(1, i);
    const Pose2 start = TrialStartPose(world, sp, seed, i);
    const Room* room = nullptr;
    for (const Room& r : world.rooms) {
      if (r.type != "corridor" && PolygonContains(r.polygon, {start.x, start.y})) room = &r;
    }
    if (!room) continue;  // corridor starts: the corridor is its own 180-degree twin
    const std::vector<Pose2> twins = TwinTransforms(world, *room);
    ASSERT_EQ(twins.size(), 3u) << "room " << room->id;
    ++trials;
    LocalizationTrial t(world, map, sp, ap, start, seed, tp);
    t.SetInitializer([&](Amcl& f, const Simulation&) {
      Rng rng(seed);
      std::vector<Pose2> poses;
      std::vector<Pose2> centres{start};
      for (const Pose2& tw : twins) centres.push_back(Apply(tw, start));
      for (const Pose2& c : centres) {
        for (int j = 0; j < 500; ++j) {
          poses.push_back({c.x + rng.Normal(0, 0.15), c.y + rng.Normal(0, 0.15),
                           NormalizeAngle(c.yaw_rad + rng.Normal(0, 0.075))});
        }
      }
      f.SetParticles(poses);
    });
    Pose2 estimate, truth;
    t.SetObserver([&](const TrialFrame& fr) {
      estimate = fr.filter->estimate();
      truth = fr.sim->TruePose();
    });
    const TrialResult r = t.Run();
    if (!r.summary.converged) continue;
    const double d_truth = std::hypot(estimate.x - truth.x, estimate.y - truth.y);
    if (d_truth < 1.0) {
      ++truth_wins;
      continue;
    }
    // Carry the current truth into the twin rooms: the trajectory's twin moves rigidly.
    for (const Pose2& tw : twins) {
      const Pose2 q = Apply(tw, truth);
      if (std::hypot(estimate.x - q.x, estimate.y - q.y) < 1.0) ++twin_wins;
    }
  }
  // Identical-looking rooms give about 1 in 4 (9 of 30 measured with identical sofas); the
  // paper world's rooms differ in the sofa's place and one solid piece each.
  EXPECT_GE(truth_wins, 18) << "twins " << twin_wins << " of " << trials;
  EXPECT_LE(twin_wins, 6) << "truth " << truth_wins << " of " << trials;
}

}  // namespace
}  // namespace semloc
