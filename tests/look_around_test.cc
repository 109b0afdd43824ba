// The look-around before global localization: the panorama of a turn in place
// (localization/observation_panorama.h) against analytic geometry, and a trial that begins with
// it (sim/localization_trial.h, TrialParams::look_around_rad) on the paper world.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/landmark_map.h"
#include "localization/observation_panorama.h"
#include "localization/semantic_localizer.h"
#include "localization/semantic_params.h"
#include "sim/localization_trial.h"
#include "sim/rgbd_camera.h"
#include "tests/test_util.h"
#include "worlds/generator.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

// An object seen as a small square of points about `centre` (base frame).
SemanticObservation SeenAt(ObjectClass cls, Vec2 centre, int side = 4) {
  SemanticObservation o;
  o.cls = cls;
  o.confidence = 0.8f;
  std::vector<Vec2> points;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      points.push_back(
          {centre.x + 0.05 * (i - 0.5 * (side - 1)), centre.y + 0.05 * (j - 0.5 * (side - 1))});
    }
  }
  SetObservationPoints(o, std::move(points));
  return o;
}

TEST(ObservationPanorama, OneObjectSeenFromTwoHeadingsIsOneObservationAtTheLatestHeading) {
  ObservationPanorama pano;
  // A chair 2 m ahead of the robot at heading 0; the robot turns by 90 degrees left, and the
  // chair is then 2 m to its right.
  pano.Add({SeenAt(ObjectClass::kChair, {2.0, 0.0})}, Pose2{1.0, 1.0, 0.0});
  pano.Add({SeenAt(ObjectClass::kChair, {0.0, -2.0})}, Pose2{1.0, 1.0, M_PI / 2});
  ASSERT_EQ(pano.frames(), 2);
  const std::vector<SemanticObservation> z = pano.Observations(Pose2{1.0, 1.0, M_PI});
  ASSERT_EQ(z.size(), 1u);
  // Behind the robot once it faces -x.
  EXPECT_NEAR(std::abs(NormalizeAngle(z[0].bearing_rad - M_PI)), 0.0, 1e-9);
  EXPECT_NEAR(z[0].range_m, 2.0, 0.01);  // Eq. 10: the points' mean distance
  EXPECT_EQ(z[0].cls, ObjectClass::kChair);
}

TEST(ObservationPanorama, ObjectsOfAnotherClassOrAChairApartStaySeparate) {
  ObservationPanorama pano;
  pano.Add({SeenAt(ObjectClass::kChair, {2.0, 0.0}), SeenAt(ObjectClass::kTable, {2.0, 0.1})},
           Pose2{});
  // A second chair 0.8 m from the first (chairs around a table), seen after a small turn.
  pano.Add({SeenAt(ObjectClass::kChair, {2.0 * std::cos(-0.3) + 0.8 * std::sin(0.3),
                                         2.0 * std::sin(-0.3) + 0.8 * std::cos(0.3)})},
           Pose2{0.0, 0.0, 0.3});
  const std::vector<SemanticObservation> z = pano.Observations(Pose2{});
  ASSERT_EQ(z.size(), 3u);
  EXPECT_EQ(z[0].cls, ObjectClass::kChair);
  EXPECT_EQ(z[1].cls, ObjectClass::kTable);
  EXPECT_NEAR(z[2].centroid_base.x, 2.0, 1e-6);
  EXPECT_NEAR(z[2].centroid_base.y, 0.8, 1e-6);
}

TEST(ObservationPanorama, AnObservationWithoutPointsKeepsItsRangeAndBearing) {
  SemanticObservation z;
  z.cls = ObjectClass::kTable;
  z.range_m = 2.5;
  z.bearing_rad = 0.4;
  ObservationPanorama pano;
  pano.Add({z}, Pose2{2.0, 1.0, 0.3});
  const std::vector<SemanticObservation> seen = pano.Observations(Pose2{2.0, 1.0, 0.7});
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_NEAR(seen[0].range_m, 2.5, 1e-9);
  EXPECT_NEAR(seen[0].bearing_rad, 0.0, 1e-9);  // the robot turned 0.4 rad towards it
  // The camera looked 0.4 rad to the right of the final heading when it saw the table.
  EXPECT_NEAR(seen[0].view_yaw_rad, -0.4, 1e-9);
}

// The near side of a sofa along x = 3, seen from y0 to y1 (two rows of points 5 cm apart).
SemanticObservation SofaPart(double y0, double y1) {
  SemanticObservation o;
  o.cls = ObjectClass::kSofa;
  o.confidence = 0.9f;
  std::vector<Vec2> points;
  for (double y = y0; y <= y1 + 1e-9; y += 0.05) {
    points.push_back({3.0, y});
    points.push_back({3.05, y});
  }
  SetObservationPoints(o, std::move(points));
  return o;
}

TEST(ObservationPanorama, TwoViewsOfALongObjectThatOverlapAreOneObject) {
  // A 2 m sofa: one frame sees its right part, a later one its left part. Their centroids lie
  // 0.7 m apart, farther than merge_distance_m, but the parts share the stretch between
  // y = -0.3 and 0.3.
  ObservationPanorama pano;
  pano.Add({SofaPart(-1.0, 0.3)}, Pose2{});
  pano.Add({SofaPart(-0.3, 1.0)}, Pose2{});
  const std::vector<SemanticObservation> z = pano.Observations(Pose2{});
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z[0].cls, ObjectClass::kSofa);
  // Two sofas side by side, 0.1 m apart, share no cell: two objects.
  ObservationPanorama two;
  two.Add({SofaPart(-2.0, -0.1)}, Pose2{});
  two.Add({SofaPart(0.05, 2.0)}, Pose2{});
  EXPECT_EQ(two.Observations(Pose2{}).size(), 2u);
}

TEST(ObservationPanorama, AConfusedLabelJoinsItsObjectAndTheMajorityLabelWins) {
  // A chair seen in three frames; the second frame's network called it a sofa (and saw more
  // of it). One object, the chair, at the fullest view.
  ObservationPanorama pano;
  pano.Add({SeenAt(ObjectClass::kChair, {2.0, 0.0})}, Pose2{});
  SemanticObservation confused = SeenAt(ObjectClass::kSofa, {2.05, 0.0}, 6);
  confused.confidence = 0.6f;
  pano.Add({confused}, Pose2{});
  pano.Add({SeenAt(ObjectClass::kChair, {2.0, 0.02})}, Pose2{});
  const std::vector<SemanticObservation> z = pano.Observations(Pose2{});
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z[0].cls, ObjectClass::kChair);
  EXPECT_EQ(z[0].points_base.size(), 36u);
  // A chair pushed against a table, seen in two frames: their points touch on the floor, but
  // a surface shared across classes is no evidence of one object (a chair stands under a
  // table's edge); centroids 0.45 m apart are two objects.
  ObservationPanorama table;
  table.Add({SeenAt(ObjectClass::kTable, {2.0, 0.0}, 14)}, Pose2{});
  table.Add({SeenAt(ObjectClass::kChair, {2.0, 0.45}, 8)}, Pose2{});
  ASSERT_EQ(table.Observations(Pose2{}).size(), 2u);
  // The same two point sets under one label are one object seen twice.
  ObservationPanorama same;
  same.Add({SeenAt(ObjectClass::kTable, {2.0, 0.0}, 14)}, Pose2{});
  same.Add({SeenAt(ObjectClass::kTable, {2.0, 0.45}, 8)}, Pose2{});
  ASSERT_EQ(same.Observations(Pose2{}).size(), 1u);
}

TEST(ObservationPanorama, TheFullestViewOfAnObjectStandsForIt) {
  ObservationPanorama pano;
  // First cut by the image border (few points, centroid off), then seen whole.
  pano.Add({SeenAt(ObjectClass::kSofa, {3.0, 0.25}, 2)}, Pose2{});
  pano.Add({SeenAt(ObjectClass::kSofa, {3.0, 0.0}, 6)}, Pose2{});
  const std::vector<SemanticObservation> z = pano.Observations(Pose2{});
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z[0].points_base.size(), 36u);
  EXPECT_NEAR(z[0].bearing_rad, 0.0, 1e-9);
}

// A paper-world start facing the corridor wall of room 0 from 0.6 m: its first frame sees no
// landmark, so Algorithm 2 falls back to a uniform belief; after a full turn the camera has
// seen the room.
TEST(LookAroundTrial, AStartFacingAWallGetsItsLandmarkParticlesFromTheTurn) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 1;
  const World world = GenerateWorld(gp);
  const auto map = MakeAmclMap(RasterizeWorld(world), 2.0);
  const auto landmarks = std::make_shared<const LandmarkMap>(LandmarksFromWorld(world));
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  RgbdCameraParams cam = RgbdCameraParamsFor(sp.robot);
  cam.intrinsics = CameraPreset("d435_320x240");
  AmclParams ap;
  ap.max_particles = 6000;
  const Pose2 start{3.0, 5.4, M_PI / 2};  // room 0, the corridor wall at y = 6 ahead
  ASSERT_EQ(RoomContaining(world, start.Position()), 0);

  struct Outcome {
    SemanticLocalizerStats stats;
    int near_truth = 0;              // initial particles within 0.5 m of the true position
    double weight_near_truth = 0.0;  // their share of the weight
    Pose2 pose_at_start;
    double start_time_s = 0.0;
  };
  auto run = [&](double look_around_rad, const SemanticParams& params) {
    TrialParams tp;
    tp.max_iterations = 1;
    tp.look_around_rad = look_around_rad;
    LocalizationTrial t(world, map, sp, ap, start, 7, tp);
    auto localizer = std::make_shared<SemanticLocalizer>(landmarks, map, params, 7);
    t.SetSemanticLocalizer(localizer, cam);
    Outcome o;
    t.SetObserver([&](const TrialFrame& f) {
      if (f.iteration != 0) return;
      o.pose_at_start = f.sim->TruePose();
      o.start_time_s = f.sim_time_s;
      const ParticleSet& ps = f.filter->particles();
      for (size_t i = 0; i < ps.size(); ++i) {
        if ((ps.Pose(i).Position() - start.Position()).Norm() < 0.5) {
          ++o.near_truth;
          o.weight_near_truth += ps.weight[i];
        }
      }
    });
    t.Run();
    o.stats = localizer->stats();
    return o;
  };
  const Outcome one_frame = run(0.0, PaperSemanticParams());
  EXPECT_TRUE(one_frame.stats.fallback_uniform) << "the wall hides every landmark";
  const Outcome turned = run(2.0 * M_PI, PaperSemanticParams());
  EXPECT_FALSE(turned.stats.fallback_uniform);
  EXPECT_EQ(turned.stats.landmark_particles, 4000);  // epsilon M of Algorithm 2
  // Uniform over the ~150 m^2 of free space puts ~30 of 6000 particles within 0.5 m of the
  // truth. Algorithm 2 spreads its 4000 over one ring per (observation, same-class landmark)
  // pair: five objects seen, 8 chairs in the map, about 19 rings, 4000 / 19 particles each,
  // ~13 of them on each of the five rings through the truth.
  EXPECT_LT(one_frame.near_truth, 60);
  EXPECT_GT(turned.near_truth, one_frame.near_truth + 10);
  // semantic+ keeps the ring samples the other observations agree with (b): the rings meet
  // at the truth.
  const Outcome plus = run(2.0 * M_PI, SemanticPlusParams());
  EXPECT_FALSE(plus.stats.fallback_uniform);
  EXPECT_GT(plus.near_truth, 10 * one_frame.near_truth);
  // Initial weights (h): the panorama also weighs the initial belief through the measurement
  // model, so the particles near the truth hold most of the weight before the first update.
  // Without h every particle weighs the same.
  SemanticParams no_h = SemanticPlusParams();
  no_h.initial_weights = false;
  const Outcome plus_no_h = run(2.0 * M_PI, no_h);
  EXPECT_NEAR(plus_no_h.weight_near_truth, plus_no_h.near_truth / 6000.0, 1e-3);
  EXPECT_GT(plus.weight_near_truth, 0.5);
  EXPECT_GT(plus.weight_near_truth, 3.0 * plus.near_truth / 6000.0);
  std::printf(
      "near truth: uniform %d, Algorithm 2 %d, semantic+ %d (weight %.3f; without h "
      "%.3f)\n",
      one_frame.near_truth, turned.near_truth, plus.near_truth, plus.weight_near_truth,
      plus_no_h.weight_near_truth);
  // A turn in place: the robot is where it started, about 8 s later (2 pi at 0.8 rad/s).
  EXPECT_LT((turned.pose_at_start.Position() - start.Position()).Norm(), 0.05);
  EXPECT_NEAR(turned.start_time_s, 2.0 * M_PI / 0.8 + 0.5, 0.3);
  EXPECT_LT(one_frame.start_time_s, 0.2);
}

TEST(LookAroundCli, TheReportSaysTheTrialBeganWithATurn) {
  testing::TempDir d("look");
  ASSERT_EQ(
      testing::RunCli("world generate --template paper --seed 1 -o " + d.File("w.yaml")).exit_code,
      0);
  ASSERT_EQ(
      testing::RunCli("world rasterize " + d.File("w.yaml") + " -o " + d.File("map")).exit_code, 0);
  const std::string base = "localize --world " + d.File("w.yaml") + " --map " + d.File("map") +
                           " --method amcl --particles 500 --trial 3 --max-iterations 2 ";
  const auto turned = testing::RunCli(base + "--look-around --report " + d.File("t.json"));
  ASSERT_EQ(turned.exit_code, 0) << turned.err;
  const auto plain = testing::RunCli(base + "--report " + d.File("p.json"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const nlohmann::json t = nlohmann::json::parse(testing::ReadFile(d.File("t.json")));
  const nlohmann::json p = nlohmann::json::parse(testing::ReadFile(d.File("p.json")));
  EXPECT_TRUE(t["look_around"].get<bool>());
  // The trace beside Max_weight, one entry per update: amcl has no twin guard.
  ASSERT_EQ(t["filter_max_weight"].size(), t["max_weight"].size());
  EXPECT_EQ(t["filter_max_weight"], t["max_weight"]);
  EXPECT_EQ(t["open_twins"].size(), t["max_weight"].size());
  EXPECT_EQ(t["clusters"].size(), t["max_weight"].size());
  EXPECT_EQ(t["injection_probability"].size(), t["max_weight"].size());
  for (const auto& n : t["open_twins"]) EXPECT_EQ(n.get<int>(), 0);
  EXPECT_FALSE(p["look_around"].get<bool>());
  EXPECT_EQ(t["start"], p["start"]);  // the same trial, from the same pose
  // The turn's 8.35 s come before the first of the two updates.
  EXPECT_GT(t["sim_time_s"].get<double>(), p["sim_time_s"].get<double>() + 7.5);
}

}  // namespace
}  // namespace semloc
