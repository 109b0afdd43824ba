// The EGL context, the camera renderer (Eq. 3-4 geometry, ids, people), the D435 depth noise,
// the Mask R-CNN-like segmentation model and the camera's parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "render/camera_renderer.h"
#include "render/egl_context.h"
#include "robot/rgbd_frame.h"
#include "robot/robot_description.h"
#include "sim/physics_world.h"
#include "sim/rgbd_camera.h"
#include "sim/scenario.h"
#include "sim/segmentation_model.h"
#include "worlds/furniture.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/random.h"
#include "worlds/world.h"
#include "worlds/yaml_reader.h"

namespace semloc {
namespace {

void AddWall(World& w, Vec2 a, Vec2 b, double height_m = 2.5) {
  Wall wall;
  wall.id = static_cast<int>(w.walls.size());
  wall.a = a;
  wall.b = b;
  wall.thickness_m = 0.1;
  wall.height_m = height_m;
  w.walls.push_back(wall);
}

// A long wall whose near face is the plane x = face_x_m, facing a camera at the origin, and a
// room in front of it (the floor covers the world's bounds).
World WallAt(double face_x_m) {
  World w;
  AddWall(w, {face_x_m + 0.05, -30.0}, {face_x_m + 0.05, 30.0});
  Room room;
  room.type = "lounge";
  room.polygon = {{-2.0, -30.0}, {face_x_m, -30.0}, {face_x_m, 30.0}, {-2.0, 30.0}};
  w.rooms.push_back(room);
  return w;
}

int AddBox(World& w, ObjectClass cls, const Pose2& pose, double sx, double sy, double z0,
           double z1) {
  WorldObject o;
  o.id = static_cast<int>(w.objects.size());
  o.cls = cls;
  o.pose = pose;
  o.color = ObjectClassColor(cls);
  Part p;
  p.shape = PartShape::kBox;
  p.size_x_m = sx;
  p.size_y_m = sy;
  p.z_min_m = z0;
  p.z_max_m = z1;
  o.parts.push_back(p);
  w.objects.push_back(o);
  return o.id;
}

int AddCylinder(World& w, ObjectClass cls, const Pose2& pose, double r, double z0, double z1) {
  const int id = AddBox(w, cls, pose, 0, 0, z0, z1);
  Part& p = w.objects.back().parts.back();
  p.shape = PartShape::kCylinder;
  p.radius_m = r;
  return id;
}

size_t Pixel(const CameraIntrinsics& k, int u, int v) {
  return static_cast<size_t>(v) * k.width + u;
}

// A camera with the optical centre at the robot's base (mount at the origin).
RgbdCameraParams CentredCamera(const CameraIntrinsics& k, double height_m = 0.3) {
  RgbdCameraParams p;
  p.intrinsics = k;
  p.mount = {0, 0, 0};
  p.height_m = height_m;
  return p;
}

RgbdCameraParams Exact(RgbdCameraParams p) {
  p.depth_noise = false;
  p.segmentation.enabled = false;
  return p;
}

// ---------------------------------------------------------------------------------------------
// EGL

TEST(EglContext, CreatesAnOffscreenOpenGlEsContext) {
  // No GPU and no display here (nor in CI): this must work through llvmpipe. A failure here is
  // a broken installation (scripts/install-deps.sh), not a reason to skip.
  const EglContext ctx;
  EXPECT_FALSE(ctx.PlatformName().empty());
  EXPECT_NE(ctx.GlVersion().find("OpenGL ES 3"), std::string::npos) << ctx.GlVersion();
  EXPECT_FALSE(ctx.GlRenderer().empty());
  ASSERT_FALSE(ctx.Attempts().empty());
  // The last attempt is the one that worked and names the renderer.
  EXPECT_NE(ctx.Attempts().back().find(ctx.GlRenderer()), std::string::npos);
}

TEST(EglContext, SurfacelessIsTriedFirst) {
  const EglContextOptions defaults;
  ASSERT_EQ(defaults.platforms.size(), 3u);
  EXPECT_EQ(defaults.platforms[0], EglPlatform::kSurfacelessMesa);
  EXPECT_EQ(defaults.platforms[1], EglPlatform::kDevice);
  EXPECT_EQ(defaults.platforms[2], EglPlatform::kDefaultDisplay);
  // Mesa (here and in CI) offers the surfaceless platform, so the first attempt works.
  const EglContext ctx;
  std::string attempts;
  for (const std::string& a : ctx.Attempts()) attempts += "\n  " + a;
  EXPECT_EQ(ctx.platform(), EglPlatform::kSurfacelessMesa) << attempts;
  EXPECT_EQ(ctx.PlatformName(), "surfaceless");
  EXPECT_EQ(EglPlatformName(EglPlatform::kDevice), "device");
  EXPECT_EQ(EglPlatformName(EglPlatform::kDefaultDisplay), "default");
}

TEST(EglContext, NamesEveryPlatformItTriedWhenNoneWorks) {
  try {
    const EglContext ctx(EglContextOptions{.platforms = {}});
    FAIL() << "a context without any platform";
  } catch (const EglError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing"), std::string::npos) << e.what();
  }
  // A pinned platform either works or says why not, by name.
  for (const EglPlatform p : {EglPlatform::kDevice, EglPlatform::kDefaultDisplay}) {
    try {
      const EglContext ctx(EglContextOptions{.platforms = {p}});
      EXPECT_EQ(ctx.platform(), p);
    } catch (const EglError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(p == EglPlatform::kDevice ? "device" : "default display"),
                std::string::npos)
          << what;
    }
  }
}

TEST(EglContext, TwoContextsRenderInTurn) {
  const World w = WallAt(2.0);
  const CameraIntrinsics k = D435Intrinsics(64, 48);
  CameraRenderer a(w, k), b(w, k);
  a.Render({0, 0, 0}, 0.3);
  b.Render({0, 0, 0}, 0.3);
  a.Render({0, 0, 0}, 0.3);
  EXPECT_EQ(a.rgb(), b.rgb());
  EXPECT_EQ(a.depth_m(), b.depth_m());
}

// ---------------------------------------------------------------------------------------------
// Renderer geometry

TEST(CameraRenderer, WallPlaneDepthIsItsDistanceAndBackProjectsOntoIt) {
  const double d = 2.0, h = 0.3;
  const World w = WallAt(d);
  const CameraIntrinsics k = D435Intrinsics(640, 480);
  CameraRenderer r(w, k);
  r.Render({0, 0, 0}, h);
  // The wall meets the floor at Y = h, v = cy + fy h / d; above it every pixel sees the wall.
  const int last_wall_row = static_cast<int>(std::floor(k.cy + k.fy * h / d)) - 1;
  ASSERT_GT(last_wall_row, 300);
  int wall_pixels = 0;
  for (int v = 0; v <= last_wall_row; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const size_t i = Pixel(k, u, v);
      ASSERT_NEAR(r.depth_m()[i], d, 1e-4) << u << "," << v;
      ASSERT_EQ(r.instance_ids()[i], 0u);
      // Eq. 4, then the camera frame (x right, y down, z forward; the camera looks along +x
      // of the world from height h): the point lies on the wall's face, below its top.
      const double Z = r.depth_m()[i];
      const double X = (u - k.cx) * Z / k.fx, Y = (v - k.cy) * Z / k.fy;
      const double world_x = Z, world_y = -X, world_z = h - Y;
      ASSERT_NEAR(world_x, d, 1e-4);
      ASSERT_LT(std::abs(world_y), 30.0);
      ASSERT_GE(world_z, -1e-3);
      ASSERT_LE(world_z, 2.5 + 1e-3);
      ++wall_pixels;
    }
  }
  EXPECT_EQ(wall_pixels, (last_wall_row + 1) * k.width);
  // Below the wall the floor: back-projected points lie on z = 0, nearer than the wall.
  for (int v = last_wall_row + 4; v < k.height; v += 7) {
    for (int u = 0; u < k.width; u += 13) {
      const double Z = r.depth_m()[Pixel(k, u, v)];
      ASSERT_GT(Z, 0);
      ASSERT_LT(Z, d);
      EXPECT_NEAR(h - (v - k.cy) * Z / k.fy, 0.0, 1e-3);
    }
  }
}

TEST(CameraRenderer, BoxCoversThePredictedPixelRectangleWithItsId) {
  World w = WallAt(6.0);
  // Object 0: a box 0.4 (deep) x 0.6 (wide) x 1.0 (high) m; its front face is x = 2.8,
  // y in [-0.1, 0.5], z in [0, 1]. Object 1: a cylinder off to the right.
  AddBox(w, ObjectClass::kCabinet, {3.0, 0.2, 0.0}, 0.4, 0.6, 0.0, 1.0);
  AddCylinder(w, ObjectClass::kPlant, {2.5, -0.8, 0.0}, 0.15, 0.0, 1.5);
  const CameraIntrinsics k = D435Intrinsics(640, 480);
  CameraRenderer r(w, k);
  const double h = 0.3, z_face = 2.8;
  r.Render({0, 0, 0}, h);
  // Eq. 3: u = fx X / Z + cx with X = -y, v = fy Y / Z + cy with Y = h - z.
  const double u_lo = k.fx * -0.5 / z_face + k.cx, u_hi = k.fx * 0.1 / z_face + k.cx;
  const double v_lo = k.fy * (h - 1.0) / z_face + k.cy, v_hi = k.fy * h / z_face + k.cy;
  int inside = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const size_t i = Pixel(k, u, v);
      const bool strictly_in = u > u_lo + 1 && u < u_hi - 1 && v > v_lo + 1 && v < v_hi - 1;
      const bool clearly_out = u < u_lo - 1 || u > u_hi + 1 || v < v_lo - 1 || v > v_hi + 1;
      if (r.instance_ids()[i] == 1) ++inside;
      if (strictly_in) {
        ASSERT_EQ(r.instance_ids()[i], 1u) << u << "," << v;
        ASSERT_NEAR(r.depth_m()[i], z_face, 1e-4);
      }
      if (clearly_out) {
        ASSERT_NE(r.instance_ids()[i], 1u) << u << "," << v;
      }
    }
  }
  // Pixel centres inside the rectangle: u in [211, 341], v in [87, 305].
  const double expected =
      (std::floor(u_hi) - std::ceil(u_lo) + 1) * (std::floor(v_hi) - std::ceil(v_lo) + 1);
  EXPECT_NEAR(inside, expected, 0.01 * expected);
  // The cylinder, centred at X = 0.8 m, is object 1 (id 2) at about 2.35 m.
  const int u_cyl = static_cast<int>(std::lround(k.fx * 0.8 / 2.35 + k.cx));
  const size_t i = Pixel(k, u_cyl, static_cast<int>(k.cy));
  EXPECT_EQ(r.instance_ids()[i], 2u);
  EXPECT_NEAR(r.depth_m()[i], 2.35, 0.02);
  EXPECT_GT(r.stats().triangles_drawn, 0);
}

TEST(CameraRenderer, IdToClassTable) {
  World w = WallAt(6.0);
  AddBox(w, ObjectClass::kCabinet, {3.0, 0.2, 0.0}, 0.4, 0.6, 0.0, 1.0);
  AddCylinder(w, ObjectClass::kPlant, {2.5, -0.8, 0.0}, 0.15, 0.0, 1.5);
  EXPECT_FALSE(InstanceClass(w, 0).has_value());  // walls, floor, ceiling
  EXPECT_EQ(InstanceClass(w, 1), ObjectClass::kCabinet);
  EXPECT_EQ(InstanceClass(w, 2), ObjectClass::kPlant);
  EXPECT_FALSE(InstanceClass(w, 3).has_value());

  // A generated building: every id seen belongs to an object of the world, and the perfect
  // segmentation's detections carry exactly those classes.
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 4;
  const World paper = GenerateWorld(gp);
  const RobotDescription robot;
  const PhysicsWorld physics(paper, robot);
  Rng pose_rng(9);
  RgbdCamera cam(paper, Exact(RgbdCameraParamsFor(robot)));
  RgbdFrame f;
  Rng rng(1);
  int frames_with_objects = 0;
  for (int n = 0; n < 12; ++n) {
    cam.CaptureAt(DrawFreePose(paper, physics, pose_rng), 0.0, rng, &f);
    std::set<uint32_t> seen(cam.TruthInstanceIds().begin(), cam.TruthInstanceIds().end());
    seen.erase(0);
    frames_with_objects += !seen.empty();
    for (const uint32_t id : seen) ASSERT_TRUE(InstanceClass(paper, id).has_value()) << id;
    for (const Detection& d : f.detections) {
      ASSERT_GE(d.truth_object_index, 0);
      EXPECT_EQ(d.cls, *InstanceClass(paper, static_cast<uint32_t>(d.truth_object_index + 1)));
      EXPECT_EQ(d.confidence, 1.0f);
      // The mask is exactly the truth's.
      int truth_pixels = 0;
      for (size_t i = 0; i < f.instance_ids.size(); ++i) {
        const bool in_mask = f.instance_ids[i] == d.instance_id;
        const bool in_truth =
            cam.TruthInstanceIds()[i] == static_cast<uint32_t>(d.truth_object_index + 1);
        ASSERT_EQ(in_mask, in_truth);
        truth_pixels += in_truth;
      }
      EXPECT_EQ(d.pixel_count, truth_pixels);
    }
  }
  EXPECT_GT(frames_with_objects, 3);
}

TEST(CameraRenderer, RejectsImpossibleIntrinsics) {
  const World w = WallAt(2.0);
  CameraIntrinsics k = D435Intrinsics(64, 48);
  k.fx = 0;
  EXPECT_THROW((CameraRenderer(w, k)), std::invalid_argument);
  k = D435Intrinsics(64, 48);
  CameraRenderParams p;
  p.far_m = p.near_m;
  EXPECT_THROW((CameraRenderer(w, k, p)), std::invalid_argument);
  const World no_dynamic = WallAt(2.0);
  CameraRenderer r(no_dynamic, k);
  EXPECT_THROW(r.SetDynamicPose(0, {}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// People

TEST(CameraPeople, RenderedWhereThePhysicsPutsThem) {
  World w;
  AddWall(w, {0, 0}, {10, 0});
  AddWall(w, {10, 0}, {10, 10});
  AddWall(w, {10, 10}, {0, 10});
  AddWall(w, {0, 10}, {0, 0});
  Room room;
  room.type = "lounge";
  room.polygon = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  w.rooms.push_back(room);
  WorldObject person = MakeFurniture(ObjectClass::kPerson, {2, 2, 0});
  person.room_id = 0;
  person.waypoints = {{2, 2}, {8, 2}, {8, 8}, {2, 8}};
  person.speed_mps = 1.0;
  w.objects.push_back(person);

  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  for (int i = 0; i < 300; ++i) physics.Step();  // 3 s: about 3 m along the first leg
  ASSERT_EQ(physics.PeopleCount(), 1u);
  const Pose2 p = physics.PersonPose(0);
  ASSERT_GT((p.Position() - Vec2{2, 2}).Norm(), 2.0);

  const RgbdCameraParams params = Exact(RgbdCameraParamsFor(robot));
  const Vec2 robot_xy{5, 5.5};
  const Pose2 robot_pose{robot_xy.x, robot_xy.y, std::atan2(p.y - robot_xy.y, p.x - robot_xy.x)};
  physics.ResetRobot(robot_pose);
  RgbdCamera cam(w, params);
  RgbdFrame f;
  Rng rng(3);
  cam.Capture(physics, physics.TimeS(), rng, &f);

  // Back-project the person's pixels (Eq. 4) into the world (Eq. 5 with the mount).
  const Pose2 c = robot_pose.Compose(params.mount);
  const CameraIntrinsics& k = params.intrinsics;
  Vec2 sum;
  int n = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const size_t i = Pixel(k, u, v);
      if (cam.TruthInstanceIds()[i] != 1) continue;
      const double Z = cam.TrueDepthM()[i], X = (u - k.cx) * Z / k.fx;
      sum = sum + Vec2{c.x + Z * std::cos(c.yaw_rad) + X * std::sin(c.yaw_rad),
                       c.y + Z * std::sin(c.yaw_rad) - X * std::cos(c.yaw_rad)};
      ++n;
    }
  }
  ASSERT_GT(n, 500);
  const Vec2 mean = sum * (1.0 / n);
  // The visible surface is the near side of legs and torso, within 0.25 m of the centre.
  EXPECT_LT((mean - p.Position()).Norm(), 0.3) << mean.x << "," << mean.y;
  ASSERT_EQ(f.detections.size(), 1u);
  EXPECT_EQ(f.detections[0].cls, ObjectClass::kPerson);
  EXPECT_EQ(f.detections[0].truth_object_index, 0);
}

// ---------------------------------------------------------------------------------------------
// The sensor: depth, noise, range, rate, determinism

TEST(CameraDepth, ExactDepthIsMillimetresOfTheTruth) {
  const World w = WallAt(2.0);
  RgbdCamera cam(w, Exact(CentredCamera(D435Intrinsics(320, 240))));
  RgbdFrame f;
  Rng rng(1);
  cam.CaptureAt({0, 0, 0}, 0.5, rng, &f);
  const CameraIntrinsics& k = f.intrinsics;
  EXPECT_EQ(f.stamp_s, 0.5);
  ASSERT_EQ(f.depth_mm.size(), static_cast<size_t>(k.width * k.height));
  ASSERT_EQ(f.rgb.size(), static_cast<size_t>(k.width * k.height * 3));
  ASSERT_EQ(f.instance_ids.size(), static_cast<size_t>(k.width * k.height));
  const int last_wall_row = static_cast<int>(std::floor(k.cy + k.fy * 0.3 / 2.0)) - 1;
  for (int v = 0; v <= last_wall_row; ++v) {
    for (int u = 0; u < k.width; ++u) ASSERT_EQ(f.depth_mm[Pixel(k, u, v)], 2000) << u << "," << v;
  }
  // Eq. 4 on the frame itself: Z = d / 1000.
  const int u = 40, v = 20;
  const double Z = f.depth_mm[Pixel(k, u, v)] / 1000.0;
  EXPECT_NEAR((u - k.cx) * Z / k.fx, -(k.cx - u) * 2.0 / k.fx, 1e-9);
}

TEST(CameraDepth, NoiseSigmaGrowsWithTheSquareOfRange) {
  for (const double d : {1.0, 2.0, 3.0}) {
    const World w = WallAt(d);
    RgbdCameraParams p = CentredCamera(D435Intrinsics(320, 240));
    p.segmentation.enabled = false;
    RgbdCamera cam(w, p);
    RgbdFrame f;
    Rng rng(11);
    const CameraIntrinsics& k = p.intrinsics;
    const int last_wall_row = static_cast<int>(std::floor(k.cy + k.fy * 0.3 / d)) - 8;
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int frame = 0; frame < 3; ++frame) {
      cam.CaptureAt({0, 0, 0}, frame, rng, &f);
      for (int v = 0; v <= last_wall_row; ++v) {
        for (int u = 0; u < k.width; ++u) {
          const uint16_t mm = f.depth_mm[Pixel(k, u, v)];
          ASSERT_GT(mm, 0);
          const double e = mm / 1000.0 - d;
          sum += e;
          sum2 += e * e;
          ++n;
        }
      }
    }
    const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
    const double expected = p.depth_noise_k_per_m * d * d;  // 1, 4, 9 cm
    // n > 100 000: the sample sigma is within 1 % of the truth; the mean within 5 sigma / sqrt n.
    EXPECT_NEAR(sigma, expected, 0.02 * expected) << "at " << d << " m";
    EXPECT_NEAR(mean, 0.0, 5 * expected / std::sqrt(n) + 0.0005) << "at " << d << " m";
  }
}

TEST(CameraDepth, OutsideTheRangeIsZero) {
  for (const double d : {0.2, 5.0}) {
    const World w = WallAt(d);
    RgbdCameraParams p = CentredCamera(D435Intrinsics(160, 120), 1.2);
    p.segmentation.enabled = false;
    RgbdCamera cam(w, p);
    RgbdFrame f;
    Rng rng(2);
    cam.CaptureAt({0, 0, 0}, 0, rng, &f);
    // The centre row sees the wall (at either range), and reports no depth.
    const CameraIntrinsics& k = p.intrinsics;
    for (int u = 0; u < k.width; ++u) {
      ASSERT_NEAR(cam.TrueDepthM()[Pixel(k, u, 60)], d, 1e-4);
      ASSERT_EQ(f.depth_mm[Pixel(k, u, 60)], 0) << "wall at " << d << " m";
    }
  }
}

TEST(CameraRate, UpdateTakesFramesAtTheRate) {
  const World w = WallAt(2.0);
  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  physics.ResetRobot({0, 0, 0});
  RgbdCameraParams p = RgbdCameraParamsFor(robot);
  p.intrinsics = D435Intrinsics(64, 48);
  RgbdCamera cam(w, p);
  EXPECT_NEAR(cam.PeriodS(), 1.0 / 15.0, 1e-12);
  Rng rng(1);
  int frames = 0;
  double last_stamp = -1;
  for (int i = 0; i < 200; ++i) {  // 2 s
    if (cam.Update(physics, physics.TimeS(), rng)) {
      ++frames;
      EXPECT_GT(cam.LastFrame().stamp_s, last_stamp);
      last_stamp = cam.LastFrame().stamp_s;
    }
    physics.Step();
  }
  EXPECT_EQ(frames, 30);  // 15 Hz for 2 s
}

TEST(CameraDeterminism, SameWorldPoseAndSeedSameBytes) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.people = 3;
  gp.seed = 2;
  const World w = GenerateWorld(gp);
  const RobotDescription robot;
  const PhysicsWorld physics(w, robot);
  Rng pose_rng(5);
  std::vector<Pose2> poses;
  for (int i = 0; i < 4; ++i) poses.push_back(DrawFreePose(w, physics, pose_rng));
  RgbdCameraParams p = RgbdCameraParamsFor(robot);
  p.intrinsics = D435Intrinsics(320, 240);
  p.segmentation.false_positive_rate = 1.0;  // exercise every draw
  auto run = [&](uint64_t seed) {
    RgbdCamera cam(w, p);
    Rng rng(seed);
    std::vector<RgbdFrame> frames(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) cam.CaptureAt(poses[i], 0.1 * i, rng, &frames[i]);
    return frames;
  };
  const auto a = run(7), b = run(7), c = run(8);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].rgb, b[i].rgb);
    EXPECT_EQ(a[i].depth_mm, b[i].depth_mm);
    EXPECT_EQ(a[i].instance_ids, b[i].instance_ids);
    ASSERT_EQ(a[i].detections.size(), b[i].detections.size());
    for (size_t j = 0; j < a[i].detections.size(); ++j) {
      EXPECT_EQ(a[i].detections[j].instance_id, b[i].detections[j].instance_id);
      EXPECT_EQ(a[i].detections[j].cls, b[i].detections[j].cls);
      EXPECT_EQ(a[i].detections[j].confidence, b[i].detections[j].confidence);
      EXPECT_EQ(a[i].detections[j].pixel_count, b[i].detections[j].pixel_count);
      EXPECT_EQ(a[i].detections[j].truth_object_index, b[i].detections[j].truth_object_index);
    }
    EXPECT_EQ(a[i].rgb, c[i].rgb);  // the rendering draws nothing
  }
  bool any_difference = false;
  for (size_t i = 0; i < a.size(); ++i) any_difference |= a[i].depth_mm != c[i].depth_mm;
  EXPECT_TRUE(any_difference);
}

// ---------------------------------------------------------------------------------------------
// Segmentation model on synthetic truth images: thousands of frames in milliseconds.

struct Rect {
  int u0, v0, w, h;
  float depth_m;
};

struct SyntheticScene {
  int width = 320, height = 240;
  std::vector<uint32_t> ids;
  std::vector<float> depth;
  SyntheticScene() : ids(320 * 240, 0), depth(320 * 240, 5.0f) {}
  // Instance id = index + 1; later rectangles are drawn over earlier ones.
  void Add(const Rect& r, uint32_t id) {
    for (int v = r.v0; v < r.v0 + r.h; ++v) {
      for (int u = r.u0; u < r.u0 + r.w; ++u) {
        ids[static_cast<size_t>(v) * width + u] = id;
        depth[static_cast<size_t>(v) * width + u] = r.depth_m;
      }
    }
  }
};

// Twelve 40 x 30 px instances at 2 m, apart from each other and from the image border.
SyntheticScene Grid(std::vector<Rect>* rects = nullptr) {
  SyntheticScene s;
  uint32_t id = 1;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      const Rect r{20 + col * 75, 20 + row * 75, 40, 30, 2.0f};
      s.Add(r, id++);
      if (rects) rects->push_back(r);
    }
  }
  return s;
}

SegmentationParams OnlyEffect() {
  SegmentationParams p;
  p.missed_detections = false;
  p.class_confusion = false;
  p.boundary_noise = false;
  p.false_positives = false;
  p.confidence_noise = 0;
  return p;
}

// |observed - expected| within 4.5 standard deviations of a binomial count.
void ExpectBinomial(int observed, int trials, double p, const std::string& what) {
  const double mean = trials * p, sd = std::sqrt(trials * p * (1 - p));
  EXPECT_NEAR(observed, mean, 4.5 * sd + 1) << what << ": " << observed << " of " << trials;
}

TEST(CameraSegmentation, MissedDetectionsAtTheConfiguredRate) {
  SegmentationParams p = OnlyEffect();
  p.missed_detections = true;
  p.detection_prob_max = 0.8;
  p.half_detection_area_fraction = 0;
  p.far_miss_prob = 0;
  p.occlusion_miss_prob = 0;
  SegmentationModel model(p, std::vector<ObjectClass>(12, ObjectClass::kChair));
  const SyntheticScene s = Grid();
  Rng rng(21);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  int detected = 0, trials = 0;
  for (int f = 0; f < 300; ++f) {
    model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
    ASSERT_EQ(model.LastInstances().size(), 12u);
    detected += static_cast<int>(dets.size());
    trials += 12;
  }
  ExpectBinomial(detected, trials, 0.8, "detections");
}

TEST(CameraSegmentation, SmallFarAndOccludedInstancesAreMissedMoreOften) {
  SegmentationParams p = OnlyEffect();
  p.missed_detections = true;  // the default probability model
  SyntheticScene s;
  s.Add({10, 10, 100, 100, 1.5f}, 1);  // large and near
  s.Add({150, 20, 12, 10, 1.5f}, 2);   // small
  s.Add({200, 100, 80, 80, 5.5f}, 3);  // far
  s.Add({40, 150, 80, 60, 2.5f}, 4);   // half hidden behind 5
  s.Add({80, 140, 60, 80, 1.0f}, 5);
  SegmentationModel model(p, std::vector<ObjectClass>(5, ObjectClass::kSofa));
  Rng rng(5);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
  const auto inst = model.LastInstances();
  ASSERT_EQ(inst.size(), 5u);
  const int n = s.width * s.height;
  std::vector<double> pd(5);
  for (size_t i = 0; i < 5; ++i) pd[i] = model.DetectionProbability(inst[i], n);
  EXPECT_EQ(inst[0].occlusion, 0.0);
  EXPECT_GT(inst[3].occlusion, 0.2);  // its boundary against 5 is occluded
  EXPECT_GT(pd[0], 0.9);
  EXPECT_LT(pd[1], 0.5 * pd[0]);
  EXPECT_LT(pd[2], 0.85 * pd[0]);
  EXPECT_LT(pd[3], 0.9 * pd[0]);
  // The observed rates follow the model.
  std::vector<int> hits(5, 0);
  const int frames = 2000;
  for (int f = 0; f < frames; ++f) {
    model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
    for (const Detection& d : dets) ++hits[static_cast<size_t>(d.truth_object_index)];
  }
  for (size_t i = 0; i < 5; ++i) {
    ExpectBinomial(hits[i], frames, pd[i], "instance " + std::to_string(i + 1));
  }
}

TEST(CameraSegmentation, ClassConfusionBetweenLookAlikesOnly) {
  SegmentationParams p = OnlyEffect();
  p.class_confusion = true;
  p.confusion_prob = 0.2;
  std::vector<ObjectClass> classes(12, ObjectClass::kChair);
  for (size_t i = 6; i < 12; ++i) classes[i] = ObjectClass::kPlant;  // no look-alike
  SegmentationModel model(p, classes);
  EXPECT_EQ(model.LookAlikes(ObjectClass::kChair), std::vector<ObjectClass>{ObjectClass::kSofa});
  EXPECT_EQ(model.LookAlikes(ObjectClass::kDesk), std::vector<ObjectClass>{ObjectClass::kTable});
  EXPECT_EQ(model.LookAlikes(ObjectClass::kWardrobe),
            std::vector<ObjectClass>{ObjectClass::kCabinet});
  EXPECT_TRUE(model.LookAlikes(ObjectClass::kPlant).empty());
  const SyntheticScene s = Grid();
  Rng rng(8);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  int chairs = 0, as_sofa = 0;
  std::vector<double> conf_true, conf_confused;
  for (int f = 0; f < 300; ++f) {
    model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
    ASSERT_EQ(dets.size(), 12u);
    for (const Detection& d : dets) {
      const ObjectClass truth = classes[static_cast<size_t>(d.truth_object_index)];
      if (truth == ObjectClass::kPlant) {
        ASSERT_EQ(d.cls, ObjectClass::kPlant);
        continue;
      }
      ++chairs;
      ASSERT_TRUE(d.cls == ObjectClass::kChair || d.cls == ObjectClass::kSofa);
      (d.cls == ObjectClass::kSofa ? conf_confused : conf_true).push_back(d.confidence);
      as_sofa += d.cls == ObjectClass::kSofa;
    }
  }
  ExpectBinomial(as_sofa, chairs, 0.2, "chairs labelled sofa");
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / v.size();
  };
  EXPECT_LT(mean(conf_confused) + 0.05, mean(conf_true));
}

TEST(CameraSegmentation, FalsePositivesAreBlobsOnTheBackground) {
  SegmentationParams p = OnlyEffect();
  p.false_positives = true;
  p.false_positive_rate = 0.5;
  p.min_mask_area_fraction = 0;
  SegmentationModel model(p, std::vector<ObjectClass>(12, ObjectClass::kTable));
  const SyntheticScene s = Grid();
  Rng rng(13);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  int false_positives = 0;
  std::set<ObjectClass> classes;
  const int frames = 400;
  for (int f = 0; f < frames; ++f) {
    model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
    for (const Detection& d : dets) {
      if (d.truth_object_index >= 0) continue;
      ++false_positives;
      classes.insert(d.cls);
      EXPECT_GE(d.confidence, 0.5f);
      EXPECT_LT(d.confidence, 0.76f);
      int pixels = 0;
      for (size_t i = 0; i < ids.size(); ++i) {
        if (ids[i] != d.instance_id) continue;
        ++pixels;
        ASSERT_EQ(s.ids[i], 0u);  // only where the truth has no instance
      }
      EXPECT_EQ(pixels, d.pixel_count);
    }
  }
  // Poisson with mean 0.5 per frame: 200 expected, sd 14.
  EXPECT_NEAR(false_positives, 0.5 * frames, 4.5 * std::sqrt(0.5 * frames));
  EXPECT_GT(classes.size(), 5u);  // random classes
}

TEST(CameraSegmentation, BoundaryDilationBleedsAndErosionShrinks) {
  std::vector<Rect> rects;
  const SyntheticScene s = Grid(&rects);
  for (const double dilate_prob : {1.0, 0.0}) {
    SegmentationParams p = OnlyEffect();
    p.boundary_noise = true;
    p.dilate_prob = dilate_prob;
    SegmentationModel model(p, std::vector<ObjectClass>(12, ObjectClass::kBed));
    Rng rng(17);
    std::vector<uint16_t> ids;
    std::vector<Detection> dets;
    std::set<int> growths;
    for (int f = 0; f < 20; ++f) {
      model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
      ASSERT_EQ(dets.size(), 12u);
      for (const Detection& d : dets) {
        const Rect& r = rects[static_cast<size_t>(d.truth_object_index)];
        const uint32_t truth = static_cast<uint32_t>(d.truth_object_index + 1);
        int in_truth = 0, outside_truth = 0;
        for (size_t i = 0; i < ids.size(); ++i) {
          if (ids[i] != d.instance_id) {
            if (dilate_prob == 1.0) {
              ASSERT_NE(s.ids[i], truth);  // nothing of it is lost
            }
            continue;
          }
          (s.ids[i] == truth ? in_truth : outside_truth)++;
        }
        // A square element of 1..3 px: the rectangle grows (shrinks) by 2r in each side.
        const int grown = d.pixel_count - r.w * r.h;
        if (dilate_prob == 1.0) {
          EXPECT_EQ(in_truth, r.w * r.h);
          EXPECT_GT(outside_truth, 0);  // the bleed onto the background
          growths.insert(grown);
          EXPECT_TRUE(grown == (r.w + 2) * (r.h + 2) - r.w * r.h ||
                      grown == (r.w + 4) * (r.h + 4) - r.w * r.h ||
                      grown == (r.w + 6) * (r.h + 6) - r.w * r.h)
              << grown;
        } else {
          EXPECT_EQ(outside_truth, 0);
          EXPECT_TRUE(d.pixel_count == (r.w - 2) * (r.h - 2) ||
                      d.pixel_count == (r.w - 4) * (r.h - 4) ||
                      d.pixel_count == (r.w - 6) * (r.h - 6))
              << d.pixel_count;
        }
      }
    }
    if (dilate_prob == 1.0) {
      EXPECT_EQ(growths.size(), 3u);  // every radius 1, 2, 3 occurs
    }
  }
}

TEST(CameraSegmentation, ConfidenceRanksLargeOverSmallAndIdsFollowIt) {
  SegmentationParams p = OnlyEffect();
  p.confidence_noise = 0.05;
  SyntheticScene s;
  s.Add({10, 10, 100, 100, 1.5f}, 1);
  s.Add({200, 30, 14, 12, 1.5f}, 2);
  s.Add({200, 150, 30, 30, 1.5f}, 3);
  SegmentationModel model(p, std::vector<ObjectClass>(3, ObjectClass::kCabinet));
  Rng rng(31);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  std::vector<double> sum(3, 0);
  const int frames = 200;
  for (int f = 0; f < frames; ++f) {
    model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
    ASSERT_EQ(dets.size(), 3u);
    for (size_t j = 0; j < dets.size(); ++j) {
      EXPECT_EQ(dets[j].instance_id, j + 1);  // 1..N by falling confidence
      if (j > 0) {
        EXPECT_LE(dets[j].confidence, dets[j - 1].confidence);
      }
      EXPECT_GE(dets[j].confidence, 0.5f);
      EXPECT_LT(dets[j].confidence, 1.0f);
      sum[static_cast<size_t>(dets[j].truth_object_index)] += dets[j].confidence;
    }
  }
  EXPECT_GT(sum[0], sum[2]);
  EXPECT_GT(sum[2], sum[1]);
}

TEST(CameraSegmentation, MinimumMaskSizeAndPeople) {
  SegmentationParams p = OnlyEffect();
  p.min_mask_area_fraction = 0.002;  // 154 px at 320 x 240
  SyntheticScene s;
  s.Add({10, 10, 12, 12, 2.0f}, 1);    // 144 px: dropped
  s.Add({100, 10, 13, 12, 2.0f}, 2);   // 156 px: kept
  s.Add({150, 50, 40, 120, 2.0f}, 3);  // a person
  SegmentationModel model(p, {ObjectClass::kPlant, ObjectClass::kPlant, ObjectClass::kPerson});
  Rng rng(1);
  std::vector<uint16_t> ids;
  std::vector<Detection> dets;
  model.Segment(s.width, s.height, s.ids.data(), s.depth.data(), rng, &ids, &dets);
  ASSERT_EQ(dets.size(), 2u);
  std::set<int> truth;
  for (const Detection& d : dets) truth.insert(d.truth_object_index);
  EXPECT_EQ(truth, (std::set<int>{1, 2}));
  for (const Detection& d : dets) {
    if (d.truth_object_index == 2) {
      EXPECT_EQ(d.cls, ObjectClass::kPerson);  // detected too
    }
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    if (s.ids[i] == 1) {
      ASSERT_EQ(ids[i], 0);
    }
  }
}

TEST(CameraSegmentation, DefaultsOnARenderedBuildingBleedOntoTheBackground) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 6;
  const World w = GenerateWorld(gp);
  const RobotDescription robot;
  const PhysicsWorld physics(w, robot);
  RgbdCameraParams p = RgbdCameraParamsFor(robot);
  p.intrinsics = D435Intrinsics(320, 240);
  RgbdCamera cam(w, p);
  Rng pose_rng(12), rng(4);
  RgbdFrame f;
  int bleed = 0, detections = 0, visible = 0;
  for (int n = 0; n < 30; ++n) {
    cam.CaptureAt(DrawFreePose(w, physics, pose_rng), 0.0, rng, &f);
    visible += static_cast<int>(cam.VisibleInstances().size());
    detections += static_cast<int>(f.detections.size());
    for (size_t i = 0; i < f.instance_ids.size(); ++i) {
      bleed += f.instance_ids[i] != 0 && cam.TruthInstanceIds()[i] == 0;
    }
  }
  EXPECT_GT(visible, 10);
  EXPECT_GT(bleed, 0);
  EXPECT_GT(detections, 0);
  EXPECT_LT(detections, visible + 10);  // misses outweigh the rare false positive
}

// ---------------------------------------------------------------------------------------------
// Parameters

TEST(CameraParams, PresetsAndRobotMount) {
  const CameraIntrinsics full = CameraPreset("d435_640x480");
  EXPECT_EQ(full.width, 640);
  EXPECT_EQ(full.height, 480);
  EXPECT_DOUBLE_EQ(full.fx, 615.0);
  EXPECT_DOUBLE_EQ(full.fy, 615.0);
  EXPECT_DOUBLE_EQ(full.cx, 320.0);
  EXPECT_DOUBLE_EQ(full.cy, 240.0);
  const CameraIntrinsics half = CameraPreset("d435_320x240");
  EXPECT_EQ(half.width, 320);
  EXPECT_DOUBLE_EQ(half.fx, 307.5);
  EXPECT_DOUBLE_EQ(half.cy, 120.0);
  EXPECT_THROW(CameraPreset("kinect"), InputError);
  RobotDescription robot;
  robot.camera_mount = {0.1, 0.02, 0.3};
  robot.camera_height_m = 0.45;
  const RgbdCameraParams p = RgbdCameraParamsFor(robot);
  EXPECT_EQ(p.mount, robot.camera_mount);
  EXPECT_EQ(p.height_m, 0.45);
  EXPECT_EQ(p.rate_hz, 15.0);
  EXPECT_EQ(p.min_depth_m, 0.3);
  EXPECT_EQ(p.max_depth_m, 4.0);
  EXPECT_NO_THROW(CheckRgbdCameraParams(p, "test"));
}

// The paper's Gazebo sensor: the Waffle xacro's horizontal_fov of 1.3439 rad at 16:9, depth
// 0.4..5 m without noise; a D435 preset applied after it restores the D435's model.
TEST(CameraParams, WaffleGazeboPresetIsThePapersSensor) {
  for (const std::string name : {"waffle_gazebo_320x180", "waffle_gazebo_640x360"}) {
    const CameraIntrinsics k = CameraPreset(name);
    EXPECT_EQ(k.width * 9, k.height * 16) << name;
    EXPECT_NEAR(2.0 * std::atan(k.cx / k.fx), 1.3439, 1e-12) << name;
    EXPECT_DOUBLE_EQ(k.fx, k.fy);
    EXPECT_DOUBLE_EQ(k.cy, 0.5 * k.height);
  }
  EXPECT_NEAR(CameraPreset("waffle_gazebo_320x180").fx, 201.15, 0.01);
  RgbdCameraParams p;
  p.rate_hz = 5.0;
  ApplyCameraPreset("waffle_gazebo_320x180", &p);
  EXPECT_EQ(p.intrinsics.width, 320);
  EXPECT_EQ(p.min_depth_m, 0.4);
  EXPECT_EQ(p.max_depth_m, 5.0);
  EXPECT_FALSE(p.depth_noise);
  EXPECT_EQ(p.rate_hz, 5.0);  // not the preset's
  EXPECT_NO_THROW(CheckRgbdCameraParams(p, "test"));
  ApplyCameraPreset("d435_640x480", &p);
  EXPECT_DOUBLE_EQ(p.intrinsics.fx, 615.0);
  EXPECT_EQ(p.min_depth_m, 0.3);
  EXPECT_EQ(p.max_depth_m, 4.0);
  EXPECT_TRUE(p.depth_noise);
  EXPECT_THROW(ApplyCameraPreset("r200", &p), InputError);
  // In a scenario's camera block the preset comes first and explicit keys override it.
  const YamlField f = YamlField::LoadString(
      "camera:\n  preset: waffle_gazebo_320x180\n"
      "  max_depth_m: 8\n",
      "w.yaml");
  const RgbdCameraParams q = ParseRgbdCameraParams(f["camera"]);
  EXPECT_EQ(q.intrinsics.height, 180);
  EXPECT_EQ(q.min_depth_m, 0.4);
  EXPECT_EQ(q.max_depth_m, 8.0);
  EXPECT_FALSE(q.depth_noise);
}

TEST(CameraParams, YamlBlockParsesAndRejectsBadInput) {
  const YamlField ok = YamlField::LoadString(R"(camera:
  preset: d435_320x240
  cx: 161.5
  mount: [0.1, 0.0, 0.0]
  rate_hz: 5
  depth_noise_k_per_m: 0.005
  segmentation:
    confusion_prob: 0.1
    confusion_pairs: [[bed, sofa]]
    false_positives: false
)",
                                             "s.yaml");
  const RgbdCameraParams p = ParseRgbdCameraParams(ok["camera"]);
  EXPECT_EQ(p.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(p.intrinsics.fx, 307.5);
  EXPECT_DOUBLE_EQ(p.intrinsics.cx, 161.5);
  EXPECT_EQ(p.mount, (Pose2{0.1, 0.0, 0.0}));
  EXPECT_EQ(p.rate_hz, 5.0);
  EXPECT_EQ(p.depth_noise_k_per_m, 0.005);
  EXPECT_EQ(p.segmentation.confusion_prob, 0.1);
  ASSERT_EQ(p.segmentation.confusion_pairs.size(), 1u);
  EXPECT_EQ(p.segmentation.confusion_pairs[0].first, ObjectClass::kBed);
  EXPECT_FALSE(p.segmentation.false_positives);

  auto error_of = [](const std::string& block) {
    try {
      ParseRgbdCameraParams(YamlField::LoadString(block, "s.yaml")["camera"]);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("camera: {fov: 1}").find("fov"), std::string::npos);
  EXPECT_NE(error_of("camera: {preset: kinect}").find("kinect"), std::string::npos);
  EXPECT_NE(error_of("camera: {min_depth_m: -1}").find("min_depth_m"), std::string::npos);
  EXPECT_NE(error_of("camera: {max_depth_m: 0.2}").find("max_depth_m"), std::string::npos);
  EXPECT_NE(error_of("camera: {rate_hz: 0}").find("rate_hz"), std::string::npos);
  EXPECT_NE(error_of("camera: {width: 0}").find("width"), std::string::npos);
  EXPECT_NE(error_of("camera: {segmentation: {confusion_prob: 2}}").find("confusion_prob"),
            std::string::npos);
  EXPECT_NE(error_of("camera: {segmentation: {dilate: 1}}").find("dilate"), std::string::npos);
  EXPECT_NE(error_of("camera: {segmentation: {confusion_pairs: [[bed, bed]]}}")
                .find("two different classes"),
            std::string::npos);
  EXPECT_NE(error_of("camera: {segmentation: {confusion_pairs: [[bed, lamp]]}}").find("lamp"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  mount: [1, 2]\n").find("s.yaml:2"), std::string::npos);
}

}  // namespace
}  // namespace semloc
