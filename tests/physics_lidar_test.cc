#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "robot/laser_scan.h"
#include "robot/robot_description.h"
#include "sim/lidar.h"
#include "sim/physics_world.h"
#include "worlds/furniture.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/random.h"
#include "worlds/world.h"

namespace semloc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The Waffle's lidar sits 0.064 m behind the base origin: a robot at (0.064, 0, 0) puts the
// sensor at the world origin looking along +x.
const RobotDescription kRobot;
const Pose2 kSensorAtOrigin{-kRobot.lidar_mount.x, 0.0, 0.0};

void AddWall(World& w, Vec2 a, Vec2 b, double thickness_m = 0.1) {
  Wall wall;
  wall.id = static_cast<int>(w.walls.size());
  wall.a = a;
  wall.b = b;
  wall.thickness_m = thickness_m;
  w.walls.push_back(wall);
}

// A long wall whose near face is the line x = face_x_m (facing -x).
World WallAt(double face_x_m) {
  World w;
  AddWall(w, {face_x_m + 0.05, -30.0}, {face_x_m + 0.05, 30.0});
  return w;
}

int AddObject(World& w, ObjectClass cls, const Pose2& pose) {
  WorldObject o = MakeFurniture(cls, pose);
  o.id = static_cast<int>(w.objects.size());
  w.objects.push_back(o);
  return o.id;
}

LidarParams Noiseless() {
  LidarParams p = LidarParamsFor(kRobot);
  p.sigma_range_m = 0.0;
  p.sigma_range_fraction = 0.0;
  p.dropout_prob = 0.0;
  p.spurious_prob = 0.0;
  return p;
}

// Distance along the unit ray o + t d (t > 0) to a circle, +inf if it misses.
double RayCircle(Vec2 o, Vec2 d, Vec2 c, double r) {
  const Vec2 oc = c - o;
  const double t_mid = oc.Dot(d);
  const double miss2 = oc.Dot(oc) - t_mid * t_mid;
  if (miss2 > r * r) return kInf;
  const double t = t_mid - std::sqrt(r * r - miss2);
  return t > 0 ? t : kInf;
}

// Perpendicular distance from c to the ray's line.
double LineDistance(Vec2 o, Vec2 d, Vec2 c) { return std::abs(d.Cross(c - o)); }

Vec2 Dir(double a) { return {std::cos(a), std::sin(a)}; }

bool SameBytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(LidarGeometry, WallAtAnAngleGivesAnalyticRanges) {
  const double face_x = 1.95;
  PhysicsWorld world(WallAt(face_x), kRobot);
  const Pose2 robot{0.3, 0.2, 0.3};
  world.ResetRobot(robot);
  const Lidar2D lidar(Noiseless());
  Rng rng(1);
  const LaserScan scan = lidar.Scan(world, 0.0, rng);
  ASSERT_EQ(scan.ranges_m.size(), 360u);
  EXPECT_EQ(scan.sensor_pose, kRobot.lidar_mount);
  EXPECT_DOUBLE_EQ(scan.angle_increment_rad, M_PI / 180.0);
  const Pose2 sensor = robot.Compose(kRobot.lidar_mount);
  const double d = face_x - sensor.x;
  int hits = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double c = std::cos(sensor.yaw_rad + scan.BeamAngle(i));
    const double expected = c > 0 ? d / c : kInf;
    if (std::abs(expected - scan.range_max_m) < 1e-3) continue;  // grazing the range limit
    if (expected < scan.range_max_m) {
      ++hits;
      EXPECT_NEAR(scan.ranges_m[i], expected, 1e-4) << "beam " << i;
      EXPECT_NEAR(lidar.TrueRange(world, i), expected, 1e-4) << "beam " << i;
    } else {
      EXPECT_EQ(scan.ranges_m[i], std::numeric_limits<float>::infinity()) << "beam " << i;
    }
  }
  // |angle| < acos(d / 3.5) ~ 60.7 degrees around the wall normal, one beam a degree.
  EXPECT_NEAR(hits, 2 * std::acos(d / 3.5) * 180 / M_PI, 2.0);
  const RayHit hit = lidar.TrueHit(world, 0);
  EXPECT_EQ(hit.kind, SurfaceKind::kWall);
  EXPECT_EQ(hit.index, 0);
}

TEST(LidarGeometry, TableShowsOnlyItsLegs) {
  World w = WallAt(3.0);
  const int table = AddObject(w, ObjectClass::kTable, {1.5, 0.0, 0.0});
  PhysicsWorld world(w, kRobot);
  world.ResetRobot(kSensorAtOrigin);
  LidarParams p = Noiseless();
  p.beams = 1440;  // a quarter degree: several beams per 5 cm leg
  const Lidar2D lidar(p);
  LaserScan scan;
  lidar.TrueScan(world, 0.0, &scan);

  std::vector<Vec2> legs;
  double leg_r = 0;
  for (const Part& part : w.objects[table].parts) {
    if (part.shape == PartShape::kCylinder) {
      legs.push_back(PartCentre(w.objects[table], part));
      leg_r = part.radius_m;
    }
  }
  ASSERT_EQ(legs.size(), 4u);
  std::vector<int> leg_hits(4, 0);
  int checked = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const Vec2 d = Dir(scan.BeamAngle(i));
    double expected = d.x > 0 ? 3.0 / d.x : kInf;
    int leg = -1;
    bool tangent = false;
    for (size_t k = 0; k < legs.size(); ++k) {
      if (std::abs(LineDistance({0, 0}, d, legs[k]) - leg_r) < 1e-4) tangent = true;
      const double t = RayCircle({0, 0}, d, legs[k], leg_r);
      if (t < expected) {
        expected = t;
        leg = static_cast<int>(k);
      }
    }
    if (tangent || std::abs(expected - p.range_max_m) < 1e-3) continue;
    ++checked;
    if (expected >= p.range_max_m) {
      EXPECT_EQ(scan.ranges_m[i], std::numeric_limits<float>::infinity()) << "beam " << i;
      continue;
    }
    EXPECT_NEAR(scan.ranges_m[i], expected, 1e-4) << "beam " << i;
    const RayHit hit = lidar.TrueHit(world, i);
    if (leg >= 0) {
      ++leg_hits[leg];
      EXPECT_EQ(hit.kind, SurfaceKind::kObject);
      EXPECT_EQ(hit.index, table);
    } else {
      EXPECT_EQ(hit.kind, SurfaceKind::kWall) << "beam " << i;
    }
  }
  EXPECT_GT(checked, 1400);
  for (int k = 0; k < 4; ++k) EXPECT_GE(leg_hits[k], 2) << "leg " << k;
  // Straight ahead the beam passes under the top, between the legs, to the wall.
  EXPECT_NEAR(scan.ranges_m[0], 3.0, 1e-4);
  // The top is above the robot too: it fits between the legs, not over a leg.
  EXPECT_TRUE(world.PoseIsFree({1.5, 0.0, 0.0}));
  EXPECT_FALSE(world.PoseIsFree({legs[0].x - kRobot.footprint_offset_x_m, legs[0].y, 0.0}));
}

TEST(LidarGeometry, StandingPersonOccludesTheWall) {
  World w = WallAt(3.0);
  // Facing +y, the legs (0.1 m either side of the body axis) lie along the beam at 0 rad.
  const int person = AddObject(w, ObjectClass::kPerson, {1.5, 0.0, M_PI / 2});
  PhysicsWorld world(w, kRobot);
  world.ResetRobot(kSensorAtOrigin);
  const Lidar2D lidar(Noiseless());
  const RayHit hit = lidar.TrueHit(world, 0);
  EXPECT_EQ(hit.kind, SurfaceKind::kObject);
  EXPECT_EQ(hit.index, person);
  EXPECT_NEAR(hit.range_m, 1.5 - 0.1 - 0.06, 1e-4);
  // People stand where they are when they have no loop.
  for (int s = 0; s < 100; ++s) world.Step();
  EXPECT_NEAR(lidar.TrueRange(world, 0), 1.34, 1e-4);
}

TEST(PhysicsPeople, PersonWalksItsWaypointLoop) {
  World w = WallAt(3.0);
  const int person = AddObject(w, ObjectClass::kPerson, {1.5, 0.0, M_PI / 2});
  w.objects[person].waypoints = {{1.5, -1.0}, {1.5, 1.0}};
  w.objects[person].speed_mps = 0.5;
  PhysicsWorld world(w, kRobot);
  world.ResetRobot(kSensorAtOrigin);
  ASSERT_EQ(world.PeopleCount(), 1u);
  EXPECT_EQ(world.PersonObjectIndex(0), person);
  const Lidar2D lidar(Noiseless());
  EXPECT_NEAR(lidar.TrueRange(world, 0), 1.34, 1e-4);  // in the way at first

  // Up to (1.5, 1) by t = 2 s, down to (1.5, -1) by t = 6 s, up again.
  const struct {
    double t_s, y_m, yaw_rad;
  } expect[] = {{1, 0.5, M_PI / 2},
                {3, 0.5, -M_PI / 2},
                {5, -0.5, -M_PI / 2},
                {7, -0.5, M_PI / 2},
                {9, 0.5, M_PI / 2}};
  int step = 0;
  for (const auto& e : expect) {
    while (step < static_cast<int>(std::lround(e.t_s / kPhysicsStepS))) {
      world.Step();
      ++step;
    }
    const Pose2 p = world.PersonPose(0);
    EXPECT_NEAR(p.x, 1.5, 1e-3) << "t " << e.t_s;
    EXPECT_NEAR(p.y, e.y_m, 1e-3) << "t " << e.t_s;
    EXPECT_NEAR(std::abs(NormalizeAngle(p.yaw_rad - e.yaw_rad)), 0.0, 1e-3) << "t " << e.t_s;
    // Half a metre aside, the person no longer hides the wall straight ahead.
    EXPECT_NEAR(lidar.TrueRange(world, 0), 3.0, 1e-4) << "t " << e.t_s;
  }
  World out = w;
  world.WriteDynamicPoses(out);
  EXPECT_NEAR(out.objects[person].pose.y, 0.5, 1e-3);
}

TEST(PhysicsRobot, FollowsTheVelocityCommandOnAnArc) {
  World w;
  PhysicsWorld world(w, kRobot);
  world.ResetRobot({0, 0, 0});
  const double v = 0.2, om = 0.5;
  world.SetRobotVelocity(v, om);
  for (int s = 0; s < 200; ++s) world.Step();
  // The base origin (the wheel axle) follows a circle of radius v / w.
  const double t = 2.0, r = v / om;
  const Pose2 p = world.RobotPose();
  EXPECT_NEAR(p.x, r * std::sin(om * t), 1e-4);
  EXPECT_NEAR(p.y, r * (1 - std::cos(om * t)), 1e-4);
  EXPECT_NEAR(p.yaw_rad, om * t, 1e-4);
  EXPECT_NEAR(world.TimeS(), 2.0, 1e-9);
  double v_meas = 0, w_meas = 0;
  world.RobotVelocity(&v_meas, &w_meas);
  // Box2D reports the velocity at the end of the step, a step's turn past the command's
  // heading: off by about w^2 * 0.064 m * dt.
  EXPECT_NEAR(v_meas, v, 5e-4);
  EXPECT_NEAR(w_meas, om, 1e-4);
  EXPECT_FALSE(world.RobotInContact());
}

TEST(PhysicsCollision, WallStopsTheRobot) {
  const double face_x = 0.95;
  PhysicsWorld world(WallAt(face_x), kRobot);
  world.ResetRobot({0, 0, 0});
  EXPECT_FALSE(world.RobotInContact());
  const double front = kRobot.footprint_offset_x_m + 0.5 * kRobot.footprint_length_m;
  world.SetRobotVelocity(kRobot.max_v_mps, 0.0);
  double min_gap = kInf;
  for (int s = 0; s < 1000; ++s) {
    world.Step();
    min_gap = std::min(min_gap, face_x - (world.RobotPose().x + front));
  }
  const Pose2 p = world.RobotPose();
  const double gap = face_x - (p.x + front);
  EXPECT_GT(min_gap, -1e-3);  // never inside the wall (Box2D allows 5 mm of slop)
  EXPECT_LT(gap, 0.02);       // but stopped against it (Box2D's 1 cm skin), not short of it
  EXPECT_NEAR(p.y, 0.0, 1e-3);
  EXPECT_NEAR(p.yaw_rad, 0.0, 1e-3);
  EXPECT_TRUE(world.RobotInContact());
  EXPECT_FALSE(world.PoseIsFree({face_x + 0.05, 0.0, 0.0}));
  // Backing off frees it.
  world.SetRobotVelocity(-kRobot.max_v_mps, 0.0);
  for (int s = 0; s < 100; ++s) world.Step();
  EXPECT_FALSE(world.RobotInContact());
  EXPECT_NEAR(world.RobotPose().x, p.x - 0.26, 0.01);
}

TEST(PhysicsRobot, PoseIsFreeHonoursClearance) {
  PhysicsWorld world(WallAt(1.0), kRobot);
  const double front = kRobot.footprint_offset_x_m + 0.5 * kRobot.footprint_length_m;
  const Pose2 near{1.0 - front - 0.03, 0.0, 0.0};  // 3 cm short of the wall
  EXPECT_TRUE(world.PoseIsFree(near));
  EXPECT_TRUE(world.PoseIsFree(near, 0.02));
  EXPECT_FALSE(world.PoseIsFree(near, 0.04));
  EXPECT_FALSE(world.PoseIsFree({1.0 - front + 0.01, 0.0, 0.0}));
  // The robot's own body never blocks.
  world.ResetRobot(near);
  EXPECT_TRUE(world.PoseIsFree(near));
}

TEST(LidarNoise, GaussianErrorAndDropoutsMatchTheParameters) {
  PhysicsWorld world(WallAt(1.5), kRobot);
  world.ResetRobot(kSensorAtOrigin);
  LidarParams p = LidarParamsFor(kRobot);
  p.spurious_prob = 0.0;
  const Lidar2D lidar(p);
  LaserScan truth;
  Lidar2D(Noiseless()).TrueScan(world, 0.0, &truth);
  Rng rng(7);
  LaserScan scan;
  const int scans = 300;
  long beams = 0, dropouts = 0, n = 0;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < scans; ++k) {
    lidar.Scan(world, 0.2 * k, rng, &scan);
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      ++beams;
      const float r = scan.ranges_m[i];
      if (std::isnan(r)) {
        ++dropouts;
        continue;
      }
      if (!(truth.ranges_m[i] < 2.5f)) continue;  // well inside the range limit
      ASSERT_TRUE(std::isfinite(r));
      const double e = static_cast<double>(r) - truth.ranges_m[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 20000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 5 * p.sigma_range_m / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, p.sigma_range_m, 0.03 * p.sigma_range_m);
  // Binomial: mean n p, sd sqrt(n p (1 - p)); five sd either way.
  const double expect = beams * p.dropout_prob;
  EXPECT_NEAR(static_cast<double>(dropouts), expect, 5 * std::sqrt(expect * (1 - p.dropout_prob)));
}

TEST(LidarNoise, ProportionalNoiseGrowsWithRange) {
  PhysicsWorld world(WallAt(1.5), kRobot);
  world.ResetRobot(kSensorAtOrigin);
  LidarParams p = Noiseless();
  p.proportional_noise = true;
  p.sigma_range_m = 0.01;
  p.sigma_range_fraction = 0.035;
  const Lidar2D lidar(p);
  LaserScan truth, scan;
  lidar.TrueScan(world, 0.0, &truth);
  Rng rng(11);
  double sum2 = 0;
  long n = 0;
  for (int k = 0; k < 200; ++k) {
    lidar.Scan(world, 0.0, rng, &scan);
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double t = truth.ranges_m[i];
      if (!(t < 2.5)) continue;
      const double z = (scan.ranges_m[i] - t) / std::max(0.01, 0.035 * t);
      sum2 += z * z;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.03);
}

TEST(LidarNoise, SpuriousReturnsAreShortAndAsFrequentAsTheParameterSays) {
  PhysicsWorld world(WallAt(1.5), kRobot);
  world.ResetRobot(kSensorAtOrigin);
  LidarParams p = Noiseless();
  p.spurious_prob = 0.05;
  const Lidar2D lidar(p);
  LaserScan truth, scan;
  lidar.TrueScan(world, 0.0, &truth);
  Rng rng(3);
  long beams = 0, spurious = 0;
  for (int k = 0; k < 100; ++k) {
    lidar.Scan(world, 0.0, rng, &scan);
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      ++beams;
      const float r = scan.ranges_m[i], t = truth.ranges_m[i];
      if (r == t) continue;
      ++spurious;
      ASSERT_TRUE(std::isfinite(r)) << "beam " << i;
      EXPECT_GE(r, p.range_min_m);
      EXPECT_LE(r, std::min(t, static_cast<float>(p.range_max_m)));
    }
  }
  const double expect = beams * p.spurious_prob;
  EXPECT_NEAR(static_cast<double>(spurious), expect, 5 * std::sqrt(expect * (1 - 0.05)));
}

TEST(LidarConventions, InfBeyondRangeNegInfBelowNanDropouts) {
  // Nothing in range: every beam is +inf, and none is valid.
  {
    World empty;
    AddWall(empty, {10, -1}, {10, 1});
    PhysicsWorld world(empty, kRobot);
    world.ResetRobot(kSensorAtOrigin);
    const Lidar2D lidar(Noiseless());
    Rng rng(1);
    const LaserScan scan = lidar.Scan(world, 0.0, rng);
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      EXPECT_EQ(scan.ranges_m[i], std::numeric_limits<float>::infinity());
      EXPECT_FALSE(scan.Valid(i));
    }
  }
  PhysicsWorld world(WallAt(0.3), kRobot);
  world.ResetRobot(kSensorAtOrigin);
  // A wall nearer than range_min_m reads -inf.
  {
    LidarParams p = Noiseless();
    p.range_min_m = 0.5;
    Rng rng(1);
    const LaserScan scan = Lidar2D(p).Scan(world, 0.0, rng);
    EXPECT_EQ(scan.ranges_m[0], -std::numeric_limits<float>::infinity());
    EXPECT_FALSE(scan.Valid(0));
  }
  // Every beam dropped: NaN.
  {
    LidarParams p = Noiseless();
    p.dropout_prob = 1.0;
    Rng rng(1);
    const LaserScan scan = Lidar2D(p).Scan(world, 0.0, rng);
    for (const float r : scan.ranges_m) EXPECT_TRUE(std::isnan(r));
  }
  // Noise that carries a return past range_max_m makes it +inf, never a finite range >= max.
  {
    PhysicsWorld far(WallAt(3.49), kRobot);
    far.ResetRobot(kSensorAtOrigin);
    LidarParams p = Noiseless();
    p.sigma_range_m = 0.05;
    const Lidar2D lidar(p);
    Rng rng(5);
    LaserScan scan;
    int beyond = 0, within = 0;
    for (int k = 0; k < 50; ++k) {
      lidar.Scan(far, 0.0, rng, &scan);
      const float r = scan.ranges_m[0];
      EXPECT_TRUE(r == std::numeric_limits<float>::infinity() || r < p.range_max_m);
      (std::isinf(r) ? beyond : within) += 1;
    }
    EXPECT_GT(beyond, 5);
    EXPECT_GT(within, 5);
  }
}

TEST(LidarParamsCheck, RejectsNonsense) {
  EXPECT_NO_THROW(CheckLidarParams(LidarParams{}, "robot.yaml"));
  const auto bad = [](auto mutate) {
    LidarParams p;
    mutate(p);
    return p;
  };
  const std::vector<std::pair<const char*, LidarParams>> cases = {
      {"beams", bad([](LidarParams& p) { p.beams = 0; })},
      {"fov_rad", bad([](LidarParams& p) { p.fov_rad = 7.0; })},
      {"range_min_m", bad([](LidarParams& p) { p.range_min_m = -0.1; })},
      {"range_max_m", bad([](LidarParams& p) { p.range_max_m = 0.1; })},
      {"range_max_m", bad([](LidarParams& p) { p.range_max_m = kInf; })},
      {"rate_hz", bad([](LidarParams& p) { p.rate_hz = 0.0; })},
      {"sigma_range_m", bad([](LidarParams& p) { p.sigma_range_m = -0.01; })},
      {"dropout_prob", bad([](LidarParams& p) { p.dropout_prob = 1.5; })},
      {"spurious_prob", bad([](LidarParams& p) { p.spurious_prob = -0.1; })},
      {"spurious_prob", bad([](LidarParams& p) {
         p.dropout_prob = 0.6;
         p.spurious_prob = 0.6;
       })},
  };
  for (const auto& [field, p] : cases) {
    try {
      CheckLidarParams(p, "robot.yaml");
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("robot.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find(field), std::string::npos) << what;
    }
  }
}

TEST(LidarLifecycle, UpdateScansAtTheRate) {
  PhysicsWorld world(WallAt(2.0), kRobot);
  world.ResetRobot(kSensorAtOrigin);
  Lidar2D lidar(Noiseless());
  Rng rng(1);
  std::vector<double> stamps;
  for (int s = 0; s < 200; ++s) {
    world.Step();
    if (lidar.Update(world, world.TimeS(), rng)) stamps.push_back(lidar.LastScan().stamp_s);
  }
  ASSERT_EQ(stamps.size(), 10u);  // 5 Hz over 2 s
  for (size_t k = 1; k < stamps.size(); ++k) EXPECT_NEAR(stamps[k] - stamps[k - 1], 0.2, 1e-9);
  EXPECT_EQ(lidar.LastScan().ranges_m.size(), 360u);
}

TEST(LidarLifecycle, MismatchedScanPlaneIsAProgrammingError) {
  PhysicsParams pp;
  pp.scan_plane_z_m = 0.5;
  PhysicsWorld world(WallAt(2.0), kRobot, pp);
  Rng rng(1);
  EXPECT_THROW(Lidar2D(Noiseless()).Scan(world, 0.0, rng), std::logic_error);
}

// A small scene with walls, furniture and a walking person, driven along a fixed command
// sequence; returns every scan's bytes.
std::vector<float> RunScene(uint64_t seed) {
  World w;
  AddWall(w, {-1, -2}, {4, -2});
  AddWall(w, {4, -2}, {4, 2});
  AddWall(w, {4, 2}, {-1, 2});
  AddWall(w, {-1, 2}, {-1, -2});
  AddObject(w, ObjectClass::kTable, {2.5, 1.0, 0.2});
  AddObject(w, ObjectClass::kChair, {2.5, -1.2, 1.0});
  const int person = AddObject(w, ObjectClass::kPerson, {1.0, -1.0, M_PI / 2});
  w.objects[person].waypoints = {{1.0, -1.5}, {1.0, 1.5}};
  w.objects[person].speed_mps = 0.8;
  PhysicsWorld world(w, kRobot);
  world.ResetRobot({0.0, 0.0, 0.0});
  Lidar2D lidar(LidarParamsFor(kRobot));
  Rng rng(seed);
  std::vector<float> bytes;
  for (int s = 0; s < 400; ++s) {
    world.SetRobotVelocity(0.2, s < 200 ? 0.4 : -0.6);
    world.Step();
    if (lidar.Update(world, world.TimeS(), rng)) {
      const auto& r = lidar.LastScan().ranges_m;
      bytes.insert(bytes.end(), r.begin(), r.end());
    }
  }
  const Pose2 p = world.RobotPose();
  bytes.push_back(static_cast<float>(p.x));
  bytes.push_back(static_cast<float>(p.y));
  bytes.push_back(static_cast<float>(p.yaw_rad));
  return bytes;
}

TEST(LidarDeterminism, IdenticalRunsGiveIdenticalBytes) {
  const std::vector<float> a = RunScene(42), b = RunScene(42), c = RunScene(43);
  ASSERT_EQ(a.size(), 20u * 360u + 3u);
  EXPECT_TRUE(SameBytes(a, b));
  EXPECT_FALSE(SameBytes(a, c));
}

TEST(PhysicsWorldGenerated, HotelCorridorIsFreeAndPeopleStayOnTheirLoops) {
  GeneratorParams gp;
  gp.template_name = "hotel";
  gp.rooms = 12;
  gp.people = 4;
  gp.seed = 5;
  const World w = GenerateWorld(gp);
  PhysicsWorld world(w, kRobot);
  ASSERT_EQ(world.PeopleCount(), 4u);
  // A free pose along some corridor's centre line.
  bool placed = false;
  for (const Room& room : w.rooms) {
    if (room.type != "corridor" || placed) continue;
    const Aabb b = PolygonBounds(room.polygon);
    const bool along_x = b.max.x - b.min.x > b.max.y - b.min.y;
    for (double s = 0.5; s < 20 && !placed; s += 0.25) {
      const Pose2 p = along_x ? Pose2{b.min.x + s, 0.5 * (b.min.y + b.max.y), 0.0}
                              : Pose2{0.5 * (b.min.x + b.max.x), b.min.y + s, M_PI / 2};
      if (world.PoseIsFree(p, 0.05)) {
        world.ResetRobot(p);
        placed = true;
      }
    }
  }
  ASSERT_TRUE(placed);
  const Lidar2D lidar(Noiseless());
  LaserScan scan;
  lidar.TrueScan(world, 0.0, &scan);
  int valid = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) valid += scan.Valid(i);
  EXPECT_GT(valid, 90);  // corridor walls on both sides
  for (int s = 0; s < 500; ++s) world.Step();
  for (size_t k = 0; k < world.PeopleCount(); ++k) {
    const WorldObject& o = w.objects[world.PersonObjectIndex(k)];
    ASSERT_EQ(o.waypoints.size(), 2u);
    const Pose2 p = world.PersonPose(k);
    EXPECT_LT(PointSegmentDistance(p.Position(), o.waypoints[0], o.waypoints[1]), 1e-3);
  }
}

// The scan's bucketed cast (ScanFan) against one PhysicsWorld::CastScanRay per beam, bit for
// bit, from random poses in a generated hotel with walking people: anywhere in the building
// (inside walls and furniture too), in corridors, and next to people, so that some of them are
// in the Box2D step and some not. Three beam layouts: the LDS-01's, a 270-degree fan starting
// behind the sensor's left (its bearing intervals wrap past the first beam differently), and a
// sparse 10 m one that sees people far out of the step.
TEST(LidarScanFan, EqualsOneRayCastPerBeamInAHotelWithPeople) {
  GeneratorParams gp;
  gp.template_name = "hotel";
  gp.rooms = 24;
  gp.people = 8;
  gp.seed = 11;
  const World w = GenerateWorld(gp);
  PhysicsWorld world(w, kRobot);
  for (int s = 0; s < 150; ++s) world.Step();  // the people under way, mid-leg and turning
  std::vector<LidarParams> layouts(3, Noiseless());
  layouts[1].beams = 1081;
  layouts[1].angle_min_rad = -0.75 * M_PI;
  layouts[1].fov_rad = 1.5 * M_PI;
  layouts[2].beams = 97;
  layouts[2].angle_min_rad = 2.0;
  layouts[2].range_max_m = 10.0;
  const Aabb bounds = WorldBounds(w);
  Rng rng(2024);
  std::vector<RayHit> hits;
  long beams = 0, mismatches = 0, person_hits = 0, in_step_person_hits = 0, wall_hits = 0;
  for (int k = 0; k < 240; ++k) {
    Pose2 pose{rng.Uniform(bounds.min.x, bounds.max.x), rng.Uniform(bounds.min.y, bounds.max.y),
               rng.Uniform(-M_PI, M_PI)};
    if (k % 3 == 1) {
      // Next to a person, then a few steps so that it joins the Box2D step.
      const size_t i = rng.UniformInt(world.PeopleCount());
      const Pose2 p = world.PersonPose(i);
      const double a = rng.Uniform(-M_PI, M_PI);
      pose = {p.x + 0.7 * std::cos(a), p.y + 0.7 * std::sin(a), a + M_PI};
    }
    world.ResetRobot(pose);
    if (k % 3 != 0) {
      for (int s = 0; s < 3; ++s) world.Step();
    }
    const Lidar2D lidar(layouts[static_cast<size_t>(k) % layouts.size()]);
    lidar.TrueHits(world, &hits);
    ASSERT_EQ(hits.size(), static_cast<size_t>(lidar.params().beams));
    for (size_t i = 0; i < hits.size(); ++i) {
      const RayHit ref = lidar.TrueHit(world, i);
      ++beams;
      const bool same = std::memcmp(&ref.range_m, &hits[i].range_m, sizeof(double)) == 0 &&
                        ref.kind == hits[i].kind && ref.index == hits[i].index;
      if (!same) {
        ++mismatches;
        ADD_FAILURE() << "pose " << k << " beam " << i << ": ray " << ref.range_m << " kind "
                      << static_cast<int>(ref.kind) << " index " << ref.index << ", fan "
                      << hits[i].range_m << " kind " << static_cast<int>(hits[i].kind) << " index "
                      << hits[i].index;
        if (mismatches > 10) return;
      }
      wall_hits += ref.kind == SurfaceKind::kWall;
      for (size_t p = 0; p < world.PeopleCount(); ++p) {
        if (ref.kind != SurfaceKind::kObject || ref.index != world.PersonObjectIndex(p)) continue;
        ++person_hits;
        in_step_person_hits += world.PersonInStep(p);
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(beams, 100000);
  EXPECT_GT(wall_hits, beams / 4);
  // Both kinds of people were seen: in the step (a body) and out of it (a path pose).
  EXPECT_GT(in_step_person_hits, 100);
  EXPECT_GT(person_hits - in_step_person_hits, 100);
}

TEST(PhysicsPeople, OnlyPeopleNearTheRobotAreInTheStepAndTheyPushIt) {
  World w = WallAt(6.0);
  // A person walking along y = 0.27 past the robot standing at the origin: its right leg
  // (0.1 m off its path, 0.06 m radius) sweeps 4.3 cm into the robot's footprint (half width
  // 0.153 m). Another stands far off.
  const int walker = AddObject(w, ObjectClass::kPerson, {-4.0, 0.27, 0.0});
  w.objects[walker].waypoints = {{4.0, 0.27}, {-4.0, 0.27}};
  w.objects[walker].speed_mps = 1.4;
  const int stander = AddObject(w, ObjectClass::kPerson, {0.0, 3.0, 0.0});
  PhysicsParams pp;
  pp.person_yield_gap_m = 0.0;  // people that do not yield (by default they do, below)
  PhysicsWorld world(w, kRobot, pp);
  world.ResetRobot({0.0, 0.0, 0.0});
  ASSERT_EQ(world.PeopleCount(), 2u);
  ASSERT_EQ(world.PersonObjectIndex(1), stander);
  bool joined = false, touched = false;
  for (int s = 0; s < 500; ++s) {  // 5 s: the walker ends up 3 m past
    world.Step();
    const Pose2 p = world.PersonPose(0);
    // Out of the step while far off, in it well before its legs reach the robot.
    if (p.x < -2.0) {
      EXPECT_FALSE(world.PersonInStep(0)) << "step " << s;
    }
    if (std::abs(p.x) < 0.6) {
      EXPECT_TRUE(world.PersonInStep(0)) << "step " << s;
    }
    joined = joined || world.PersonInStep(0);
    touched = touched || world.RobotInContact();
    EXPECT_FALSE(world.PersonInStep(1)) << "step " << s;
  }
  EXPECT_TRUE(joined);
  EXPECT_TRUE(touched);
  // The kinematic leg shoved the robot aside (a robot commanded to stand has no say).
  EXPECT_LT(world.RobotPose().y, -0.02);
  EXPECT_GT(world.PersonPose(0).x, 2.9);
  EXPECT_FALSE(world.PersonInStep(0));
  // A person out of the step still blocks a pose and is still seen where it stands: its legs
  // at (0, 3 -+ 0.1), the sensor 0.064 m behind a robot facing +y at (0, 1.5).
  EXPECT_FALSE(world.PoseIsFree({-kRobot.footprint_offset_x_m, 3.0, 0.0}));
  world.ResetRobot({0.0, 1.5, M_PI / 2});
  const Lidar2D lidar(Noiseless());
  const RayHit hit = lidar.TrueHit(world, 0);
  EXPECT_EQ(hit.kind, SurfaceKind::kObject);
  EXPECT_EQ(hit.index, stander);
  EXPECT_NEAR(hit.range_m, 2.9 - 0.06 - (1.5 - 0.064), 1e-4);
}

// People yield: a person walking straight at a robot standing in its way stops short of it
// (the gap between their bounding circles at least person_yield_gap_m less one step's walk),
// the robot is not touched, and the person walks on once the robot has moved away.
TEST(PhysicsPeople, APersonStopsForTheRobotAheadAndWalksOnWhenItMoves) {
  World w = WallAt(6.0);
  const int walker = AddObject(w, ObjectClass::kPerson, {-4.0, 0.0, 0.0});
  w.objects[walker].waypoints = {{4.0, 0.0}, {-4.0, 0.0}};
  w.objects[walker].speed_mps = 1.4;
  const PhysicsParams pp;
  ASSERT_GT(pp.person_yield_gap_m, 0.0);
  PhysicsWorld world(w, kRobot, pp);
  world.ResetRobot({0.0, 0.0, 0.0});
  for (int s = 0; s < 400; ++s) {  // 4 s: at 1.4 m/s it would have passed the robot
    world.Step();
    EXPECT_FALSE(world.RobotInContact()) << "step " << s;
  }
  const Pose2 stopped = world.PersonPose(0);
  EXPECT_LT(stopped.x, -0.5);
  EXPECT_GT(stopped.x, -1.2);  // it walked up to the robot, then stood
  const Pose2 robot = world.RobotPose();
  EXPECT_NEAR(robot.x, 0.0, 1e-6);
  EXPECT_NEAR(robot.y, 0.0, 1e-6);
  // Standing: another second changes nothing.
  for (int s = 0; s < 100; ++s) world.Step();
  EXPECT_NEAR(world.PersonPose(0).x, stopped.x, 1e-9);
  // The robot leaves the path: the walk resumes and reaches the far waypoint.
  world.ResetRobot({0.0, 2.5, 0.0});
  for (int s = 0; s < 400; ++s) world.Step();
  EXPECT_GT(world.PersonPose(0).x, 3.0);
}

// A robot that stays in the way does not stop a walk for ever: after person_max_wait_s the
// person walks on (and, a kinematic body, pushes the robot aside).
TEST(PhysicsPeople, AWaitingPersonWalksOnAfterTheMaximumWait) {
  World w = WallAt(6.0);
  const int walker = AddObject(w, ObjectClass::kPerson, {-4.0, 0.27, 0.0});
  w.objects[walker].waypoints = {{4.0, 0.27}, {-4.0, 0.27}};
  w.objects[walker].speed_mps = 1.4;
  PhysicsParams pp;
  pp.person_max_wait_s = 1.0;
  PhysicsWorld world(w, kRobot, pp);
  world.ResetRobot({0.0, 0.0, 0.0});
  for (int s = 0; s < 500; ++s) world.Step();  // 2.5 s of walking, 1 s of waiting, then on
  EXPECT_GT(world.PersonPose(0).x, 1.0);
}

}  // namespace
}  // namespace semloc
