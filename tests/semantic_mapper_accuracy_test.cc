// Behaviour of the semantic mapper against known geometry (issue 4): label votes under class
// confusion, completion of one-sided views to the class's standard footprint, pruning of
// false positives and of slivers, fragments of one object, neighbours kept apart.
#include <gtest/gtest.h>

#include <cmath>

#include "localization/footprint_fit.h"
#include "localization/landmark_metrics.h"
#include "localization/semantic_mapper.h"
#include "worlds/furniture.h"
#include "worlds/random.h"

namespace semloc {
namespace {

// Points on the faces of `object`'s footprint that a camera at `robot` sees (the edges whose
// outward normal points towards it), with Gaussian depth noise along the ray; in the base
// frame of `robot`. A solid box shows only such faces to a camera below its top.
SemanticObservation FacesSeenFrom(const WorldObject& object, const Pose2& robot, Rng& rng,
                                  ObjectClass cls, double noise_m = 0.02) {
  SemanticObservation o;
  o.cls = cls;
  o.confidence = 0.9f;
  const Polygon fp = ObjectFootprint(object);
  const Vec2 centre = (fp[0] + fp[2]) * 0.5;
  const Pose2 inv{0, 0, -robot.yaw_rad};
  for (size_t i = 0; i < fp.size(); ++i) {
    const Vec2 a = fp[i], b = fp[(i + 1) % fp.size()];
    const Vec2 mid = (a + b) * 0.5;
    const Vec2 normal = mid - centre;
    if (normal.Dot(robot.Position() - mid) <= 0.0) continue;  // faces away from the camera
    for (int k = 0; k < 400; ++k) {
      const Vec2 p = a + (b - a) * rng.Uniform();
      const Vec2 ray = p - robot.Position();
      const Vec2 noisy = p + ray * (rng.Normal(0, noise_m) / ray.Norm());
      o.points_base.push_back(inv.Transform(noisy - robot.Position()));
    }
  }
  return o;
}

Vec2 FootprintCentre(const WorldObject& o) {
  const Polygon fp = ObjectFootprint(o);
  return (fp[0] + fp[2]) * 0.5;
}

TEST(SemanticMapperAccuracy, ConfusedLabelsOnAFractionOfFramesYieldOneLandmarkOfTheMajority) {
  // A cabinet seen from in front of it while the robot sweeps past; one frame in five labels
  // it a wardrobe (the detector's look-alike), with a lower score as confused detections get.
  const WorldObject cabinet = MakeFurniture(ObjectClass::kCabinet, {2.0, 0.2, M_PI / 2});
  SemanticMapper mapper;
  Rng rng(5);
  for (int k = 0; k < 30; ++k) {
    const Pose2 robot{0.8 + 0.08 * k, 2.2, -M_PI / 2};
    const bool confused = k % 5 == 2;
    SemanticObservation o = FacesSeenFrom(
        cabinet, robot, rng, confused ? ObjectClass::kWardrobe : ObjectClass::kCabinet);
    if (confused) o.confidence = 0.62f;
    mapper.Integrate({o}, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  const Landmark l = map.All()[0];
  EXPECT_EQ(l.cls, ObjectClass::kCabinet);
  EXPECT_EQ(l.observations, 30);
  EXPECT_LT((l.centroid - FootprintCentre(cabinet)).Norm(), 0.05);
}

TEST(SemanticMapperAccuracy, OneSidedViewIsCompletedAwayFromTheCamera) {
  // A wardrobe against a wall (its back at y = 0), seen only from the room (y > 0): the
  // points lie on its front face, 0.6 m in front of the wall. The completed footprint must
  // lie behind the face (between it and the wall), not in front of it.
  const WorldObject wardrobe = MakeFurniture(ObjectClass::kWardrobe, {3.0, 0.3, M_PI / 2});
  SemanticMapper mapper;
  Rng rng(7);
  for (int k = 0; k < 20; ++k) {
    const Pose2 robot{2.6 + 0.04 * k, 2.5, -M_PI / 2 + 0.02 * (k % 3)};
    mapper.Integrate({FacesSeenFrom(wardrobe, robot, rng, ObjectClass::kWardrobe, 0.04)}, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  const Landmark l = map.All()[0];
  EXPECT_NEAR(l.centroid.x, 3.0, 0.05);
  EXPECT_NEAR(l.centroid.y, 0.3, 0.06);  // the face is at 0.6: 0.3 m behind it
  EXPECT_NEAR(l.length_m, 1.0, 1e-9);    // the standard footprint
  EXPECT_NEAR(l.width_m, 0.6, 1e-9);
  EXPECT_NEAR(std::abs(std::cos(l.yaw_rad)), 1.0, 0.01);  // long side along x

  // Without completion the landmark stays on the face, towards the camera.
  SemanticMapperParams p;
  p.complete_footprints = false;
  SemanticMapper plain(p);
  Rng rng2(7);
  for (int k = 0; k < 20; ++k) {
    const Pose2 robot{2.6 + 0.04 * k, 2.5, -M_PI / 2 + 0.02 * (k % 3)};
    plain.Integrate({FacesSeenFrom(wardrobe, robot, rng2, ObjectClass::kWardrobe, 0.04)}, robot);
  }
  ASSERT_EQ(plain.Build().Size(), 1u);
  EXPECT_GT(plain.Build().All()[0].centroid.y, 0.5);
}

TEST(SemanticMapperAccuracy, BedSeenFromItsFootExtendsTowardsTheWall) {
  // A bed with its headboard against the wall at x = 0 (heading +x), seen from beyond its
  // foot: only the 0.9 m foot face shows. Which standard side that face is decides where the
  // bed lies: 2 m behind the face, not 0.45 m.
  const WorldObject bed = MakeFurniture(ObjectClass::kBed, {1.0, 2.0, 0.0});
  SemanticMapper mapper;
  Rng rng(9);
  for (int k = 0; k < 15; ++k) {
    const Pose2 robot{3.6, 1.8 + 0.03 * k, M_PI};
    mapper.Integrate({FacesSeenFrom(bed, robot, rng, ObjectClass::kBed, 0.03)}, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  const Landmark l = map.All()[0];
  EXPECT_LT((l.centroid - FootprintCentre(bed)).Norm(), 0.1) << l.centroid.x << " " << l.centroid.y;
  EXPECT_NEAR(std::abs(std::cos(l.yaw_rad)), 1.0, 0.01);  // long side along x
}

TEST(SemanticMapperAccuracy, FalsePositivesAndSliversArePruned) {
  const WorldObject table = MakeFurniture(ObjectClass::kTable, {3.0, 2.0, 0.0});
  SemanticMapper mapper;
  Rng rng(13);
  for (int k = 0; k < 20; ++k) {
    const double a = 2 * M_PI * k / 20;
    const Pose2 robot{3.0 + 2.2 * std::cos(a), 2.0 + 2.2 * std::sin(a), a + M_PI};
    std::vector<SemanticObservation> obs{FacesSeenFrom(table, robot, rng, ObjectClass::kTable)};
    if (k < 3) {  // a false positive at the same place in three frames: below min_observations
      SemanticObservation fp;
      fp.cls = ObjectClass::kPlant;
      fp.confidence = 0.7f;
      for (int i = 0; i < 300; ++i) fp.points_base.push_back({0.5 + 0.001 * i, 0.4});
      obs.push_back(fp);
    }
    if (k >= 5 && k < 11) {  // a sliver of mask bleed in six frames: 35 points on a wall
      SemanticObservation sliver;
      sliver.cls = ObjectClass::kTv;
      sliver.confidence = 0.7f;
      const Pose2 inv{0, 0, -robot.yaw_rad};
      for (int i = 0; i < 35; ++i) {
        sliver.points_base.push_back(inv.Transform(Vec2{0.1 + 0.01 * i, 5.0} - robot.Position()));
      }
      obs.push_back(sliver);
    }
    mapper.Integrate(obs, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  EXPECT_EQ(map.All()[0].cls, ObjectClass::kTable);
  EXPECT_LT((map.All()[0].centroid - Vec2{3.0, 2.0}).Norm(), 0.05);
}

TEST(SemanticMapperAccuracy, FragmentsOfOneObjectLeaveOneLandmark) {
  // A bed against the wall at y = 0 by its long side (heading +x, headboard at x = 0): seen
  // first from its foot only, then from the room along its long side only. The two faces do
  // not overlap, so two candidates form; both complete to the same footprint and one stays.
  const WorldObject bed = MakeFurniture(ObjectClass::kBed, {1.05, 0.5, 0.0});
  SemanticMapper mapper;
  Rng rng(17);
  for (int k = 0; k < 10; ++k) {
    const Pose2 robot{3.5, 0.3 + 0.03 * k, M_PI};
    mapper.Integrate({FacesSeenFrom(bed, robot, rng, ObjectClass::kBed)}, robot);
  }
  for (int k = 0; k < 12; ++k) {
    const Pose2 robot{0.6 + 0.08 * k, 3.0, -M_PI / 2};
    mapper.Integrate({FacesSeenFrom(bed, robot, rng, ObjectClass::kBed)}, robot);
  }
  const LandmarkMap map = mapper.Build();
  ASSERT_EQ(map.Size(), 1u);
  EXPECT_LT((map.All()[0].centroid - FootprintCentre(bed)).Norm(), 0.15);
}

// Mask bleed: points spread uniformly over an axis-aligned map rectangle, in the base frame.
void AddBleed(SemanticObservation* o, const Pose2& robot, Vec2 lo, Vec2 hi, int n, Rng& rng) {
  const Pose2 inv{0, 0, -robot.yaw_rad};
  for (int i = 0; i < n; ++i) {
    const Vec2 m{rng.Uniform(lo.x, hi.x), rng.Uniform(lo.y, hi.y)};
    o->points_base.push_back(inv.Transform(m - robot.Position()));
  }
}

TEST(SemanticMapperAccuracy, ChairsAcrossATableStayTwoLandmarks) {
  // Two chairs facing each other across a table, 1.4 m apart (centre to centre), seen from
  // the side. Each chair's mask bleeds over the table top towards the other, so the two
  // chairs' cells overlap on the table (the second chair's bleed lies on the first
  // candidate's cells). Overlap alone would merge them into one chair between the two; the
  // centroid gate (half a chair's diagonal plus 0.4 m, 0.72 m) keeps them apart. The bleed that
  // stays pulls each landmark up to 0.25 m towards the table.
  const WorldObject chair_a = MakeFurniture(ObjectClass::kChair, {2.0, 1.0, M_PI / 2});
  const WorldObject chair_b = MakeFurniture(ObjectClass::kChair, {2.0, 2.4, -M_PI / 2});
  auto tour = [&](const SemanticMapperParams& params) {
    SemanticMapper mapper(params);
    Rng rng(23);
    for (int k = 0; k < 24; ++k) {
      const Pose2 robot{4.2, 1.2 + 0.04 * k, M_PI};
      SemanticObservation a = FacesSeenFrom(chair_a, robot, rng, ObjectClass::kChair);
      AddBleed(&a, robot, {1.8, 1.25}, {2.2, 1.25 + rng.Uniform(0.2, 0.8)}, 60, rng);
      std::vector<SemanticObservation> frame{a};
      if (k >= 8) {  // the second chair comes into view
        SemanticObservation b = FacesSeenFrom(chair_b, robot, rng, ObjectClass::kChair);
        AddBleed(&b, robot, {1.8, 2.15 - rng.Uniform(0.2, 0.8)}, {2.2, 2.15}, 60, rng);
        frame.push_back(b);
      }
      mapper.Integrate(frame, robot);
    }
    return mapper.Build();
  };
  const LandmarkMap map = tour(SemanticMapperParams{});
  ASSERT_EQ(map.Size(), 2u);
  const Vec2 ca = FootprintCentre(chair_a), cb = FootprintCentre(chair_b);
  const Vec2 l0 = map.All()[0].centroid, l1 = map.All()[1].centroid;
  const bool order = (l0 - ca).Norm() < (l1 - ca).Norm();
  EXPECT_LT(((order ? l0 : l1) - ca).Norm(), 0.35);
  EXPECT_LT(((order ? l1 : l0) - cb).Norm(), 0.35);

  // The same frames without the gate: one candidate swallows both chairs.
  SemanticMapperParams no_gate;
  no_gate.association_extent_margin_m = 10.0;
  EXPECT_EQ(tour(no_gate).Size(), 1u);
}

TEST(FootprintFit, OrientationOfARotatedFaceAndItsSideAssignment) {
  // An L of cells (a 1.0 m face and a 0.6 m face of a wardrobe) turned by 0.3 rad.
  std::vector<WeightedCell> cells;
  const double yaw = 0.3, c = std::cos(yaw), s = std::sin(yaw);
  auto add = [&](double u, double v) {
    cells.push_back({{5.0 + c * u - s * v, 1.0 + s * u + c * v}, 10.0});
  };
  for (int i = 0; i <= 20; ++i) add(-0.5 + 0.05 * i, 0.3);  // front face
  for (int i = 0; i <= 12; ++i) add(0.5, -0.3 + 0.05 * i);  // right side
  EXPECT_NEAR(SharpestOrientation(cells, 0.05, 0.5 * M_PI / 180.0), yaw, 0.02);
  FootprintFitParams p;
  const Vec2 view{0.5, 0.85};  // from the front-right
  const FootprintFit fit = FitStandardFootprint(cells, {0.6, 1.0}, view, p);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(std::remainder(fit.yaw_rad - yaw, M_PI), 0.0, 0.02);
  EXPECT_LT((fit.centre - Vec2{5.0, 1.0}).Norm(), 0.05);
}

TEST(FootprintFit, OpenObjectSeenFromAroundSpansAllItsCells) {
  // A table (1.2 x 0.8, centred at x = 2.4) seen through: the underside of its top from the
  // near end to 0.75 m along it, hit in every frame, and beyond that only its far legs (a few
  // cells, under 2 % of the weight), as the Waffle camera saw the paper world's table. The
  // footprint spans all of it: centred at 2.4. Cut at a weighted quantile, the thin far end
  // was dropped and the table centred on its dense part, 0.2-0.3 m short.
  std::vector<WeightedCell> cells;
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 16; ++j) {
      cells.push_back({{1.825 + 0.05 * i, 2.625 + 0.05 * j}, 30.0 - 1.5 * i});
    }
  }
  for (const double y : {2.675, 2.725, 3.275, 3.325}) {
    cells.push_back({{2.925, y}, 10.0});
    cells.push_back({{2.975, y}, 10.0});
  }
  FootprintFitParams p;
  const FootprintFit fit = FitStandardFootprint(cells, {1.2, 0.8}, Vec2{}, p, true);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.centre.x, 2.4, 0.03);
  EXPECT_NEAR(fit.centre.y, 3.0, 0.03);
  EXPECT_NEAR(std::abs(std::cos(fit.yaw_rad)), 1.0, 0.01);
  // Fitted as an object that hides its far part (a desk behind its side panels), the thin far
  // end is cut and the footprint slides onto the dense part.
  const FootprintFit hidden = FitStandardFootprint(cells, {1.2, 0.8}, Vec2{}, p, false);
  ASSERT_TRUE(hidden.ok);
  EXPECT_LT(hidden.centre.x, 2.3);
}

}  // namespace
}  // namespace semloc
