// Semantic-landmark global localization (issue 6): the paper's Algorithm 2 ring sampling
// (Eq. 11-13), the semantic+ switches, the semantic measurement model, the camera in the
// trial and the CLI's semantic methods.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "localization/amcl_filter.h"
#include "localization/amcl_map.h"
#include "localization/convergence.h"
#include "localization/landmark_map.h"
#include "localization/landmark_ring_proposal.h"
#include "localization/semantic_initialization.h"
#include "localization/semantic_localizer.h"
#include "localization/semantic_measurement_model.h"
#include "localization/semantic_params.h"
#include "robot/wander_controller.h"
#include "sim/rgbd_camera.h"
#include "sim/simulation.h"
#include "tests/test_util.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/rasterize.h"
#include "worlds/yaml_reader.h"

namespace semloc {
namespace {

// A 20 m x 20 m room: free inside, a wall of cells around it.
std::shared_ptr<const AmclMap> OpenRoomMap() {
  OccupancyGrid g(400, 400, 0.05, Pose2{0.0, 0.0, 0.0}, kCellFree);
  for (int i = 0; i < 400; ++i) {
    g.At(i, 0) = g.At(i, 399) = g.At(0, i) = g.At(399, i) = kCellOccupied;
  }
  return MakeAmclMap(std::move(g), 2.0);
}

Landmark MakeLandmark(ObjectClass cls, Vec2 c, double length_m = 0.8, double width_m = 0.8) {
  Landmark l;
  l.id = -1;
  l.cls = cls;
  l.centroid = c;
  l.length_m = length_m;
  l.width_m = width_m;
  l.observations = 10;
  l.confidence = 0.9;
  return l;
}

// The detection a camera at x makes of l as `model` expects it: the range of ExpectedRange
// and the bearing of the footprint's part inside the view (VisibleCentroid), which the
// simulated camera follows (semantic_visibility_test.cc).
SemanticObservation ObserveVisible(const SemanticMeasurementModel& model, const Pose2& x,
                                   const Landmark& l) {
  const Vec2 seen = model.VisibleCentroid(l, x, std::cos(x.yaw_rad), std::sin(x.yaw_rad));
  SemanticObservation z;
  z.cls = l.cls;
  z.confidence = 0.9f;
  z.range_m = model.ExpectedRange(l, seen.Norm());
  z.bearing_rad = std::atan2(seen.y, seen.x);
  return z;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double StdDev(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

TEST(SemanticParams, PaperDefaultsAndSemanticPlusSwitches) {
  const SemanticParams paper = PaperSemanticParams();
  // The paper's experiment: 6000 particles, 2000 uniform and 4000 from landmarks.
  EXPECT_EQ(std::lround(paper.epsilon * 6000), 4000);
  EXPECT_TRUE(paper.paper_ring);
  EXPECT_FALSE(paper.heading_from_bearing || paper.ring_agreement || paper.reject_blocked ||
               paper.measurement_model || paper.semantic_recovery || paper.ambiguity_guard ||
               paper.late_landmark_part || paper.initial_weights || paper.free_space_model);
  const SemanticParams plus = SemanticPlusParams();
  EXPECT_TRUE(plus.heading_from_bearing && plus.ring_agreement && plus.reject_blocked &&
              plus.measurement_model && plus.semantic_recovery && plus.ambiguity_guard &&
              plus.late_landmark_part && plus.initial_weights && plus.free_space_model);
  EXPECT_NO_THROW(CheckSemanticParams(paper, "code"));
  EXPECT_NO_THROW(CheckSemanticParams(plus, "code"));
}

TEST(SemanticParams, YamlBlockOverridesAndRejectsBadInput) {
  const YamlField ok = YamlField::LoadString(
      "semantic:\n  epsilon: 0.5\n  heading_from_bearing: true\n  measurement:\n"
      "    range_sigma_m: 0.2\n",
      "p.yaml");
  const SemanticParams p = ParseSemanticParams(ok["semantic"], PaperSemanticParams());
  EXPECT_DOUBLE_EQ(p.epsilon, 0.5);
  EXPECT_TRUE(p.heading_from_bearing);
  EXPECT_DOUBLE_EQ(p.measurement.range_sigma_m, 0.2);
  EXPECT_DOUBLE_EQ(p.ring_sigma_m, PaperSemanticParams().ring_sigma_m);

  const auto message = [](const std::string& text) {
    try {
      const YamlField f = YamlField::LoadString(text, "p.yaml");
      ParseSemanticParams(f["semantic"], SemanticParams{});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string range = message("semantic:\n  epsilon: 1.5\n");
  EXPECT_NE(range.find("p.yaml:2:"), std::string::npos) << range;
  EXPECT_NE(range.find("epsilon"), std::string::npos) << range;
  EXPECT_NE(message("semantic:\n  epsilom: 0.5\n").find("epsilom"), std::string::npos);
  EXPECT_NE(message("semantic:\n  measurement: {clutter_weight: 0}\n").find("clutter_weight"),
            std::string::npos);
  // rival_min_weight 0 turns rival tracking off; above 1 is nonsense.
  EXPECT_EQ(message("semantic:\n  rival_min_weight: 0\n"), "");
  EXPECT_NE(message("semantic:\n  rival_min_weight: 1.5\n").find("rival_min_weight"),
            std::string::npos);
  EXPECT_NE(message("semantic:\n  measurement: {min_range_m: 5}\n").find("min_range_m"),
            std::string::npos);
  // The AMCL reader skips the semantic block of the same file.
  EXPECT_NO_THROW(ParseAmclParams("max_particles: 3000\nsemantic:\n  epsilon: 0.5\n", "p.yaml"));
}

TEST(SemanticRingSampling, RadiusMeanAndSpreadFollowEq12) {
  const auto map = OpenRoomMap();
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(MakeLandmark(ObjectClass::kTable, {10.0, 10.0}));
  SemanticParams params = PaperSemanticParams();
  params.ring_sigma_m = 0.2;
  LandmarkRingProposal proposal(landmarks, map, params);
  SemanticObservation z;
  z.cls = ObjectClass::kTable;
  z.range_m = 3.0;
  z.bearing_rad = 0.4;
  proposal.SetObservations(std::vector<SemanticObservation>{z});
  ASSERT_EQ(proposal.PairCount(), 1u);

  Rng rng(7, 1);
  std::vector<double> radius, cos_yaw, sin_yaw;
  for (int i = 0; i < 20000; ++i) {
    const Pose2 p = *proposal.SamplePair(0, rng);
    radius.push_back(std::hypot(p.x - 10.0, p.y - 10.0));
    cos_yaw.push_back(std::cos(p.yaw_rad));
    sin_yaw.push_back(std::sin(p.yaw_rad));
  }
  // r + delta, delta ~ N(0, sigma) on (-3 sigma, 3 sigma): mean r, sd 0.9865 sigma.
  EXPECT_NEAR(Mean(radius), 3.0, 0.01);
  EXPECT_NEAR(StdDev(radius), 0.9865 * 0.2, 0.01);
  for (double r : radius) ASSERT_LT(std::abs(r - 3.0), 3.0 * 0.2 + 1e-9);
  // Algorithm 2 lines 11-12: heading uniform (mean resultant length near 0).
  EXPECT_LT(std::hypot(Mean(cos_yaw), Mean(sin_yaw)), 0.03);
}

TEST(SemanticRingSampling, HeadingFromBearingPointsTheCameraAtTheLandmark) {
  const auto map = OpenRoomMap();
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(MakeLandmark(ObjectClass::kSofa, {8.0, 12.0}));
  SemanticParams params = SemanticPlusParams();
  params.heading_sigma_rad = 0.05;
  LandmarkRingProposal proposal(landmarks, map, params);
  SemanticObservation z;
  z.cls = ObjectClass::kSofa;
  z.range_m = 2.0;
  z.bearing_rad = -0.3;
  proposal.SetObservations(std::vector<SemanticObservation>{z});
  Rng rng(3, 9);
  std::vector<double> bearing_error, radius;
  for (int i = 0; i < 5000; ++i) {
    const Pose2 p = *proposal.SamplePair(0, rng);
    // Eq. 9: the landmark's bearing seen from the sample must be the observed one.
    const double b = NormalizeAngle(std::atan2(12.0 - p.y, 8.0 - p.x) - p.yaw_rad);
    bearing_error.push_back(NormalizeAngle(b - z.bearing_rad));
    radius.push_back(std::hypot(p.x - 8.0, p.y - 12.0));
  }
  EXPECT_NEAR(Mean(bearing_error), 0.0, 0.005);
  EXPECT_NEAR(StdDev(bearing_error), 0.05, 0.005);
  // semantic+ rings are about the centroid: the observed (visible-surface) range plus the
  // offset of the measurement model, 0.25 * 0.8 m.
  EXPECT_NEAR(Mean(radius), 2.0 + 0.2, 0.01);
}

TEST(SemanticInitialization, TwoLandmarksPinDownTheTruePose) {
  const auto map = OpenRoomMap();
  auto landmarks = std::make_shared<LandmarkMap>();
  // Both in view of the truth (0.48 rad either side): the table at -0.37 rad, the sofa's
  // centroid at +0.39 rad with its far end beyond the view's edge.
  const Landmark table = MakeLandmark(ObjectClass::kTable, {12.0, 9.8});
  const Landmark sofa = MakeLandmark(ObjectClass::kSofa, {11.8, 12.3}, 2.0, 0.9);
  landmarks->Add(table);
  landmarks->Add(sofa);
  landmarks->Add(MakeLandmark(ObjectClass::kChair, {4.0, 4.0}));
  const Pose2 truth{9.0, 10.0, 0.3};
  const SemanticParams params = SemanticPlusParams();
  LandmarkRingProposal plus(landmarks, map, params);
  const SemanticMeasurementModel& model = plus.model();
  const std::vector<SemanticObservation> frame = {ObserveVisible(model, truth, table),
                                                  ObserveVisible(model, truth, sofa)};

  const auto near_truth = [&](const SemanticInitialization& init) {
    int n = 0;
    for (int i = 0; i < init.landmark_count; ++i) {
      const Pose2& p = init.poses[static_cast<size_t>(i)];
      n += PositionError(p, truth) < 0.4 && YawError(p, truth) < 0.25;
    }
    return static_cast<double>(n) / init.landmark_count;
  };
  // (a) + (b): the draws concentrate where both rings meet with both bearings right (0.43 of
  // them here; 0.55 with one frame's measured noise, 0.18 m / 0.04 rad).
  plus.SetObservations(frame);
  Rng rng(11, 2);
  const SemanticInitialization init = SampleInitialBelief(plus, *map, 3000, 2.0 / 3.0, rng);
  EXPECT_EQ(init.landmark_count, 2000);
  EXPECT_EQ(init.uniform_count, 1000);
  EXPECT_FALSE(init.fallback_uniform);
  EXPECT_GT(near_truth(init), 0.35);

  // The paper's Algorithm 2: whole rings, uniform headings; few particles near the truth.
  LandmarkRingProposal paper(landmarks, map, PaperSemanticParams());
  paper.SetObservations(frame);
  const SemanticInitialization paper_init = SampleInitialBelief(paper, *map, 3000, 2.0 / 3.0, rng);
  EXPECT_LT(near_truth(paper_init), 0.05);

  // The measurement model scores the truth above the other ring intersection (the mirror).
  Pose2 mirror = truth;
  mirror.yaw_rad += M_PI;
  EXPECT_GT(model.FrameLogLikelihood(frame, truth), model.FrameLogLikelihood(frame, mirror) + 2.0);
  EXPECT_EQ(model.SupportingDetections(frame, truth, 1.1), 2);
}

TEST(SemanticInitialization, DynamicClassesAndUnknownLabelsAreIgnored) {
  const auto map = OpenRoomMap();
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(MakeLandmark(ObjectClass::kTable, {5.0, 5.0}));
  landmarks->Add(MakeLandmark(ObjectClass::kTable, {15.0, 5.0}));
  LandmarkRingProposal proposal(landmarks, map, PaperSemanticParams());
  SemanticObservation person, tv, table;
  person.cls = ObjectClass::kPerson;  // dynamic: never a landmark
  tv.cls = ObjectClass::kTv;          // a label the map does not hold
  table.cls = ObjectClass::kTable;
  person.range_m = tv.range_m = table.range_m = 2.0;
  proposal.SetObservations(std::vector<SemanticObservation>{person, tv});
  EXPECT_EQ(proposal.PairCount(), 0u);
  Rng rng(5, 5);
  EXPECT_TRUE(SampleInitialBelief(proposal, *map, 100, 0.5, rng).fallback_uniform);
  // With a table in view: one pair per table, nothing for the others.
  proposal.SetObservations(std::vector<SemanticObservation>{person, table, tv});
  EXPECT_EQ(proposal.PairCount(), 2u);
  EXPECT_EQ(proposal.observations().size(), 1u);
  // The measurement model gives a person or an unknown label no weight at all.
  const SemanticMeasurementModel model(landmarks, map, SemanticMeasurementParams{});
  const Pose2 x{5.0, 3.0, M_PI / 2};
  const std::vector<SemanticObservation> none;
  EXPECT_DOUBLE_EQ(model.FrameLogLikelihood(std::vector<SemanticObservation>{person, tv}, x),
                   model.FrameLogLikelihood(none, x));
}

TEST(SemanticInitialization, NoLandmarkInViewFallsBackToUniform) {
  const auto map = OpenRoomMap();
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(MakeLandmark(ObjectClass::kTable, {5.0, 5.0}));
  LandmarkRingProposal proposal(landmarks, map, PaperSemanticParams());
  proposal.SetObservations(std::vector<SemanticObservation>{});
  Rng rng(2, 3);
  const SemanticInitialization init = SampleInitialBelief(proposal, *map, 6000, 2.0 / 3.0, rng);
  EXPECT_TRUE(init.fallback_uniform);
  EXPECT_EQ(init.landmark_count, 0);
  ASSERT_EQ(init.poses.size(), 6000u);
  // Uniform over the 19.9 m x 19.9 m of free space: mean at the centre, sd 19.9 / sqrt(12).
  std::vector<double> xs, ys;
  for (const Pose2& p : init.poses) {
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  EXPECT_NEAR(Mean(xs), 10.0, 0.3);
  EXPECT_NEAR(Mean(ys), 10.0, 0.3);
  EXPECT_NEAR(StdDev(xs), 19.9 / std::sqrt(12.0), 0.2);
  // The same seed gives the same belief.
  Rng again(2, 3);
  const SemanticInitialization same = SampleInitialBelief(proposal, *map, 6000, 2.0 / 3.0, again);
  EXPECT_EQ(same.poses.front().x, init.poses.front().x);
  EXPECT_EQ(same.poses.back().yaw_rad, init.poses.back().yaw_rad);
}

TEST(SemanticRingSampling, RejectsSamplesInObstaclesAndBehindWalls) {
  // A wall at x = 10 between the landmark (x = 11) and half of its ring.
  OccupancyGrid g(400, 400, 0.05, Pose2{0.0, 0.0, 0.0}, kCellFree);
  for (int y = 0; y < 400; ++y) g.At(200, y) = g.At(201, y) = kCellOccupied;
  const auto map = MakeAmclMap(std::move(g), 2.0);
  auto landmarks = std::make_shared<LandmarkMap>();
  landmarks->Add(MakeLandmark(ObjectClass::kCabinet, {11.0, 10.0}, 0.5, 0.5));
  SemanticParams params = SemanticPlusParams();
  LandmarkRingProposal proposal(landmarks, map, params);
  SemanticObservation z;
  z.cls = ObjectClass::kCabinet;
  z.range_m = 2.0;
  proposal.SetObservations(std::vector<SemanticObservation>{z});
  Rng rng(4, 4);
  int kept = 0;
  for (int i = 0; i < 2000; ++i) {
    if (const auto p = proposal.SamplePair(0, rng)) {
      ++kept;
      ASSERT_GT(p->x, 10.05 + params.clearance_m - 1e-6) << "behind the wall or in it";
    }
  }
  EXPECT_GT(kept, 1900);
}

// The paper world with ground-truth maps: the grid rasterized at the lidar's height and the
// landmarks at the objects' footprints.
struct PaperWorldFixture {
  World world;
  std::shared_ptr<const AmclMap> map;
  std::shared_ptr<LandmarkMap> landmarks = std::make_shared<LandmarkMap>();
  PaperWorldFixture() {
    GeneratorParams gp;
    gp.template_name = "paper";
    gp.seed = 1;
    world = GenerateWorld(gp);
    map = MakeAmclMap(RasterizeWorld(world), 2.0);
    *landmarks = LandmarksFromWorld(world);
  }
};

// Tracks from a known start, carries the robot to another room and expects (e) to find it.
void ExpectKidnappedRobotRecovers(SemanticParams params) {
  PaperWorldFixture fx;
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  RgbdCameraParams cam = RgbdCameraParamsFor(sp.robot);
  cam.intrinsics = CameraPreset("d435_320x240");
  RgbdCamera camera(fx.world, cam);
  Rng camera_rng(21, 1);
  RgbdFrame frame;
  WanderParams wp;
  wp.seed = 21;

  AmclParams ap;
  ap.max_particles = 2000;
  ap.recovery_alpha_slow = 0.001;
  ap.recovery_alpha_fast = 0.1;
  Amcl filter(fx.map, ap, 21);
  params.semantic_recovery = true;  // (e), with (d) to tell the similar rooms apart
  params.measurement_model = true;
  SemanticLocalizer localizer(fx.landmarks, fx.map, params, 21);

  // The robot tracks from a known start, then is carried to another room: a second
  // simulation whose odometry continues the first one's (the wheels never knew).
  const Pose2 start{3.0, 4.5, 0.5}, carried_to{8.5, 9.5, 2.5};
  ASSERT_GE(RoomContaining(fx.world, start.Position()), 0);
  ASSERT_NE(RoomContaining(fx.world, carried_to.Position()),
            RoomContaining(fx.world, start.Position()));
  auto sim = std::make_unique<Simulation>(fx.world, sp, start, 21);
  sim->SetController(std::make_unique<WanderController>(sp.robot, wp));
  Pose2 odom_base;  // odometry at the kidnapping
  localizer.Attach(filter, [&] {
    camera.Capture(sim->physics(), sim->TimeS(), camera_rng, &frame);
    return ExtractSemanticObservations(frame);
  });
  filter.InitializeGaussian(start, 0.1, 0.05);
  int updates = 0, recovered_at = -1;
  bool kidnapped = false;
  double max_injection = 0.0;
  while (updates < 300 && sim->TimeS() < 500.0) {
    if (!sim->Step()) continue;
    OdometryReading odom = sim->OdometryNow();
    odom.pose = odom_base.Compose(odom.pose);
    if (!filter.Update(odom, sim->LastScan())) continue;
    ++updates;
    const bool right = PositionError(filter.estimate(), sim->TruePose()) < 0.5 &&
                       YawError(filter.estimate(), sim->TruePose()) < 0.35;
    if (!kidnapped) {
      ASSERT_TRUE(right || updates < 5) << "tracking lost before the kidnapping";
      if (updates == 40) {
        kidnapped = true;
        odom_base = odom.pose;
        sim = std::make_unique<Simulation>(fx.world, sp, carried_to, 22);
        sim->SetController(std::make_unique<WanderController>(sp.robot, wp));
      }
      continue;
    }
    max_injection = std::max(max_injection, filter.injection_probability());
    if (right && recovered_at < 0) recovered_at = updates;
    if (!right) recovered_at = -1;
    if (recovered_at > 0 && updates - recovered_at >= 15) break;
  }
  EXPECT_GT(max_injection, 0.1) << "Augmented MCL must notice the kidnapping";
  EXPECT_GT(localizer.stats().frames, 0);
  ASSERT_GT(recovered_at, 0) << "not recovered in " << updates << " updates";
  EXPECT_LT(PositionError(filter.estimate(), sim->TruePose()), 0.5);
}

TEST(SemanticRecovery, KidnappedRobotRecoversWithSemanticInjection) {
  ExpectKidnappedRobotRecovers(SemanticParams{});  // the book's injection rule
}

TEST(SemanticRecovery, KidnappedRobotRecoversWithSemanticPlusInjectionRule) {
  // semantic+'s rule: w_avg relative to the scan's perfect fit.
  const SemanticParams plus = SemanticPlusParams();
  ASSERT_TRUE(plus.recovery_relative_fit);
  SemanticParams params;
  params.recovery_relative_fit = plus.recovery_relative_fit;
  ExpectKidnappedRobotRecovers(params);
}

TEST(SemanticLocalizeCli, SemanticMethodNeedsTheLandmarkMap) {
  testing::TempDir dir("semcli");
  const std::string world = dir.File("w.yaml");
  ASSERT_EQ(testing::RunCli("world generate --template paper --seed 1 -o " + world).exit_code, 0);
  ASSERT_EQ(testing::RunCli("world rasterize " + world + " -o " + dir.File("grid")).exit_code, 0);
  const testing::CliResult r =
      testing::RunCli("localize --world " + world + " --map " + dir.File("grid") +
                      " --method semantic --report " + dir.File("r.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("semantic.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("r.json")));
  const testing::CliResult bad =
      testing::RunCli("localize --world " + world + " --map " + dir.File("grid") +
                      " --method semantik --report " + dir.File("r.json"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("semantik"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace semloc
