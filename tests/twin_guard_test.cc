// Honesty under ambiguity (issue 6, switch f): the landmark map's rigid self-similarities
// (localization/landmark_symmetry.h) and the twin guard of semantic+ that keeps them as
// hypotheses beside the filter (localization/semantic_localizer.h); and on the same drawn halls,
// the free-space test inside the filter (switch i).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/landmark_map.h"
#include "localization/landmark_symmetry.h"
#include "localization/semantic_localizer.h"
#include "localization/semantic_params.h"
#include "sim/experiment.h"
#include "sim/lidar.h"
#include "sim/localization_trial.h"
#include "sim/rgbd_camera.h"
#include "sim/semantic_map_builder.h"
#include "tests/amcl_test_support.h"
#include "worlds/generator.h"
#include "worlds/random.h"

namespace semloc {
namespace {

// One room's furniture in its own frame: a table between two chairs, a sofa against the
// back wall and a cabinet on the side wall.
struct Piece {
  ObjectClass cls;
  Vec2 at;
};
std::vector<Piece> RoomFurniture() {
  return {{ObjectClass::kTable, {3.0, 3.0}},
          {ObjectClass::kChair, {3.0, 2.2}},
          {ObjectClass::kChair, {3.0, 3.8}},
          {ObjectClass::kSofa, {2.0, 5.4}},
          {ObjectClass::kCabinet, {0.4, 3.2}}};
}

// The paper's building: two rooms side by side, and the two across the corridor turned by
// pi. Room frames as poses of the map.
std::vector<Pose2> RoomFrames() {
  return {{0.0, 0.0, 0.0}, {6.0, 0.0, 0.0}, {6.0, 14.0, M_PI}, {12.0, 14.0, M_PI}};
}

// The rooms' landmarks with centroid errors of a built map (sigma noise_m, seeded); `vary`
// moves the sofa and swaps the cabinet's class from room to room.
LandmarkMap Building(double noise_m, bool vary, uint64_t seed) {
  Rng rng(seed, 0x7e1);
  LandmarkMap map;
  const std::vector<Pose2> frames = RoomFrames();
  const ObjectClass solid[] = {ObjectClass::kCabinet, ObjectClass::kWardrobe, ObjectClass::kTv,
                               ObjectClass::kPlant};
  for (size_t r = 0; r < frames.size(); ++r) {
    for (Piece p : RoomFurniture()) {
      if (vary && p.cls == ObjectClass::kSofa) p.at.x += 0.9 * static_cast<double>(r);
      if (vary && p.cls == ObjectClass::kCabinet) p.cls = solid[r];
      Landmark l;
      l.id = -1;
      l.cls = p.cls;
      const Vec2 c = frames[r].Transform(p.at);
      l.centroid = {c.x + rng.Normal(0.0, noise_m), c.y + rng.Normal(0.0, noise_m)};
      l.length_m = l.width_m = 0.6;
      map.Add(l);
    }
  }
  return map;
}

TEST(LandmarkSymmetry, InversePoseUndoesTheTransform) {
  const Pose2 t{3.0, -2.0, 2.5}, p{1.0, 4.0, -0.7};
  const Pose2 back = InversePose(t).Compose(t.Compose(p));
  EXPECT_NEAR(back.x, p.x, 1e-12);
  EXPECT_NEAR(back.y, p.y, 1e-12);
  EXPECT_NEAR(NormalizeAngle(back.yaw_rad - p.yaw_rad), 0.0, 1e-12);
}

TEST(LandmarkSymmetry, FindsEveryCopyOfARoomInABuildingOfIdenticalRooms) {
  const std::vector<Pose2> frames = RoomFrames();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LandmarkSymmetries sym(Building(0.08, false, seed));
    for (size_t from = 0; from < frames.size(); ++from) {
      const Pose2 x = frames[from].Compose({2.5, 2.5, 0.3});  // a pose inside room `from`
      for (size_t to = 0; to < frames.size(); ++to) {
        if (to == from) continue;
        // The analytic twin: x carried from room `from` into room `to`.
        const Pose2 truth = frames[to].Compose(InversePose(frames[from]).Compose(x));
        double best_m = 1e9, best_rad = 1e9;
        for (const Pose2& found : sym.transforms()) {
          const std::optional<Pose2> t = sym.FitAt(found, x.Position());
          if (!t) continue;
          const Pose2 twin = t->Compose(x);
          if (PositionError(twin, truth) < best_m) {
            best_m = PositionError(twin, truth);
            best_rad = YawError(twin, truth);
          }
        }
        // Within the guard's refinement window (semantic_localizer.cc: +-0.3 m, +-0.12 rad).
        EXPECT_LT(best_m, 0.3) << "seed " << seed << ", room " << from << " -> " << to;
        EXPECT_LT(best_rad, 0.12) << "seed " << seed << ", room " << from << " -> " << to;
      }
      // And nothing else: every transform that holds at x puts it in a copy of its room.
      for (const Pose2& found : sym.transforms()) {
        const std::optional<Pose2> t = sym.FitAt(found, x.Position());
        if (!t) continue;
        double nearest = PositionError(t->Compose(x), x);
        for (size_t to = 0; to < frames.size(); ++to) {
          const Pose2 copy = frames[to].Compose(InversePose(frames[from]).Compose(x));
          nearest = std::min(nearest, PositionError(t->Compose(x), copy));
        }
        EXPECT_LT(nearest, 0.3) << "seed " << seed << ": a twin in no copy of room " << from;
      }
    }
  }
}

TEST(LandmarkSymmetry, RoomsThatDifferHaveNoTwin) {
  const LandmarkSymmetries sym(Building(0.08, true, 3));
  for (const Pose2& frame : RoomFrames()) {
    const Pose2 x = frame.Compose({2.5, 2.5, 0.3});
    for (const Pose2& t : sym.transforms()) {
      if (PositionError(t.Compose(x), x) < 1.5) continue;  // the room's own symmetries
      EXPECT_FALSE(sym.HoldsAt(t, x.Position()))
          << "twin at " << t.Compose(x).x << ", " << t.Compose(x).y;
    }
  }
}

// The paper world with four identical rooms (similarity 1.0): the lidar and the camera see
// the same in all four (the two across the corridor are turned by pi; the building is its
// own 180-degree twin but for one corridor end). Plain AMCL converges on a wrong room in
// most trials (43 of 60 measured, `semloc experiment`); semantic+ with the twin guard must
// not (1 of 60).
TEST(TwinGuard, IdenticalRoomsAreNotReportedAsLocalized) {
  GeneratorParams gp;
  gp.template_name = "paper";
  gp.seed = 1;
  gp.similarity = 1.0;
  const World world = GenerateWorld(gp);
  // The map as `semloc map build` makes it (scan-matched poses): on a raster of the world the
  // four copies are exact and AMCL stays multimodal by itself; on a built map their small
  // differences break the tie at random, which is the trap.
  SemanticMapBuildParams mp;
  mp.seed = 1;
  SemanticMapBuildResult built = BuildSemanticMap(world, mp);
  const auto map = MakeAmclMap(std::move(built.grid), 2.0);
  const auto landmarks = std::make_shared<const LandmarkMap>(std::move(built.landmarks));
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  RgbdCameraParams cam = RgbdCameraParamsFor(sp.robot);
  cam.intrinsics = CameraPreset("d435_320x240");
  // The paper reproduction's baseline: ROBOTIS's ROS 1 amcl.launch for the TurtleBot3.
  AmclParams ap =
      LoadAmclParams(std::string(SEMLOC_SOURCE_DIR) + "/params/turtlebot3_ros1_amcl.yaml");
  ap.max_particles = 2000;
  AmclParams plus = ap;  // semantic recovery (e) runs on Augmented MCL's rates
  plus.recovery_alpha_slow = 0.001;
  plus.recovery_alpha_fast = 0.1;
  TrialParams tp;
  tp.max_iterations = 200;

  const int kTrials = 10;
  int amcl_wrong = 0, plus_wrong = 0, plus_twins = 0, updates_with_twins = 0;
  int frames_with_detections = 0;
  for (int i = 0; i < kTrials; ++i) {
    const uint64_t seed = TrialSeed(1, i);
    const Pose2 start = TrialStartPose(world, sp, seed, i);
    LocalizationTrial amcl(world, map, sp, ap, start, seed, tp);
    const TrialResult a = amcl.Run();
    if (a.summary.converged && !a.summary.success) ++amcl_wrong;
    // The trace: plain AMCL reports its own Max_weight, holds no twins and, with the
    // TurtleBot3's recovery off, never injects.
    ASSERT_EQ(a.trace.size(), a.summary.max_weight.size());
    for (size_t k = 0; k < a.trace.size(); ++k) {
      EXPECT_EQ(a.trace.filter_max_weight[k], a.summary.max_weight[k]);
      EXPECT_EQ(a.trace.open_twins[k], 0);
      EXPECT_EQ(a.trace.injection_probability[k], 0.0);
      EXPECT_GE(a.trace.clusters[k], 1);
      // No camera: w_avg is the laser's, and no frame is taken.
      EXPECT_TRUE(std::isfinite(a.trace.log_w_avg[k]));
      EXPECT_EQ(a.trace.log_w_avg[k], a.trace.log_w_avg_laser[k]);
      EXPECT_EQ(a.trace.detections[k], 0);
    }

    LocalizationTrial t(world, map, sp, plus, start, seed, tp);
    auto localizer =
        std::make_shared<SemanticLocalizer>(landmarks, map, SemanticPlusParams(), seed ^ 0x5e4a);
    t.SetSemanticLocalizer(localizer, cam);
    const TrialResult r = t.Run();
    if (r.summary.converged && !r.summary.success) ++plus_wrong;
    plus_twins += localizer->stats().twins_found;
    // The guard's open twins keep the reported Max_weight below the filter's own; with none
    // open only the estimate's hysteresis can, within its margin.
    ASSERT_EQ(r.trace.size(), r.summary.max_weight.size());
    for (size_t k = 0; k < r.trace.size(); ++k) {
      const double reported = r.summary.max_weight[k], own = r.trace.filter_max_weight[k];
      if (r.trace.open_twins[k] == 0) {
        // The estimate is the heaviest cluster or, held by the hysteresis, one that the
        // heaviest outweighs by at most twin_switch_log_ratio.
        EXPECT_LE(reported, own);
        EXPECT_GE(reported, own * std::exp(-SemanticPlusParams().twin_switch_log_ratio) - 1e-12);
      } else {
        EXPECT_LT(reported, own);
        ++updates_with_twins;
      }
      EXPECT_GE(r.trace.injection_probability[k], 0.0);
      EXPECT_LE(r.trace.injection_probability[k], 1.0);
      // The camera's term is relative to the best a frame could score (<= 0 at every
      // particle), so it can only lower w_avg below the laser's part.
      EXPECT_LE(r.trace.log_w_avg[k], r.trace.log_w_avg_laser[k] + 1e-6);
      EXPECT_GE(r.trace.detections[k], 0);
      frames_with_detections += r.trace.detections[k] > 0;
    }
  }
  EXPECT_GE(amcl_wrong, 3) << "the identical rooms must fool plain AMCL";
  EXPECT_GT(plus_twins, 2 * kTrials) << "most trials must open the three twins of a room";
  EXPECT_GT(updates_with_twins, kTrials * 20) << "identical rooms hold twins open for long";
  EXPECT_LE(plus_wrong, 1);
  EXPECT_GT(frames_with_detections, kTrials) << "the rooms' furniture is seen at updates";
}

// An 8 m x 2 m hall, its own image under a half turn about its centre (4, 1): a robot at
// (2, 1) facing +x and one at (6, 1) facing -x see the same scan.
std::shared_ptr<const AmclMap> SymmetricHall() {
  OccupancyGrid g(200, 80, 0.05, Pose2{-1.0, -1.0, 0.0}, kCellUnknown);
  for (int y = 20; y < 60; ++y) {
    for (int x = 20; x < 180; ++x) g.At(x, y) = kCellFree;
  }
  for (int x = 19; x <= 180; ++x) g.At(x, 19) = g.At(x, 60) = kCellOccupied;
  for (int y = 19; y <= 60; ++y) g.At(19, y) = g.At(180, y) = kCellOccupied;
  return MakeAmclMap(std::move(g), 2.0);
}

// n poses scattered about p as one compact particle cluster (0.05 m, 0.02 rad).
void AppendAround(const Pose2& p, int n, Rng& rng, std::vector<Pose2>* out) {
  for (int i = 0; i < n; ++i) {
    out->push_back({p.x + rng.Normal(0.0, 0.05), p.y + rng.Normal(0.0, 0.05),
                    p.yaw_rad + rng.Normal(0.0, 0.02)});
  }
}

// The belief holds two clusters, 70 % at the truth and 30 % at its image, then resampling
// thins the second out: with rival tracking the guard remembers it and Max_weight stays at
// the estimate's share, since nothing seen since tells the two apart; without, the filter
// reports certainty. The hall is its own half turn, which grid twins find in the map alone;
// they are off unless asked for, so that the rival memory is measured by itself.
double ReportedAfterThinning(double rival_min_weight, int* rivals, bool grid_twins = false) {
  const auto map = SymmetricHall();
  AmclParams ap;
  ap.max_particles = 2000;
  Amcl filter(map, ap, 3);
  SemanticParams sp = SemanticPlusParams();
  sp.rival_min_weight = rival_min_weight;
  sp.grid_twins = grid_twins;
  SemanticLocalizer localizer(std::make_shared<const LandmarkMap>(), map, sp, 5);
  localizer.Attach(filter, [] { return std::vector<SemanticObservation>{}; });
  const Pose2 truth{2.0, 1.0, 0.0}, image{6.0, 1.0, M_PI};
  Rng rng(7);
  std::vector<Pose2> poses;
  AppendAround(truth, 1400, rng, &poses);
  AppendAround(image, 600, rng, &poses);
  filter.SetParticles(poses);
  amcl_testing::ScanSpec spec;
  const OdometryReading odom{0.0, Pose2{}, 0.0, 0.0};
  auto update = [&] {
    filter.ForceUpdate();
    filter.Update(odom, amcl_testing::SimulateScan(map->grid, truth, spec, rng));
    localizer.AfterUpdate(filter);
  };
  update();
  EXPECT_NEAR(filter.max_weight(), 0.7, 0.05);
  poses.clear();
  AppendAround(truth, 2000, rng, &poses);
  filter.SetParticles(poses);
  for (int i = 0; i < 3; ++i) update();
  EXPECT_GT(filter.max_weight(), 0.99);
  *rivals = localizer.stats().twins_found;
  if (*rivals > 0) {
    const std::vector<Pose2> twins = localizer.TwinPoses(filter.estimate());
    EXPECT_EQ(twins.size(), 1u);
    if (!twins.empty()) {
      EXPECT_LT(PositionError(twins.front(), image), 0.3);
    }
  }
  return localizer.ReportedMaxWeight(filter);
}

// Marks the cells whose centres lie inside the box (metres) free.
void Carve(double x0, double y0, double x1, double y1, OccupancyGrid* g) {
  for (int y = 0; y < g->height; ++y) {
    for (int x = 0; x < g->width; ++x) {
      const Vec2 c = g->CellCentre(x, y);
      if (c.x > x0 && c.x < x1 && c.y > y0 && c.y < y1) g->At(x, y) = kCellFree;
    }
  }
}

// One cell of wall around the free space: every unknown cell next to a free one.
void WallAround(OccupancyGrid* g) {
  OccupancyGrid walled = *g;
  for (int y = 1; y + 1 < g->height; ++y) {
    for (int x = 1; x + 1 < g->width; ++x) {
      if (g->At(x, y) != kCellUnknown) continue;
      for (int d = 0; d < 4; ++d) {
        const int nx = x + (d == 0) - (d == 1), ny = y + (d == 2) - (d == 3);
        if (g->At(nx, ny) == kCellFree) walled.At(x, y) = kCellOccupied;
      }
    }
  }
  *g = std::move(walled);
}

// Two identical L m x 2 m halls (L = hall_length_m, 12 m unless said), one above the other
// (10 m apart), with the same three landmarks near their right ends: a translation by (0, 10)
// is a landmark symmetry there. The lower hall opens at its left end into a 6 m x 6 m room;
// the upper one ends in a wall. A robot driving from the room along the lower hall, 0.25 m
// per update, meets the symmetry near the landmarks; with a history that reaches back to the
// room the twin in the upper hall is scored on the room it came from and told apart, without
// it the twin is as likely as the truth.
struct HallRun {
  int twins_found = 0, told_apart = 0;
  double reported_max_weight = 0.0;
};

HallRun DriveOutOfTheRoom(int history_updates, double hall_length_m = 12.0) {
  // Unknown around, as a built map is: free inside, one cell of wall around the free space.
  const double l = hall_length_m;
  OccupancyGrid g(static_cast<int>(std::lround((l + 8.0) / 0.05)), 280, 0.05,
                  Pose2{-7.0, -1.0, 0.0}, kCellUnknown);
  Carve(-6.0, 0.0, 0.1, 6.0, &g);  // the room
  Carve(0.0, 0.0, l, 2.0, &g);     // the lower hall
  Carve(0.0, 10.0, l, 12.0, &g);   // the upper hall
  WallAround(&g);
  const auto map = MakeAmclMap(g, 2.0);
  auto landmarks = std::make_shared<LandmarkMap>();
  for (const double dy : {0.0, 10.0}) {
    for (const auto& [cls, at] :
         std::vector<std::pair<ObjectClass, Vec2>>{{ObjectClass::kChair, {l - 4.0, 0.4}},
                                                   {ObjectClass::kTable, {l - 2.0, 1.6}},
                                                   {ObjectClass::kPlant, {l - 0.5, 0.3}}}) {
      Landmark l;
      l.id = -1;
      l.cls = cls;
      l.centroid = {at.x, at.y + dy};
      l.length_m = l.width_m = 0.5;
      landmarks->Add(l);
    }
  }
  AmclParams ap;
  ap.max_particles = 500;
  Amcl filter(map, ap, 3);
  SemanticParams sp = SemanticPlusParams();
  sp.twin_history_updates = history_updates;
  // The landmark twin's history is measured by itself: the halls' ends are also copies of
  // each other turned by pi, a grid twin opened near the end of the drive.
  sp.grid_twins = false;
  SemanticLocalizer localizer(landmarks, map, sp, 5);
  localizer.Attach(filter, [] { return std::vector<SemanticObservation>{}; });
  Rng rng(7);
  amcl_testing::ScanSpec spec;
  HallRun run;
  const int updates = static_cast<int>(std::lround(l / 0.25));
  for (int k = 0; k <= updates; ++k) {
    const Pose2 truth{-3.0 + 0.25 * k, 1.0, 0.0};
    std::vector<Pose2> poses;
    for (int i = 0; i < 500; ++i) {
      poses.push_back({truth.x + rng.Normal(0.0, 0.03), truth.y + rng.Normal(0.0, 0.03),
                       rng.Normal(0.0, 0.01)});
    }
    filter.SetParticles(poses);
    filter.ForceUpdate();
    filter.Update({0.1 * k, truth, 0.0, 0.0},
                  amcl_testing::SimulateScan(map->grid, truth, spec, rng, 0.1 * k));
    localizer.AfterUpdate(filter);
  }
  run.twins_found = localizer.stats().twins_found;
  run.told_apart = localizer.stats().twins_told_apart;
  run.reported_max_weight = localizer.ReportedMaxWeight(filter);
  return run;
}

// Two 8 m x 2 m halls 10 m apart, each with a niche at its left end (so that neither is its
// own half turn); the upper one is closed by a wall across it 4 m from its left end, the
// lower one is open to its far end. A robot in the lower hall, 2 m from the
// left end and facing along it, sees nothing ahead within its 3.5 m range, and every beam that
// returns ends on a wall the upper hall has too: the likelihood field fits its scans in the
// upper hall exactly as well, and the lower hall is the upper one's grid twin one way
// (GridSymmetries::TwinAt). Believing the upper hall, the guard keeps the truth open at even
// odds for ever on the laser's likelihood field alone; the free-space evidence sees the beams
// that went through where the upper hall has its wall, and the belief moves to the truth.
struct ClosedHallRun {
  double error_m = 0.0;  // the estimate's distance from the truth after the updates
  int grid_twins = 0, switches = 0;
  double reported_max_weight = 0.0;
};

// The halls' map: the open lower hall (y 0-2), the upper one closed at x = 4 (y 10-12), and
// with second_open_hall another open one at y 20-22.
std::shared_ptr<const AmclMap> OpenAndClosedHalls(bool second_open_hall) {
  OccupancyGrid g(200, 500, 0.05, Pose2{-1.0, -1.0, 0.0}, kCellUnknown);
  std::vector<double> halls = {0.0, 10.0};
  if (second_open_hall) halls.push_back(20.0);
  for (const double dy : halls) {
    Carve(0.0, dy, 8.0, dy + 2.0, &g);        // a hall
    Carve(0.0, dy + 1.9, 1.0, dy + 3.0, &g);  // a niche at its left end (no half turn)
  }
  WallAround(&g);
  for (int y = 0; y < g.height; ++y) {  // the upper hall's cross wall, 0.1 m thick
    for (int x = 0; x < g.width; ++x) {
      const Vec2 c = g.CellCentre(x, y);
      if (c.x > 4.0 && c.x < 4.1 && c.y > 10.0 && c.y < 12.0) g.At(x, y) = kCellOccupied;
    }
  }
  return MakeAmclMap(g, 2.0);
}

// `updates` filter updates (and the localizer's after each) with scans simulated at a robot
// standing at `truth`.
void UpdateStandingAt(const Pose2& truth, int updates, const AmclMap& map, Rng& rng, Amcl& filter,
                      SemanticLocalizer& localizer) {
  amcl_testing::ScanSpec spec;
  const OdometryReading odom{0.0, Pose2{}, 0.0, 0.0};
  for (int k = 0; k < updates; ++k) {
    filter.ForceUpdate();
    filter.Update(odom, amcl_testing::SimulateScan(map.grid, truth, spec, rng));
    localizer.AfterUpdate(filter);
  }
}

ClosedHallRun BelieveTheClosedHall(double free_space_log_ratio, bool second_open_hall = false) {
  const auto map = OpenAndClosedHalls(second_open_hall);
  AmclParams ap;
  ap.max_particles = 1000;
  Amcl filter(map, ap, 3);
  SemanticParams sp = SemanticPlusParams();
  sp.twin_free_space_log_ratio = free_space_log_ratio;
  SemanticLocalizer localizer(std::make_shared<const LandmarkMap>(), map, sp, 5);
  localizer.Attach(filter, [] { return std::vector<SemanticObservation>{}; });
  const Pose2 truth{2.0, 1.0, 0.0}, believed{2.0, 11.0, 0.0};
  Rng rng(7);
  std::vector<Pose2> poses;
  AppendAround(believed, 1000, rng, &poses);
  filter.SetParticles(poses);
  UpdateStandingAt(truth, 8, *map, rng, filter, localizer);
  ClosedHallRun run;
  run.error_m = PositionError(localizer.ReportedCluster(filter).mean, truth);
  run.grid_twins = localizer.stats().grid_twins;
  run.switches = localizer.stats().twin_switches;
  run.reported_max_weight = localizer.ReportedMaxWeight(filter);
  return run;
}

TEST(TwinGuard, TwoCopiesThatFitEquallyKeepTheBeliefUnconverged) {
  // A second open hall 10 m above the closed one: the free-space evidence prefers both open
  // halls to the belief, and nothing tells the two apart. No twin takes the belief, and the
  // reported weight is the believed place's share among three.
  const ClosedHallRun run =
      BelieveTheClosedHall(SemanticPlusParams().twin_free_space_log_ratio, true);
  EXPECT_GE(run.grid_twins, 2);
  EXPECT_EQ(run.switches, 0);
  EXPECT_GT(run.error_m, 9.0);
  EXPECT_LT(run.reported_max_weight, 0.1);
}

TEST(TwinGuard, FreeSpaceTellsAnOpenHallFromOneClosedByAWall) {
  const ClosedHallRun without = BelieveTheClosedHall(0.0);
  EXPECT_GE(without.grid_twins, 1);
  EXPECT_EQ(without.switches, 0);
  EXPECT_GT(without.error_m, 9.0);              // still in the upper hall
  EXPECT_LT(without.reported_max_weight, 0.7);  // but not reported as localized
  const ClosedHallRun with = BelieveTheClosedHall(SemanticPlusParams().twin_free_space_log_ratio);
  EXPECT_GE(with.grid_twins, 1);
  EXPECT_EQ(with.switches, 1);
  EXPECT_LT(with.error_m, 0.3);  // moved to the truth
}

// Switch i, the free-space test inside the filter: half the particles in the open hall at the
// truth, half at the same place in the closed one, which the likelihood field cannot tell
// apart. With the paper's Algorithm 2 (every switch of semantic+ off, no camera) the share in
// the open hall wanders about a half; with the free-space model the particles in the closed
// hall, whose beams ahead go through its cross wall, lose at every update. The share after
// `updates` updates.
double OpenHallShareAfter(int updates, bool free_space_model, double log_penalty = -1.0) {
  const auto map = OpenAndClosedHalls(false);
  AmclParams ap;
  ap.min_particles = ap.max_particles = 1000;
  Amcl filter(map, ap, 3);
  SemanticParams sp = PaperSemanticParams();
  sp.free_space_model = free_space_model;
  if (log_penalty >= 0.0) sp.free_space_log_penalty = log_penalty;
  SemanticLocalizer localizer(std::make_shared<const LandmarkMap>(), map, sp, 5);
  localizer.Attach(filter, [] { return std::vector<SemanticObservation>{}; });
  const Pose2 truth{2.0, 1.0, 0.0}, copy{2.0, 11.0, 0.0};
  Rng rng(11);
  std::vector<Pose2> poses;
  AppendAround(truth, 500, rng, &poses);
  AppendAround(copy, 500, rng, &poses);
  filter.SetParticles(poses);
  UpdateStandingAt(truth, updates, *map, rng, filter, localizer);
  const ParticleSet& p = filter.particles();
  double open = 0.0, total = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    total += p.weight[i];
    if (p.y_m[i] < 5.0) open += p.weight[i];
  }
  return open / total;
}

TEST(FreeSpaceModel, TheParticlesLeaveTheCopyOfAHallThatAWallCloses) {
  const double without = OpenHallShareAfter(48, false);
  EXPECT_GT(without, 0.2);
  EXPECT_LT(without, 0.8);
  // The default penalty (0.1 per beam, on the scale of ROS's flat likelihood-field weight)
  // needs a few dozen updates; the product form's scale (1.0) a few.
  EXPECT_GT(OpenHallShareAfter(48, true), 0.97);
  EXPECT_LT(OpenHallShareAfter(4, true), 0.9);
  EXPECT_GT(OpenHallShareAfter(8, true, 1.0), 0.99);
}

TEST(TwinGuard, ATwinOpenedLateIsScoredOnThePlaceTheRobotCameFrom) {
  const HallRun with = DriveOutOfTheRoom(30);
  EXPECT_GE(with.twins_found, 1);
  EXPECT_GE(with.told_apart, 1);
  EXPECT_GT(with.reported_max_weight, 0.99);
  const HallRun without = DriveOutOfTheRoom(0);
  EXPECT_GE(without.twins_found, 1);
  EXPECT_EQ(without.told_apart, 0);
  EXPECT_LT(without.reported_max_weight, 0.7);
}

TEST(TwinGuard, TheDefaultHistoryReachesARoomLeftLongBefore) {
  // A 40 m hall: the symmetry opens some 130 updates after the robot left the room, beyond a
  // history of 30 updates (the default until session 15) and within the default's.
  const int history = SemanticPlusParams().twin_history_updates;
  EXPECT_GE(history, 160);
  const HallRun remembered = DriveOutOfTheRoom(history, 40.0);
  EXPECT_GE(remembered.twins_found, 1);
  EXPECT_GE(remembered.told_apart, 1);
  EXPECT_GT(remembered.reported_max_weight, 0.99);
  const HallRun forgotten = DriveOutOfTheRoom(30, 40.0);
  EXPECT_GE(forgotten.twins_found, 1);
  EXPECT_EQ(forgotten.told_apart, 0);
  EXPECT_LT(forgotten.reported_max_weight, 0.7);
}

TEST(TwinGuard, ARivalClusterIsRememberedWhenResamplingThinsItOut) {
  int rivals = 0;
  const double kept = ReportedAfterThinning(0.01, &rivals);
  EXPECT_EQ(rivals, 1);
  EXPECT_NEAR(kept, 0.7, 0.1) << "the image's share must stay in the estimate's posterior";
  const double forgotten = ReportedAfterThinning(0.0, &rivals);
  EXPECT_EQ(rivals, 0);
  EXPECT_GT(forgotten, 0.99);
}

// Two places 4 m apart in the hall; the belief's share at the first is `at_first` (the rest
// at the second), set directly, one update after another.
struct HysteresisRun {
  std::vector<Pose2> reported;
  std::vector<double> reported_max_weight;
  std::vector<Pose2> heaviest;
};

HysteresisRun ShiftTheBelief(bool hysteresis, const std::vector<double>& at_first) {
  const auto map = SymmetricHall();
  AmclParams ap;
  ap.max_particles = 2000;
  Amcl filter(map, ap, 3);
  SemanticParams sp = SemanticPlusParams();
  sp.estimate_hysteresis = hysteresis;
  sp.ambiguity_guard = false;  // the hysteresis by itself: no twins, no rivals
  SemanticLocalizer localizer(std::make_shared<const LandmarkMap>(), map, sp, 5);
  const Pose2 first{2.0, 1.0, 0.0}, second{6.0, 1.0, M_PI};
  Rng rng(7);
  HysteresisRun run;
  for (const double share : at_first) {
    std::vector<Pose2> poses;
    const int n_first = static_cast<int>(std::lround(share * 2000));
    AppendAround(first, n_first, rng, &poses);
    AppendAround(second, 2000 - n_first, rng, &poses);
    filter.SetParticles(poses);
    run.reported.push_back(localizer.ReportedCluster(filter).mean);
    run.reported_max_weight.push_back(localizer.ReportedMaxWeight(filter));
    run.heaviest.push_back(filter.estimate());
    localizer.AfterUpdate(filter);
  }
  return run;
}

TEST(TwinGuard, TheEstimateStaysAtItsPlaceUntilAnotherOutweighsItTwentyTimes) {
  // 70 % at the first place, then a burst that gives the second 60 % and 90 % (1.5 and 9
  // times the first's weight), then 99.5 % (199 times): only the last moves the estimate.
  const std::vector<double> shares = {0.7, 0.4, 0.1, 0.005, 0.005};
  const HysteresisRun with = ShiftTheBelief(true, shares);
  const Pose2 first{2.0, 1.0, 0.0}, second{6.0, 1.0, M_PI};
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(PositionError(with.reported[k], first), 0.1) << "update " << k;
    EXPECT_NEAR(with.reported_max_weight[k], shares[k], 0.02) << "update " << k;
  }
  EXPECT_LT(PositionError(with.heaviest[1], second), 0.1) << "the filter's own mode moved";
  for (int k = 3; k < 5; ++k) {
    EXPECT_LT(PositionError(with.reported[k], second), 0.1) << "update " << k;
    EXPECT_NEAR(with.reported_max_weight[k], 0.995, 0.01) << "update " << k;
  }
  // Without it the estimate follows the heaviest cluster at once, back and forth.
  const HysteresisRun without = ShiftTheBelief(false, {0.7, 0.4, 0.7});
  EXPECT_LT(PositionError(without.reported[0], first), 0.1);
  EXPECT_LT(PositionError(without.reported[1], second), 0.1);
  EXPECT_NEAR(without.reported_max_weight[1], 0.6, 0.02);
  EXPECT_LT(PositionError(without.reported[2], first), 0.1);
}

TEST(TwinGuard, TheGridsHalfTurnIsATwinWithoutAnyRival) {
  // The same thinned belief with no rival tracking: the hall's half turn, found in the grid,
  // holds at the truth, so the guard reports the even odds the lidar leaves.
  int twins = 0;
  const double reported = ReportedAfterThinning(0.0, &twins, /*grid_twins=*/true);
  EXPECT_EQ(twins, 1);
  EXPECT_NEAR(reported, 0.5, 0.1);
}

}  // namespace
}  // namespace semloc
