// The semantic measurement model's visible part of a landmark (issue 6, switch d): a footprint
// cut by the edge of the camera's view is seen at the centroid of the part inside, checked
// against analytic geometry and against the simulated camera's bearings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/landmark_map.h"
#include "localization/semantic_measurement_model.h"
#include "localization/semantic_observation.h"
#include "robot/robot_description.h"
#include "sim/physics_world.h"
#include "sim/rgbd_camera.h"
#include "sim/scenario.h"
#include "worlds/generator.h"
#include "worlds/random.h"
#include "worlds/world.h"

namespace semloc {
namespace {

std::shared_ptr<const AmclMap> EmptyMap() {
  OccupancyGrid g(200, 200, 0.05, Pose2{-5.0, -5.0, 0.0}, kCellFree);
  return MakeAmclMap(std::move(g), 2.0);
}

SemanticMeasurementModel ModelWithHalfFov(double fov_half_rad,
                                          std::shared_ptr<LandmarkMap> landmarks = nullptr) {
  SemanticMeasurementParams p;
  p.fov_half_rad = fov_half_rad;
  if (!landmarks) landmarks = std::make_shared<LandmarkMap>();
  return SemanticMeasurementModel(landmarks, EmptyMap(), p);
}

Landmark Box(Vec2 centre, double yaw_rad, double length_m, double width_m) {
  Landmark l;
  l.cls = ObjectClass::kBed;
  l.centroid = centre;
  l.yaw_rad = yaw_rad;
  l.length_m = length_m;
  l.width_m = width_m;
  return l;
}

Vec2 Rotate(const Vec2& v, double a) {
  return {std::cos(a) * v.x - std::sin(a) * v.y, std::sin(a) * v.x + std::cos(a) * v.y};
}

TEST(SemanticVisibility, FootprintCutByTheEdgeOfViewIsSeenAtItsVisibleCentroid) {
  // Half field of view 45 degrees: the left edge is the line y = x. A 2 m square centred on
  // (3, 3) is cut along its diagonal; the part inside (y <= x) is the triangle (2, 2), (4, 2),
  // (4, 4), centroid (10/3, 8/3). The right edge mirrors it.
  const SemanticMeasurementModel model = ModelWithHalfFov(M_PI / 4.0);
  const Pose2 origin{0.0, 0.0, 0.0};
  Vec2 c = model.VisibleCentroid(Box({3.0, 3.0}, 0.0, 2.0, 2.0), origin, 1.0, 0.0);
  EXPECT_NEAR(c.x, 10.0 / 3.0, 1e-9);
  EXPECT_NEAR(c.y, 8.0 / 3.0, 1e-9);
  c = model.VisibleCentroid(Box({3.0, -3.0}, 0.0, 2.0, 2.0), origin, 1.0, 0.0);
  EXPECT_NEAR(c.x, 10.0 / 3.0, 1e-9);
  EXPECT_NEAR(c.y, -8.0 / 3.0, 1e-9);

  // The same scene turned and shifted: the answer, in the base frame, does not change.
  const double a = 0.7;
  const Pose2 robot{1.5, -2.0, a};
  const Vec2 centre = Rotate({3.0, 3.0}, a) + robot.Position();
  c = model.VisibleCentroid(Box(centre, a, 2.0, 2.0), robot, std::cos(a), std::sin(a));
  EXPECT_NEAR(c.x, 10.0 / 3.0, 1e-9);
  EXPECT_NEAR(c.y, 8.0 / 3.0, 1e-9);

  // Wholly inside or wholly outside: the footprint's centroid.
  for (const Vec2 p : {Vec2{3.0, 0.5}, Vec2{-3.0, 0.0}, Vec2{0.0, 5.0}, Vec2{5.0, 0.0}}) {
    c = model.VisibleCentroid(Box(p, 0.3, 1.0, 0.5), origin, 1.0, 0.0);
    EXPECT_NEAR(c.x, p.x, 1e-12);
    EXPECT_NEAR(c.y, p.y, 1e-12);
  }
}

TEST(SemanticVisibility, AFootprintAroundOrBesideTheCameraIsSeenByItsPartAhead) {
  // Half field of view 45 degrees (|y| <= x), minimum depth 0.3 m (the presets').
  const SemanticMeasurementModel model = ModelWithHalfFov(M_PI / 4.0);
  ASSERT_DOUBLE_EQ(model.params().min_range_m, 0.3);
  const Pose2 origin{0.0, 0.0, 0.0};
  // The camera over a 4 m square (a robot under a table): the camera sees the trapezoid
  // 0.3 <= x <= 2, |y| <= x; sides 0.6 and 4 m, 1.7 m apart, centroid at x = 0.3 + 1.7 (0.6 +
  // 2 * 4) / (3 (0.6 + 4)), nearest point (0.3, 0).
  SemanticMeasurementModel::VisiblePart v =
      model.Visible(Box({0.0, 0.0}, 0.0, 4.0, 4.0), origin, 1.0, 0.0);
  EXPECT_NEAR(v.centroid.x, 0.3 + 1.7 * 8.6 / 13.8, 1e-9);
  EXPECT_NEAR(v.centroid.y, 0.0, 1e-9);
  EXPECT_NEAR(v.nearest_m, 0.3, 1e-9);
  // A 2 m x 0.9 m sofa beside the camera, its long side along y (x 0.2..1.1, y -0.2..1.8):
  // the camera stands inside its circumscribed circle, and its centroid (0.65, 0.8) lies
  // outside the view, 0.89 rad to the left. What the camera sees is 0.3 <= x <= 1.1,
  // -0.2 <= y <= x: area 0.72 m^2, centroid (0.54667 / 0.72, 0.20133 / 0.72), 0.35 rad left.
  const Landmark sofa = Box({0.65, 0.8}, M_PI / 2.0, 2.0, 0.9);
  v = model.Visible(sofa, origin, 1.0, 0.0);
  EXPECT_NEAR(v.centroid.x, (0.44366667 + 0.121 - 0.018) / 0.72, 1e-6);
  EXPECT_NEAR(v.centroid.y, 0.5 * (0.44366667 - 0.044 + 0.003) / 0.72, 1e-6);
  EXPECT_NEAR(v.nearest_m, 0.3, 1e-9);
  // The expected range lies half-way from the nearest point to the centroid.
  EXPECT_NEAR(model.ExpectedRange(v), 0.3 + 0.5 * (v.centroid.Norm() - 0.3), 1e-12);
  // A footprint wholly in view: its centroid, and its distance to the nearest corner or side.
  v = model.Visible(Box({3.0, 0.0}, 0.0, 1.0, 0.5), origin, 1.0, 0.0);
  EXPECT_NEAR(v.nearest_m, 2.5, 1e-12);
  v = model.Visible(Box({3.0, 1.0}, 0.0, 1.0, 0.5), origin, 1.0, 0.0);
  EXPECT_NEAR(v.nearest_m, std::hypot(2.5, 0.75), 1e-12);
}

TEST(SemanticVisibility, FootprintBeyondTheMaximumDepthIsSeenByItsNearPart) {
  // Maximum depth 4 m (the D435 presets), along the camera's axis. A 2 m x 1 m sofa centred
  // 4 m ahead spans depths 3..5 m: the camera sees its near half, centroid (3.5, 0).
  const SemanticMeasurementModel model = ModelWithHalfFov(M_PI / 4.0);
  ASSERT_DOUBLE_EQ(model.params().max_range_m, 4.0);
  const Pose2 origin{0.0, 0.0, 0.0};
  Vec2 c = model.VisibleCentroid(Box({4.0, 0.0}, 0.0, 2.0, 1.0), origin, 1.0, 0.0);
  EXPECT_NEAR(c.x, 3.5, 1e-9);
  EXPECT_NEAR(c.y, 0.0, 1e-9);
  // Depth is along the axis, not the distance: the same sofa 30 degrees to the left, at the
  // same depth, is cut at the same depth (x <= 4), not at 4 m from the camera.
  const double y = 4.0 * std::tan(M_PI / 6.0);
  c = model.VisibleCentroid(Box({4.0, y}, 0.0, 2.0, 1.0), origin, 1.0, 0.0);
  EXPECT_NEAR(c.x, 3.5, 1e-9);
  EXPECT_NEAR(c.y, y, 1e-9);
  // Cut by the depth and by the left edge (y = x) at once: the 2 m square centred on (3.5, 3.5)
  // keeps the triangle (2.5, 2.5), (4, 2.5), (4, 4), centroid (3.5, 3).
  c = model.VisibleCentroid(Box({3.5, 3.5}, 0.0, 2.0, 2.0), origin, 1.0, 0.0);
  EXPECT_NEAR(c.x, 3.5, 1e-9);
  EXPECT_NEAR(c.y, 3.0, 1e-9);
}

TEST(SemanticVisibility, AnObservationSeenAtAnotherHeadingIsJudgedInThatView) {
  // A look-around's observation carries the camera's heading when it saw it
  // (view_yaw_rad). Seen from a pose turned by that heading, with the view straight ahead,
  // the same object gives the same likelihood, cut by the same field of view.
  // A 2 m bed 3 m away, 0.4 rad left of the view's axis: its far end is out of the view.
  const double view = 1.1;
  const Pose2 x{0.2, -0.1, 0.05};
  const double at = x.yaw_rad + view + 0.4;
  const Landmark bed = Box({x.x + 3.0 * std::cos(at), x.y + 3.0 * std::sin(at)}, 0.3, 2.0, 0.9);
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(bed);
  const SemanticMeasurementModel model = ModelWithHalfFov(0.48, landmarks);
  const Pose2 turned{x.x, x.y, x.yaw_rad + view};
  const Vec2 seen =
      model.VisibleCentroid(bed, turned, std::cos(turned.yaw_rad), std::sin(turned.yaw_rad));
  ASSERT_GT(0.4 - std::atan2(seen.y, seen.x), 0.05);  // the cut moves the seen bearing
  for (const double bearing : {view + 0.2, view + 0.3, view + 0.45}) {
    SemanticObservation z;
    z.cls = bed.cls;
    z.range_m = 3.0;
    z.bearing_rad = bearing;
    z.view_yaw_rad = view;
    SemanticObservation straight = z;
    straight.bearing_rad = bearing - view;
    straight.view_yaw_rad = 0.0;
    EXPECT_NEAR(model.DetectionLogRatio(z, x, true, false),
                model.DetectionLogRatio(straight, turned, true, false), 1e-9);
    // Judged in the view of the current frame instead (view_yaw_rad 0), the bed would lie
    // wholly outside the field of view and be expected at its whole centroid: another value.
    SemanticObservation unturned = z;
    unturned.view_yaw_rad = 0.0;
    EXPECT_GT(std::abs(model.DetectionLogRatio(z, x, true, false) -
                       model.DetectionLogRatio(unturned, x, true, false)),
              1e-3);
  }
}

TEST(SemanticVisibility, ADetectionAtTheEdgeOfViewFavoursTheTrueHeading) {
  // A 2 m x 0.9 m bed half out of view on the left. The camera reports the bearing of what it
  // sees; the true heading must explain that better than the heading that would put the whole
  // bed's centroid on the reported bearing (what a point landmark model prefers).
  auto landmarks = std::make_shared<LandmarkMap>();
  const Landmark bed = Box({1.6, 1.2}, 0.0, 2.0, 0.9);
  landmarks->Add(bed);
  SemanticMeasurementParams p;
  const SemanticMeasurementModel model(landmarks, EmptyMap(), p);
  const Pose2 truth{0.0, 0.0, 0.0};
  const Vec2 seen =
      model.VisibleCentroid(landmarks->Container(ObjectClass::kBed).front(), truth, 1.0, 0.0);
  ASSERT_GT(std::atan2(bed.centroid.y, bed.centroid.x) - std::atan2(seen.y, seen.x), 0.08);
  SemanticObservation z;
  z.cls = ObjectClass::kBed;
  z.confidence = 0.9f;
  z.range_m = model.ExpectedRange(bed, seen.Norm());
  z.bearing_rad = std::atan2(seen.y, seen.x);
  const double centred_yaw = std::atan2(bed.centroid.y, bed.centroid.x) - z.bearing_rad;
  // Uncapped: the cap (max_log_ratio) would hide the difference.
  const double at_truth = model.DetectionLogRatio(z, truth, true, false);
  const double at_centred = model.DetectionLogRatio(z, Pose2{0.0, 0.0, centred_yaw}, true, false);
  EXPECT_GT(at_truth, at_centred + 0.1) << at_truth << " against " << at_centred;
}

// Frames of a generated world (`template_name`, seed 1) from `poses` random free poses, the
// d435_320x240 camera with perfect segmentation: calls fn(x, z, l, model) for every detection
// z of an object at pose x, l the object's true footprint as a landmark, model the measurement
// model with the camera's field of view.
template <typename Fn>
void ForEachPerfectDetection(const char* template_name, int poses, Fn fn) {
  GeneratorParams gp;
  gp.template_name = template_name;
  gp.seed = 1;
  const World world = GenerateWorld(gp);
  const RobotDescription robot;
  const PhysicsWorld physics(world, robot);
  RgbdCameraParams cp = RgbdCameraParamsFor(robot);
  cp.intrinsics = CameraPreset("d435_320x240");
  cp.segmentation.enabled = false;  // perfect segmentation
  RgbdCamera camera(world, cp);
  const SemanticMeasurementModel model =
      ModelWithHalfFov(std::atan(cp.intrinsics.cx / cp.intrinsics.fx));
  Rng pose_rng(21), rng(5);
  RgbdFrame frame;
  for (int n = 0; n < poses; ++n) {
    const Pose2 x = DrawFreePose(world, physics, pose_rng);
    camera.CaptureAt(x, 0.0, rng, &frame);
    for (const SemanticObservation& z : ExtractSemanticObservations(frame)) {
      if (z.truth_object_index < 0) continue;
      const Polygon box = ObjectFootprint(world.objects[z.truth_object_index]);
      ASSERT_EQ(box.size(), 4u);
      const Vec2 e1 = box[1] - box[0], e2 = box[2] - box[1];
      fn(x, z, Box((box[0] + box[2]) * 0.5, std::atan2(e1.y, e1.x), e1.Norm(), e2.Norm()), model);
    }
  }
}

TEST(SemanticVisibility, SimulatedCameraBearingsFollowTheVisiblePart) {
  // Frames of the paper building from random free poses, perfect segmentation: for every
  // detection of an object whose footprint the view's edge cuts, the bearing the camera
  // reports is nearer the visible part's centroid than the whole footprint's.
  std::vector<double> visible_error, centroid_error;
  ForEachPerfectDetection("paper", 250,
                          [&](const Pose2& x, const SemanticObservation& z, const Landmark& l,
                              const SemanticMeasurementModel& model) {
                            const double c = std::cos(x.yaw_rad), s = std::sin(x.yaw_rad);
                            const Vec2 d = l.centroid - x.Position();
                            const Vec2 whole{c * d.x + s * d.y, -s * d.x + c * d.y};
                            const Vec2 seen = model.VisibleCentroid(l, x, c, s);
                            if ((seen - whole).Norm() < 0.05) return;  // not cut by the edge
                            visible_error.push_back(std::abs(
                                NormalizeAngle(z.bearing_rad - std::atan2(seen.y, seen.x))));
                            centroid_error.push_back(std::abs(
                                NormalizeAngle(z.bearing_rad - std::atan2(whole.y, whole.x))));
                          });
  ASSERT_GE(visible_error.size(), 20u);
  double visible = 0.0, centroid = 0.0;
  for (size_t i = 0; i < visible_error.size(); ++i) {
    visible += visible_error[i];
    centroid += centroid_error[i];
  }
  visible /= static_cast<double>(visible_error.size());
  centroid /= static_cast<double>(centroid_error.size());
  RecordProperty("cut_detections", static_cast<int>(visible_error.size()));
  std::printf("%zu cut detections: mean bearing error %.3f rad (visible part), %.3f (centroid)\n",
              visible_error.size(), visible, centroid);
  EXPECT_LT(visible, 0.5 * centroid) << visible << " rad against " << centroid << " rad over "
                                     << visible_error.size() << " detections";
}

TEST(SemanticVisibility, SimulatedCameraRangesLieBetweenTheNearestPointAndTheCentroid) {
  // Frames of the paper building and of a generated hotel from random free poses, perfect
  // segmentation, the objects' true footprints as landmarks: the range the camera reports
  // (Eq. 10) against the model's expected range (half-way from the visible part's nearest
  // point to its centroid), and against the visible centroid less a quarter of the smaller
  // side (the bearing-free rule of the rings). Over all detections both are unbiased to a
  // few centimetres; for an object seen along its length (its visible part 0.7 m deep or
  // more: a sofa or a bed from one end) the centroid rule expects the object 0.2-0.3 m too
  // near, and misses by more than 0.7 m in one view in five on the hotel.
  for (const char* name : {"paper", "hotel"}) {
    std::vector<double> visible, centroid, deep_visible, deep_centroid;
    ForEachPerfectDetection(
        name, 600,
        [&](const Pose2& x, const SemanticObservation& z, const Landmark& l,
            const SemanticMeasurementModel& model) {
          const SemanticMeasurementModel::VisiblePart v =
              model.Visible(l, x, std::cos(x.yaw_rad), std::sin(x.yaw_rad));
          visible.push_back(z.range_m - model.ExpectedRange(v));
          centroid.push_back(z.range_m - model.ExpectedRange(l, v.centroid.Norm()));
          if (v.centroid.Norm() - v.nearest_m > 0.7) {
            deep_visible.push_back(visible.back());
            deep_centroid.push_back(centroid.back());
          }
        });
    ASSERT_GE(visible.size(), 300u) << name;
    ASSERT_GE(deep_visible.size(), 20u) << name;
    const auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    const auto beyond = [](const std::vector<double>& v, double m) {
      return static_cast<double>(
                 std::count_if(v.begin(), v.end(), [m](double e) { return std::abs(e) > m; })) /
             static_cast<double>(v.size());
    };
    std::printf(
        "%s: %zu detections, median residual %+.3f m (visible part) %+.3f m (centroid); "
        "%zu deep views %+.3f / %+.3f m, beyond 0.7 m %.3f / %.3f\n",
        name, visible.size(), median(visible), median(centroid), deep_visible.size(),
        median(deep_visible), median(deep_centroid), beyond(deep_visible, 0.7),
        beyond(deep_centroid, 0.7));
    EXPECT_LT(std::abs(median(visible)), 0.05) << name;
    EXPECT_LT(std::abs(median(deep_visible)), 0.15) << name;
    EXPECT_LT(median(deep_centroid), -0.15) << name;
    EXPECT_LE(beyond(visible, 0.7), beyond(centroid, 0.7)) << name;
    EXPECT_LT(beyond(deep_visible, 0.7), 0.05) << name;
  }
}

}  // namespace
}  // namespace semloc
