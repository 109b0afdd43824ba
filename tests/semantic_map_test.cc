#include <gtest/gtest.h>

#include <algorithm>

#include "localization/landmark_map.h"
#include "localization/landmark_metrics.h"
#include "localization/semantic_mapper.h"
#include "localization/semantic_observation.h"
#include "sim/semantic_map_builder.h"
#include "tests/test_util.h"
#include "worlds/furniture.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/random.h"

namespace semloc {
namespace {

// A frame looking along +x of the base: instance 1 covers a rectangle of pixels on a
// fronto-parallel plane at depth z_m; `bleed` pixels around it carry the wall at 4 m.
RgbdFrame PlaneFrame(double z_m, int bleed, ObjectClass cls = ObjectClass::kTable) {
  RgbdFrame f;
  f.intrinsics = {320, 240, 307.5, 307.5, 160.0, 120.0};
  f.mount = {0.0, 0.0, 0.0};
  f.height_m = 0.5;
  const int w = 320, h = 240;
  f.depth_mm.assign(w * h, 4000);
  f.instance_ids.assign(w * h, 0);
  f.rgb.assign(w * h * 3, 128);
  const int u0 = 100, u1 = 220, v0 = 100, v1 = 180;
  for (int v = v0 - bleed; v < v1 + bleed; ++v) {
    for (int u = u0 - bleed; u < u1 + bleed; ++u) {
      const bool inside = u >= u0 && u < u1 && v >= v0 && v < v1;
      f.instance_ids[v * w + u] = 1;
      if (inside) f.depth_mm[v * w + u] = static_cast<uint16_t>(std::lround(z_m * 1000));
    }
  }
  f.detections.push_back({1, cls, 0.9f, 0, -1});
  return f;
}

TEST(SemanticObservation, BackProjectionAndEq10Range) {
  const RgbdFrame f = PlaneFrame(2.0, 0);
  const auto obs = ExtractSemanticObservations(f);
  ASSERT_EQ(obs.size(), 1u);
  // Pixels u in [100, 220) around cx = 160: X from -0.39 m to +0.39 m at Z = 2 m (Eq. 4).
  for (const Vec2& p : obs[0].points_base) {
    EXPECT_NEAR(p.x, 2.0, 1e-6);
    EXPECT_LE(std::abs(p.y), 60.0 / 307.5 * 2.0 + 1e-6);
  }
  EXPECT_NEAR(obs[0].bearing_rad, 0.0, 0.01);
  // Eq. 10: the mean planar distance of the points, a little more than 2 m off axis.
  EXPECT_GT(obs[0].range_m, 2.0);
  EXPECT_LT(obs[0].range_m, 2.02);
}

TEST(SemanticObservation, ClusteringDropsMaskBleed) {
  const RgbdFrame f = PlaneFrame(1.5, 6);  // 6 px of bleed onto the wall at 4 m
  const auto obs = ExtractSemanticObservations(f);
  ASSERT_EQ(obs.size(), 1u);
  for (const Vec2& p : obs[0].points_base) EXPECT_NEAR(p.x, 1.5, 1e-6);
  EXPECT_NEAR(obs[0].centroid_base.x, 1.5, 1e-6);
}

TEST(SemanticObservation, DominantClusterOfPlantedOutliers) {
  std::vector<double> v;
  Rng rng(3);
  for (int i = 0; i < 200; ++i) v.push_back(2.0 + rng.Normal(0, 0.01));
  for (int i = 0; i < 40; ++i) v.push_back(3.9 + rng.Normal(0, 0.01));  // bleed onto a wall
  for (int i = 0; i < 5; ++i) v.push_back(0.4 + 0.1 * i);               // scattered noise
  const auto keep = DominantCluster(v, 0.12, 0.03);
  EXPECT_EQ(keep.size(), 200u);
  for (size_t i : keep) EXPECT_LT(i, 200u);
}

TEST(SemanticObservation, PeopleAndLowConfidenceAreDropped) {
  RgbdFrame f = PlaneFrame(2.0, 0, ObjectClass::kPerson);
  EXPECT_TRUE(ExtractSemanticObservations(f).empty());
  f = PlaneFrame(2.0, 0);
  f.detections[0].confidence = 0.3f;
  EXPECT_TRUE(ExtractSemanticObservations(f).empty());
}

// Observations of a table seen from around it: the points of the visible half of its
// footprint, in the base frame of each robot pose, with noise.
SemanticObservation ViewOf(const WorldObject& table, const Pose2& robot, Rng& rng,
                           ObjectClass cls) {
  SemanticObservation o;
  o.cls = cls;
  o.confidence = 0.9f;
  const Polygon fp = ObjectFootprint(table);
  const Pose2 inv{0, 0, -robot.yaw_rad};
  for (int i = 0; i < 300; ++i) {
    const double a = rng.Uniform(), b = rng.Uniform();
    const Vec2 p = fp[0] + (fp[1] - fp[0]) * a + (fp[3] - fp[0]) * b;
    if ((p - robot.Position()).Norm() > (table.pose.Position() - robot.Position()).Norm() + 0.1) {
      continue;  // the far side is hidden
    }
    const Vec2 noisy = p + Vec2{rng.Normal(0, 0.02), rng.Normal(0, 0.02)};
    o.points_base.push_back(inv.Transform(noisy - robot.Position()));
  }
  return o;
}

TEST(SemanticMapper, RepeatedNoisyViewsConvergeAndFalsePositivesArePruned) {
  const WorldObject table = MakeFurniture(ObjectClass::kTable, {3.0, 2.0, 0.4});
  SemanticMapper mapper;
  Rng rng(11);
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    const Pose2 robot{3.0 + 2.0 * std::cos(a), 2.0 + 2.0 * std::sin(a), a + M_PI};
    // One in eight views confuses the table with a desk (a detector's class confusion).
    const ObjectClass cls = k % 8 == 3 ? ObjectClass::kDesk : ObjectClass::kTable;
    std::vector<SemanticObservation> obs{ViewOf(table, robot, rng, cls)};
    if (k == 5) {  // a false positive, seen once
      SemanticObservation fp;
      fp.cls = ObjectClass::kPlant;
      fp.confidence = 0.6f;
      for (int i = 0; i < 50; ++i) fp.points_base.push_back({1.0 + 0.01 * i, 0.5});
      obs.push_back(fp);
    }
    mapper.Integrate(obs, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  const Landmark l = map.All()[0];
  EXPECT_EQ(l.cls, ObjectClass::kTable);
  EXPECT_NEAR(l.centroid.x, 3.0, 0.05);
  EXPECT_NEAR(l.centroid.y, 2.0, 0.05);
  EXPECT_NEAR(l.length_m, 1.2, 0.15);
  EXPECT_NEAR(l.width_m, 0.8, 0.15);
  EXPECT_NEAR(std::remainder(l.yaw_rad - 0.4, M_PI), 0.0, 0.1);
  EXPECT_EQ(l.observations, 24);
}

TEST(LandmarkMap, YamlRoundTripAndContainers) {
  LandmarkMap m;
  m.Add({-1, ObjectClass::kTable, {1.5, 2.25}, 0.3, 1.2, 0.8, 17, 0.93});
  m.Add({-1, ObjectClass::kChair, {-3.0, 0.125}, -1.2, 0.45, 0.45, 5, 0.71});
  m.Add({-1, ObjectClass::kTable, {8.0, 9.0}, 0.0, 1.2, 0.8, 9, 0.88});
  testing::TempDir d("sem");
  SaveLandmarkMap(m, d.File("semantic.yaml"));
  const LandmarkMap back = LoadLandmarkMap(d.File("semantic.yaml"));
  EXPECT_EQ(LandmarkMapToYaml(back), LandmarkMapToYaml(m));
  ASSERT_EQ(back.Container(ObjectClass::kTable).size(), 2u);
  EXPECT_EQ(back.Container(ObjectClass::kChair)[0].observations, 5);
  EXPECT_TRUE(back.Container(ObjectClass::kSofa).empty());
}

TEST(LandmarkMap, BadFilesNameTheField) {
  auto bad = [](const std::string& text, const std::string& fragment) {
    try {
      ParseLandmarkMap(text, "semantic.yaml");
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  bad("schema_version: 1\ncontainers:\n  dragon:\n    - {id: 0, centroid: [0, 0]}\n",
      "unknown class 'dragon'");
  bad("schema_version: 1\ncontainers:\n  table:\n    - {id: 0, centroid: [0]}\n",
      "containers.table[0].centroid: expected 2 numbers");
  bad("schema_version: 9\ncontainers: {}\n", "schema version");
  bad("schema_version: 1\ncontainers:\n  table:\n    - {id: 0, centroid: [0, 0], confidence: 3}\n",
      "confidence");
  bad("schema_version: 1\ncontainers: [1, 2\n", "malformed YAML");
}

TEST(LandmarkMetrics, MatchesByClassAndDistance) {
  World w;
  w.rooms.push_back({0, "room", {{0, 0}, {10, 0}, {10, 10}, {0, 10}}});
  for (const auto& [cls, x] : std::vector<std::pair<ObjectClass, double>>{
           {ObjectClass::kTable, 2.0}, {ObjectClass::kChair, 5.0}, {ObjectClass::kSofa, 8.0}}) {
    WorldObject o = MakeFurniture(cls, {x, 5.0, 0.0});
    o.id = static_cast<int>(w.objects.size());
    w.objects.push_back(o);
  }
  LandmarkMap m;
  m.Add({-1, ObjectClass::kTable, {2.1, 5.0}, 0, 1.2, 0.8, 5, 0.9});   // match, 0.1 m off
  m.Add({-1, ObjectClass::kChair, {5.0, 5.05}, 0, 0.4, 0.4, 5, 0.9});  // match
  m.Add({-1, ObjectClass::kPlant, {1.0, 1.0}, 0, 0.4, 0.4, 5, 0.9});   // spurious
  const LandmarkMetrics r = EvaluateLandmarks(m, w);
  EXPECT_EQ(r.matched, 2);
  EXPECT_NEAR(r.recall, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.precision, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(r.count, 3);
  EXPECT_EQ(r.dynamic_in_map, 0);
}

// People walking the corridor while the coverage tour crosses it (`semloc map build` of a
// paper world with three people, ground-truth poses): no landmark of theirs enters the
// semantic map, none lies on their paths (unless it is a static object there), and the grid
// stays accurate. (Ground truth: people now yield to the robot instead of shoving it, but
// with scan-matched poses a person standing close in a doorway hides most of the scan and the
// matcher locks onto a rotation 90 degrees off in the corridor; that is the poses, not the
// people in the map.)
TEST(SemanticMapBuild, PeopleWalkingThroughTheTourStayOutOfTheMap) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 1;
  gp.people = 3;
  const World world = GenerateWorld(gp);
  std::vector<const WorldObject*> people;
  for (const WorldObject& o : world.objects) {
    if (o.dynamic) people.push_back(&o);
  }
  ASSERT_EQ(people.size(), 3u);
  SemanticMapBuildParams p;
  p.seed = 1;
  p.poses = MappingPoses::kGroundTruth;
  const SemanticMapBuildResult r = BuildSemanticMap(world, p);
  ASSERT_GT(r.frames, 100);
  EXPECT_EQ(r.landmark_metrics.dynamic_in_map, 0);
  // 17 of 18 measured; before people yielded to the robot the tour covered little of room 2
  // in this world (14 of 18).
  EXPECT_GE(r.landmark_metrics.recall, 0.85);
  EXPECT_GE(r.grid_metrics.occupied_f1, 0.9);
  // The distance from q to the segment a-b.
  auto to_segment = [](const Vec2& q, const Vec2& a, const Vec2& b) {
    const Vec2 d = b - a;
    const double t =
        std::clamp(((q - a).x * d.x + (q - a).y * d.y) / (d.x * d.x + d.y * d.y), 0.0, 1.0);
    return (q - (a + d * t)).Norm();
  };
  for (const Landmark& l : r.landmarks.All()) {
    EXPECT_FALSE(ObjectClassIsDynamic(l.cls)) << ObjectClassName(l.cls);
    bool static_object_there = false;
    for (const WorldObject& o : world.objects) {
      if (o.dynamic) continue;
      const Polygon fp = ObjectFootprint(o);
      static_object_there =
          static_object_there || ((fp[0] + fp[2]) * 0.5 - l.centroid).Norm() < 0.5;
    }
    if (static_object_there) continue;
    for (const WorldObject* person : people) {
      ASSERT_EQ(person->waypoints.size(), 2u);
      EXPECT_GT(to_segment(l.centroid, person->waypoints[0], person->waypoints[1]), 0.5)
          << ObjectClassName(l.cls) << " at " << l.centroid.x << " " << l.centroid.y;
    }
  }
}

}  // namespace
}  // namespace semloc
