// Controllers driven by a kinematic unicycle (no physics): A*, the waypoint follower, the
// coverage tour and the wander controller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "robot/astar_planner.h"
#include "robot/controller.h"
#include "robot/coverage_tour.h"
#include "robot/errand_controller.h"
#include "robot/laser_scan.h"
#include "robot/robot_description.h"
#include "robot/wander_controller.h"
#include "robot/waypoint_follower.h"
#include "worlds/generator.h"
#include "worlds/occupancy_grid.h"
#include "worlds/rasterize.h"
#include "worlds/world.h"

namespace semloc {
namespace {

constexpr double kDt = 0.1;  // control period of the kinematic runs (10 Hz)

// The unicycle: x += v cos(theta) dt, y += v sin(theta) dt, theta += w dt.
void Integrate(Pose2& pose, const VelocityCommand& c, double dt) {
  pose.x += c.v_mps * std::cos(pose.yaw_rad) * dt;
  pose.y += c.v_mps * std::sin(pose.yaw_rad) * dt;
  pose.yaw_rad = NormalizeAngle(pose.yaw_rad + c.w_radps * dt);
}

// Obstacles the robot's body can hit: everything between the floor and 0.2 m.
OccupancyGrid BodyGrid(const World& world, double inflation_m) {
  RasterizeOptions o;
  o.resolution_m = 0.05;
  o.z_low_m = 0.0;
  o.z_high_m = 0.2;
  o.inflation_m = inflation_m;
  return RasterizeWorld(world, o);
}

bool FreeAt(const OccupancyGrid& g, const Vec2& p) {
  const CellIndex c = g.WorldToCell(p);
  return g.IsFree(c.x, c.y);
}

// Distance from p along dir to the first cell of `g` that is not free (a grid traversal,
// Amanatides & Woo 1987), or +inf within max_m.
double CastRay(const OccupancyGrid& g, const Vec2& p, const Vec2& dir, double max_m) {
  const double res = g.resolution_m;
  const double ox = (p.x - g.origin.x) / res, oy = (p.y - g.origin.y) / res;
  int x = static_cast<int>(std::floor(ox)), y = static_cast<int>(std::floor(oy));
  const int sx = dir.x > 0 ? 1 : -1, sy = dir.y > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dtx = dir.x != 0 ? res / std::abs(dir.x) : inf;
  const double dty = dir.y != 0 ? res / std::abs(dir.y) : inf;
  double tx = dir.x != 0 ? ((sx > 0 ? x + 1 - ox : ox - x) * res) / std::abs(dir.x) : inf;
  double ty = dir.y != 0 ? ((sy > 0 ? y + 1 - oy : oy - y) * res) / std::abs(dir.y) : inf;
  double t = 0.0;
  while (t < max_m) {
    if (!g.IsFree(x, y)) return t;
    if (tx < ty) {
      t = tx;
      tx += dtx;
      x += sx;
    } else {
      t = ty;
      ty += dty;
      y += sy;
    }
  }
  return inf;
}

// An LDS-01-like scan (360 beams, 0.12-3.5 m) cast through `obstacles` from the lidar.
LaserScan CastScan(const OccupancyGrid& obstacles, const Pose2& base, const RobotDescription& robot,
                   double stamp_s) {
  LaserScan scan;
  scan.stamp_s = stamp_s;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 2.0 * M_PI / 360.0;
  scan.range_min_m = 0.12;
  scan.range_max_m = 3.5;
  scan.sensor_pose = robot.lidar_mount;
  scan.ranges_m.resize(360);
  const Pose2 lidar = base.Compose(robot.lidar_mount);
  for (size_t i = 0; i < 360; ++i) {
    const double a = lidar.yaw_rad + scan.BeamAngle(i);
    const double r =
        CastRay(obstacles, lidar.Position(), {std::cos(a), std::sin(a)}, scan.range_max_m);
    scan.ranges_m[i] =
        r < scan.range_min_m ? -std::numeric_limits<float>::infinity() : static_cast<float>(r);
  }
  return scan;
}

GeneratorParams Template(const std::string& name, int rooms = 0) {
  GeneratorParams p;
  p.template_name = name;
  p.rooms = rooms;
  return p;
}

// Every point of the polyline, sampled at a quarter cell, lies on a free cell.
bool PolylineFree(const OccupancyGrid& g, const std::vector<Vec2>& pts) {
  for (size_t i = 1; i < pts.size(); ++i) {
    const Vec2 d = pts[i] - pts[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.Norm() / (0.25 * g.resolution_m))));
    for (int k = 0; k <= n; ++k) {
      if (!FreeAt(g, pts[i - 1] + d * (static_cast<double>(k) / n))) return false;
    }
  }
  return true;
}

// --- Controller ---------------------------------------------------------------------------

TEST(Controller, LimitVelocityCommandClampsSpeedAndAcceleration) {
  const RobotDescription robot;
  const VelocityCommand c = LimitVelocityCommand({1.0, -5.0}, {}, robot, 0.0);
  EXPECT_DOUBLE_EQ(c.v_mps, robot.max_v_mps);
  EXPECT_DOUBLE_EQ(c.w_radps, -robot.max_w_radps);
  const VelocityCommand r = LimitVelocityCommand({0.26, 1.8}, {0.0, 0.0}, robot, 0.1);
  EXPECT_NEAR(r.v_mps, robot.max_accel_mps2 * 0.1, 1e-12);
  EXPECT_NEAR(r.w_radps, robot.max_alpha_radps2 * 0.1, 1e-12);
}

// --- A* -----------------------------------------------------------------------------------

TEST(AStar, EmptyGridPathIsOctileShortest) {
  OccupancyGrid g(100, 80, 0.05, {-1.0, 2.0, 0.0}, kCellFree);
  AStarParams p;
  p.clearance_cost_weight = 0.0;
  AStarPlanner planner(g, p);
  const Vec2 start = g.CellCentre(5, 5), goal = g.CellCentre(80, 40);
  const AStarPath path = planner.Plan(start, goal);
  ASSERT_TRUE(path.Found());
  const double octile = 0.05 * (75 + (std::sqrt(2.0) - 1.0) * 35);
  EXPECT_NEAR(path.cell_path_length_m, octile, 1e-9);
  EXPECT_NEAR(path.cost, octile, 1e-4);
  // Simplified: the straight line, no longer than the octile bound, no shorter than Euclid.
  EXPECT_EQ(path.points.size(), 2u);
  EXPECT_LE(path.length_m, octile + 1e-9);
  EXPECT_NEAR(path.length_m, (goal - start).Norm(), 1e-9);
  EXPECT_EQ(path.points.front(), start);
  EXPECT_EQ(path.points.back(), goal);
}

TEST(AStar, PathThroughGapNeverTouchesOccupiedCells) {
  OccupancyGrid g(100, 100, 0.05, {0.0, 0.0, 0.0}, kCellFree);
  for (int y = 0; y < 100; ++y) {
    if (y >= 70 && y < 76) continue;  // the gap
    g.At(49, y) = g.At(50, y) = kCellOccupied;
  }
  g.At(20, 30) = kCellUnknown;  // unknown counts as blocked
  for (double weight : {0.0, 2.0}) {
    AStarParams p;
    p.clearance_cost_weight = weight;
    AStarPlanner planner(g, p);
    const AStarPath path = planner.Plan(g.CellCentre(10, 10), g.CellCentre(90, 10));
    ASSERT_TRUE(path.Found()) << weight;
    EXPECT_TRUE(PolylineFree(g, path.points)) << weight;
    // It must climb to the gap and back: at least twice the 60-cell rise.
    EXPECT_GT(path.length_m, 0.05 * 2 * 60) << weight;
    EXPECT_LE(path.length_m, path.cell_path_length_m + 1e-9);
    EXPECT_LT(path.points.size(), 8u) << weight;  // simplified to a few corners
  }
}

TEST(AStar, NoPathWhenGoalIsEnclosed) {
  OccupancyGrid g(60, 60, 0.05, {0.0, 0.0, 0.0}, kCellFree);
  for (int i = 30; i <= 40; ++i) {
    g.At(i, 30) = g.At(i, 40) = g.At(30, i) = g.At(40, i) = kCellOccupied;
  }
  AStarPlanner planner(g);
  const AStarPath path = planner.Plan(g.CellCentre(5, 5), g.CellCentre(35, 35));
  EXPECT_FALSE(path.Found());
  EXPECT_GT(path.expanded_cells, 0);
  EXPECT_TRUE(planner.Plan(g.CellCentre(5, 5), g.CellCentre(5, 50)).Found());
}

TEST(AStar, SnapsStartAndGoalToTheNearestFreeCell) {
  OccupancyGrid g(60, 60, 0.05, {0.0, 0.0, 0.0}, kCellFree);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 5; ++x) g.At(x, y) = kCellOccupied;
  }
  AStarPlanner planner(g);
  // 0.15 m inside the occupied band: snapped to its edge (cell 5).
  const AStarPath path = planner.Plan({0.1, 1.0}, {2.5, 1.0});
  ASSERT_TRUE(path.Found());
  EXPECT_NEAR(path.points.front().x, g.CellCentre(5, 0).x, 1e-9);
  EXPECT_EQ(path.points.back(), (Vec2{2.5, 1.0}));
  // Beyond the snap radius there is no start.
  AStarParams tight;
  tight.snap_radius_m = 0.05;
  AStarPlanner strict(g, tight);
  EXPECT_FALSE(strict.Plan({0.1, 1.0}, {2.5, 1.0}).Found());
}

TEST(AStar, PlanToNearestReachesTheCheapestGoal) {
  OccupancyGrid g(80, 40, 0.05, {0.0, 0.0, 0.0}, kCellFree);
  AStarPlanner planner(g);
  const std::vector<Vec2> goals{g.CellCentre(70, 20), g.CellCentre(30, 20), g.CellCentre(75, 5)};
  int k = -1;
  const AStarPath path = planner.PlanToNearest(g.CellCentre(10, 20), goals, &k);
  ASSERT_TRUE(path.Found());
  EXPECT_EQ(k, 1);
  EXPECT_EQ(path.points.back(), goals[1]);
}

TEST(AStar, KeepsOffWallsInAGeneratedHotel) {
  const RobotDescription robot;
  const World world = GenerateWorld(Template("hotel", 6));
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  AStarPlanner planner(cspace);
  // From bedroom 0 to bedroom 5: out through a door, along the corridor, in through another.
  const Vec2 a = PolygonCentroid(world.rooms[0].polygon),
             b = PolygonCentroid(world.rooms[5].polygon);
  const AStarPath path = planner.Plan(a, b);
  ASSERT_TRUE(path.Found());
  EXPECT_TRUE(PolylineFree(cspace, path.points));
  EXPECT_GE(path.length_m, (b - a).Norm());
}

TEST(AStar, CrossesA200RoomHotel) {
  const RobotDescription robot;
  const World world = GenerateWorld(Template("hotel", 200));
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  AStarPlanner planner(cspace);
  // From the first bedroom to the last: through both wings and the spine.
  const Vec2 a = PolygonCentroid(world.rooms.front().polygon);
  Vec2 b;
  for (const Room& r : world.rooms) {
    if (r.type != "corridor") b = PolygonCentroid(r.polygon);
  }
  const AStarPath path = planner.Plan(a, b);
  ASSERT_TRUE(path.Found());
  EXPECT_TRUE(PolylineFree(cspace, path.points));
  EXPECT_GE(path.length_m, (b - a).Norm());
  EXPECT_LT(path.points.size(), 40u);
}

// --- WaypointFollower ---------------------------------------------------------------------

TEST(WaypointFollower, TurnsInPlaceTowardsAWaypointBehind) {
  const RobotDescription robot;
  WaypointFollower follower({{0, 0}, {-2, 0}}, robot);
  const VelocityCommand c = follower.Update({0.0, {0, 0, 0}, nullptr, 0.0});
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_GT(std::abs(c.w_radps), 0.5);
  EXPECT_FALSE(follower.Done());
}

TEST(WaypointFollower, ReachesAGoalInThePaperWorld) {
  const RobotDescription robot;
  const World world = GenerateWorld(Template("paper"));
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  AStarPlanner planner(cspace);
  const Vec2 goal{10.5, 12.0};  // room 3, across the corridor
  Pose2 pose{3.0, 3.0, 0.0};    // room 0, beside the table
  ASSERT_TRUE(FreeAt(cspace, goal));
  const AStarPath path = planner.Plan(pose.Position(), goal);
  ASSERT_TRUE(path.Found());
  WaypointFollower follower(path.points, robot);
  double t = 0.0;
  for (; t < 300.0 && !follower.Done(); t += kDt) {
    const VelocityCommand c = follower.Update({t, pose, nullptr, kDt});
    ASSERT_LE(std::abs(c.v_mps), robot.max_v_mps + 1e-12);
    ASSERT_LE(std::abs(c.w_radps), robot.max_w_radps + 1e-12);
    Integrate(pose, c, kDt);
    ASSERT_TRUE(FreeAt(cspace, pose.Position())) << "t=" << t << " at " << pose.x << "," << pose.y;
  }
  EXPECT_TRUE(follower.Done());
  EXPECT_EQ(path.points.back(), goal);
  EXPECT_LT((pose.Position() - goal).Norm(), WaypointFollowerParams{}.goal_tolerance_m);
  // Not much slower than cruising the path length.
  EXPECT_LT(t, 2.0 * path.length_m / WaypointFollowerParams{}.cruise_v_mps + 20.0);
}

// --- ErrandController ----------------------------------------------------------------------

struct ErrandRun {
  std::vector<Pose2> poses;
  std::vector<VelocityCommand> commands;
  bool always_free = true;
};

// The free configuration-space pose nearest the centre of room 0, facing +x.
Pose2 FreeStartInFirstRoom(const World& world) {
  const RobotDescription robot;
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  const Vec2 c = PolygonCentroid(world.rooms[0].polygon);
  const std::optional<CellIndex> cell = AStarPlanner(cspace).SnapToTraversable(c);
  EXPECT_TRUE(cell.has_value());
  const Vec2 p = cell ? cspace.CellCentre(cell->x, cell->y) : c;
  return {p.x, p.y, 0.0};
}

ErrandRun RunErrands(const World& world, const Pose2& start, uint64_t seed, double limit_s,
                     int min_goals_reached) {
  const RobotDescription robot;
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  EXPECT_TRUE(FreeAt(cspace, start.Position()));
  ErrandParams p;
  p.seed = seed;
  ErrandController errands(cspace, robot, p);
  ErrandRun run;
  Pose2 pose = start;
  for (double t = 0.0; t < limit_s; t += kDt) {
    const VelocityCommand c = errands.Update({t, pose, nullptr, kDt});
    Integrate(pose, c, kDt);
    run.poses.push_back(pose);
    run.commands.push_back(c);
    run.always_free = run.always_free && FreeAt(cspace, pose.Position());
  }
  EXPECT_FALSE(errands.Done());
  EXPECT_GE(errands.GoalsReached(), min_goals_reached) << "in " << limit_s << " s";
  for (const Vec2& g : errands.Goals()) EXPECT_TRUE(FreeAt(cspace, g));
  return run;
}

TEST(ErrandController, LeavesTheStartRoomAndVisitsOthers) {
  // A 12-room hotel, starting in a room: within 300 s the robot has been in at least four
  // other rooms or corridors, never off the free configuration space.
  const World world = GenerateWorld(Template("hotel", 12));
  const Pose2 start = FreeStartInFirstRoom(world);
  const ErrandRun run = RunErrands(world, start, 3, 300.0, 3);
  EXPECT_TRUE(run.always_free);
  std::set<int> visited;
  for (const Pose2& p : run.poses) visited.insert(RoomContaining(world, p.Position()));
  visited.erase(-1);
  EXPECT_GE(visited.size(), 5u);
  double farthest = 0.0;
  for (const Pose2& p : run.poses) {
    farthest = std::max(farthest, (p.Position() - start.Position()).Norm());
  }
  EXPECT_GT(farthest, 6.0);
}

TEST(ErrandController, SameSeedSameCommandsAnotherSeedAnotherRoute) {
  const World world = GenerateWorld(Template("hotel", 12));
  const Pose2 start = FreeStartInFirstRoom(world);
  const ErrandRun a = RunErrands(world, start, 3, 120.0, 1);
  const ErrandRun b = RunErrands(world, start, 3, 120.0, 1);
  const ErrandRun other = RunErrands(world, start, 4, 120.0, 1);
  ASSERT_EQ(a.commands.size(), b.commands.size());
  for (size_t i = 0; i < a.commands.size(); ++i) {
    ASSERT_EQ(a.commands[i].v_mps, b.commands[i].v_mps) << i;
    ASSERT_EQ(a.commands[i].w_radps, b.commands[i].w_radps) << i;
  }
  EXPECT_GT((a.poses.back().Position() - other.poses.back().Position()).Norm(), 0.5);
}

// --- CoverageTour -------------------------------------------------------------------------

struct TourRun {
  bool done = false;
  double sim_time_s = 0.0;
  bool always_free = true;
  std::vector<Pose2> poses;
};

TourRun RunTour(CoverageTour& tour, const OccupancyGrid& cspace, Pose2 pose, double limit_s) {
  TourRun run;
  for (double t = 0.0; t < limit_s && !tour.Done(); t += kDt) {
    Integrate(pose, tour.Update({t, pose, nullptr, kDt}), kDt);
    run.poses.push_back(pose);
    run.always_free = run.always_free && FreeAt(cspace, pose.Position());
    run.sim_time_s = t;
  }
  run.done = tour.Done();
  return run;
}

void ExpectTourCoversWorld(const World& world, const Pose2& start) {
  const RobotDescription robot;
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  CoverageTour tour(world, cspace, start, robot);
  EXPECT_TRUE(tour.UnreachableRooms().empty());
  for (const TourStop& s : tour.Stops()) {
    EXPECT_TRUE(FreeAt(cspace, s.viewpoint));
    EXPECT_TRUE(PolylineFree(cspace, s.path));
  }
  const TourRun run = RunTour(tour, cspace, start, 4000.0);
  EXPECT_TRUE(run.done) << "after " << run.sim_time_s << " s";
  EXPECT_TRUE(run.always_free);
  for (const Room& room : world.rooms) {
    const Vec2 c = PolygonCentroid(room.polygon);
    double nearest = 1e9;
    for (const Pose2& p : run.poses) nearest = std::min(nearest, (p.Position() - c).Norm());
    EXPECT_LT(nearest, 1.0) << room.type << " " << room.id;
  }
}

TEST(CoverageTour, PaperWorldPassesEveryRoomCentre) {
  const World world = GenerateWorld(Template("paper"));
  ExpectTourCoversWorld(world, {6.0, 7.0, 0.0});  // corridor centre
}

TEST(CoverageTour, SmallHotelPassesEveryRoomCentre) {
  const World world = GenerateWorld(Template("hotel", 6));
  const Vec2 start = PolygonCentroid(world.rooms[0].polygon);
  ExpectTourCoversWorld(world, {start.x, start.y, 1.0});
}

TEST(CoverageTour, ReportsARoomWithoutADoor) {
  // Two 4 m x 4 m rooms side by side, no door between them.
  World world;
  const std::vector<std::pair<Vec2, Vec2>> walls{
      {{0, 0}, {8, 0}}, {{8, 0}, {8, 4}}, {{8, 4}, {0, 4}}, {{0, 4}, {0, 0}}, {{4, 0}, {4, 4}}};
  for (size_t i = 0; i < walls.size(); ++i) {
    world.walls.push_back({static_cast<int>(i), walls[i].first, walls[i].second, 0.1, 2.5});
  }
  world.rooms.push_back({0, "office", {{0, 0}, {4, 0}, {4, 4}, {0, 4}}});
  world.rooms.push_back({1, "office", {{4, 0}, {8, 0}, {8, 4}, {4, 4}}});
  const RobotDescription robot;
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  CoverageTour tour(world, cspace, {1.0, 1.0, 0.0}, robot);
  ASSERT_EQ(tour.UnreachableRooms(), std::vector<int>{1});
  ASSERT_EQ(tour.Stops().size(), 1u);
  EXPECT_EQ(tour.Stops()[0].room_id, 0);
  const TourRun run = RunTour(tour, cspace, {1.0, 1.0, 0.0}, 200.0);
  EXPECT_TRUE(run.done);
  EXPECT_TRUE(run.always_free);
}

TEST(CoverageTour, SkipsStopsWhenTheRobotIsHeld) {
  const RobotDescription robot;
  const World world = GenerateWorld(Template("paper"));
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  CoverageTourParams p;
  p.stall_timeout_s = 5.0;
  p.max_replans_per_stop = 1;
  const Pose2 held{6.0, 7.0, 0.0};  // commands are ignored: the robot never moves
  CoverageTour tour(world, cspace, held, robot, p);
  double t = 0.0;
  for (; t < 1000.0 && !tour.Done(); t += kDt) tour.Update({t, held, nullptr, kDt});
  EXPECT_TRUE(tour.Done());
  EXPECT_EQ(tour.SkippedStops().size(), tour.Stops().size());
  EXPECT_LT(t, tour.Stops().size() * 2 * (p.stall_timeout_s + 1.0));
}

TEST(CoverageTour, IsDeterministic) {
  const RobotDescription robot;
  const World world = GenerateWorld(Template("hotel", 6));
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  CoverageTour a(world, cspace, {2.0, 2.0, 0.0}, robot), b(world, cspace, {2.0, 2.0, 0.0}, robot);
  ASSERT_EQ(a.Stops().size(), b.Stops().size());
  for (size_t i = 0; i < a.Stops().size(); ++i) {
    EXPECT_EQ(a.Stops()[i].room_id, b.Stops()[i].room_id);
    EXPECT_EQ(a.Stops()[i].viewpoint, b.Stops()[i].viewpoint);
    EXPECT_EQ(a.Stops()[i].path, b.Stops()[i].path);
  }
}

// --- WanderController ---------------------------------------------------------------------

struct WanderRun {
  std::vector<VelocityCommand> commands;
  std::vector<Pose2> poses;
  bool always_free = true;
  double travelled_m = 0.0;
};

WanderRun RunWander(const World& world, Pose2 pose, uint64_t seed, double duration_s,
                    WanderParams p = {}) {
  const RobotDescription robot;
  const OccupancyGrid cspace = ConfigurationSpace(world, robot);
  const OccupancyGrid body = BodyGrid(world, 0.0);  // what the lidar sees
  p.seed = seed;
  WanderController wander(robot, p);
  WanderRun run;
  for (double t = 0.0; t < duration_s; t += kDt) {
    const LaserScan scan = CastScan(body, pose, robot, t);
    const VelocityCommand c = wander.Update({t, pose, &scan, kDt});
    run.commands.push_back(c);
    const Vec2 before = pose.Position();
    Integrate(pose, c, kDt);
    run.travelled_m += (pose.Position() - before).Norm();
    run.poses.push_back(pose);
    run.always_free = run.always_free && FreeAt(cspace, pose.Position());
  }
  return run;
}

TEST(Wander, StaysInFreeSpaceFor120Seconds) {
  const World world = GenerateWorld(Template("paper"));
  for (const Pose2 start : {Pose2{6.0, 7.0, 0.0}, Pose2{3.0, 3.0, 2.0}}) {
    const WanderRun run = RunWander(world, start, 7, 120.0);
    EXPECT_TRUE(run.always_free) << start.x << "," << start.y;
    EXPECT_GT(run.travelled_m, 8.0);  // it wanders, it does not cower
  }
}

TEST(Wander, SameSeedSameCommands) {
  const World world = GenerateWorld(Template("paper"));
  WanderParams p;
  p.heading_change_mean_interval_s = 5.0;
  const WanderRun a = RunWander(world, {3.0, 3.0, 0.5}, 11, 40.0, p);
  const WanderRun b = RunWander(world, {3.0, 3.0, 0.5}, 11, 40.0, p);
  ASSERT_EQ(a.commands.size(), b.commands.size());
  for (size_t i = 0; i < a.commands.size(); ++i) {
    ASSERT_EQ(a.commands[i].v_mps, b.commands[i].v_mps) << i;
    ASSERT_EQ(a.commands[i].w_radps, b.commands[i].w_radps) << i;
  }
  // Another seed changes heading at other times: the runs part.
  const WanderRun c = RunWander(world, {3.0, 3.0, 0.5}, 12, 40.0, p);
  bool differ = false;
  for (size_t i = 0; i < a.commands.size() && !differ; ++i) {
    differ = a.commands[i].v_mps != c.commands[i].v_mps ||
             a.commands[i].w_radps != c.commands[i].w_radps;
  }
  EXPECT_TRUE(differ);
}

TEST(Wander, StopsWithoutAScan) {
  WanderController wander(RobotDescription{});
  const VelocityCommand c = wander.Update({0.0, {}, nullptr, kDt});
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_EQ(c.w_radps, 0.0);
}

}  // namespace
}  // namespace semloc
