#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "localization/grid_metrics.h"
#include "localization/occupancy_mapper.h"
#include "localization/scan_matcher.h"
#include "robot/carmen_log.h"
#include "robot/coverage_tour.h"
#include "sim/simulation.h"
#include "tests/scan_cast.h"
#include "tests/test_util.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

using testing::CastScan;
using testing::Segment;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

// A scan of one or a few beams, straight ahead and then at the given angles.
LaserScan BeamScan(std::vector<float> ranges, double increment_rad = 0.0) {
  LaserScan s;
  s.angle_min_rad = 0.0;
  s.angle_increment_rad = increment_rad;
  s.range_min_m = 0.1;
  s.range_max_m = 3.5;
  s.ranges_m = std::move(ranges);
  return s;
}

// --- OccupancyMapper: the log-odds update --------------------------------------------------

// One beam along +x from the centre of cell (0, 0), ending 1 m away in cell (20, 0):
// cells 0..19 take one miss, cell 20 one hit (Eq. 1 with l_0 = 0).
TEST(MappingLogOdds, SingleBeamMatchesHandComputation) {
  OccupancyMapper mapper;  // p_hit 0.7, p_miss 0.4
  const Pose2 pose{0.025, 0.025, 0.0};
  mapper.Integrate(BeamScan({1.0f}), pose);
  const double l_hit = std::log(0.7 / 0.3), l_miss = std::log(0.4 / 0.6);
  EXPECT_NEAR(mapper.LogOddsHit(), l_hit, 1e-6);
  EXPECT_NEAR(mapper.LogOddsMiss(), l_miss, 1e-6);
  for (int x = 0; x < 20; ++x) {
    EXPECT_NEAR(mapper.CellLogOdds({x, 0}), l_miss, 1e-6) << x;
  }
  EXPECT_NEAR(mapper.CellLogOdds({20, 0}), l_hit, 1e-6);
  EXPECT_FALSE(mapper.CellObserved({21, 0}));
  EXPECT_FALSE(mapper.CellObserved({5, 1}));

  // The same beam again: the sums of Eq. 1, 2 l_hit = 1.695 (p 0.845) and 2 l_miss = -0.811
  // (p 0.308).
  mapper.Integrate(BeamScan({1.0f}), pose);
  EXPECT_NEAR(mapper.CellLogOdds({20, 0}), 2 * l_hit, 1e-6);
  EXPECT_NEAR(mapper.CellLogOdds({7, 0}), 2 * l_miss, 1e-6);
  const OccupancyGrid g = mapper.ToOccupancyGrid();
  ASSERT_EQ(g.width, 21);
  ASSERT_EQ(g.height, 1);
  EXPECT_DOUBLE_EQ(g.origin.x, 0.0);
  EXPECT_EQ(g.At(20, 0), 84);
  EXPECT_EQ(g.At(0, 0), 31);

  // Clamping: many more hits stop at p_max 0.97, many more misses at p_min 0.12.
  for (int i = 0; i < 30; ++i) mapper.Integrate(BeamScan({1.0f}), pose);
  EXPECT_NEAR(mapper.CellLogOdds({20, 0}), std::log(0.97 / 0.03), 1e-5);
  EXPECT_NEAR(mapper.CellLogOdds({3, 0}), std::log(0.12 / 0.88), 1e-5);
  EXPECT_EQ(mapper.ToOccupancyGrid().At(20, 0), 97);
  EXPECT_EQ(mapper.ToOccupancyGrid().At(3, 0), 12);
}

TEST(MappingLogOdds, NoReturnClearsFreeSpaceAndDropoutsAreSkipped) {
  OccupancyMapperParams p;
  p.no_return_clear_m = 0.5;
  OccupancyMapper mapper(p);
  // Beam 0 no return, beam 1 (90 degrees) a dropout, beam 2 (180 degrees) below range_min.
  mapper.Integrate(BeamScan({kInf, kNan, -kInf}, M_PI / 2), {0.025, 0.025, 0.0});
  // 0.5 m: cells 0..10 free (the end cell 10 too), no hit anywhere.
  for (int x = 0; x <= 10; ++x) EXPECT_NEAR(mapper.CellLogOdds({x, 0}), mapper.LogOddsMiss(), 1e-6);
  EXPECT_FALSE(mapper.CellObserved({11, 0}));
  EXPECT_FALSE(mapper.CellObserved({0, 1}));
  EXPECT_FALSE(mapper.CellObserved({-1, 0}));
  // The range_max_m of the scan bounds the clearing too.
  OccupancyMapper far(OccupancyMapperParams{});
  LaserScan s = BeamScan({kInf});
  s.range_max_m = 1.0;
  far.Integrate(s, {0.025, 0.025, 0.0});
  EXPECT_TRUE(far.CellObserved({20, 0}));
  EXPECT_FALSE(far.CellObserved({21, 0}));
}

TEST(MappingLogOdds, OneUpdatePerCellAndScanWithHitsFirst) {
  OccupancyMapper mapper;
  // Two beams 0.01 rad apart ending in the same cell, a third crossing it to end behind.
  LaserScan s = BeamScan({1.0f, 1.0f}, 0.01);
  mapper.Integrate(s, {0.025, 0.025, 0.0});
  EXPECT_NEAR(mapper.CellLogOdds({20, 0}), mapper.LogOddsHit(), 1e-6);
  EXPECT_NEAR(mapper.CellLogOdds({0, 0}), mapper.LogOddsMiss(), 1e-6);
  OccupancyMapper crossing;
  crossing.Integrate(BeamScan({1.0f, 2.0f}, 0.0), {0.025, 0.025, 0.0});
  EXPECT_NEAR(crossing.CellLogOdds({20, 0}), crossing.LogOddsHit(), 1e-6);
  EXPECT_NEAR(crossing.CellLogOdds({40, 0}), crossing.LogOddsHit(), 1e-6);
  EXPECT_NEAR(crossing.CellLogOdds({30, 0}), crossing.LogOddsMiss(), 1e-6);
}

TEST(MappingLogOdds, GrowsInEveryDirectionKeepingCells) {
  OccupancyMapperParams p;
  p.growth_margin_m = 0.0;
  OccupancyMapper mapper(p);
  mapper.Integrate(BeamScan({1.0f}), {0.025, 0.025, 0.0});
  const int width0 = mapper.StoredWidth();
  mapper.Integrate(BeamScan({2.0f}), {0.025, 0.025, M_PI});
  mapper.Integrate(BeamScan({1.5f}), {0.025, 0.025, M_PI / 2});
  mapper.Integrate(BeamScan({1.5f}), {0.025, 0.025, -M_PI / 2});
  EXPECT_GT(mapper.StoredWidth(), width0);
  EXPECT_NEAR(mapper.CellLogOdds({20, 0}), mapper.LogOddsHit(), 1e-6);
  EXPECT_NEAR(mapper.CellLogOdds({-40, 0}), mapper.LogOddsHit(), 1e-6);
  EXPECT_NEAR(mapper.CellLogOdds({0, 30}), mapper.LogOddsHit(), 1e-6);
  EXPECT_NEAR(mapper.CellLogOdds({0, -30}), mapper.LogOddsHit(), 1e-6);
  const OccupancyGrid g = mapper.ToOccupancyGrid(2);
  EXPECT_EQ(g.width, 61 + 4);
  EXPECT_EQ(g.height, 61 + 4);
  EXPECT_DOUBLE_EQ(g.origin.x, -42 * 0.05);
  EXPECT_EQ(g.At(0, 0), kCellUnknown);
  EXPECT_EQ(g.At(42 + 20, 32), 70);
}

TEST(MappingLogOdds, BadParametersAreNamed) {
  OccupancyMapperParams p;
  p.p_hit = 0.4;
  try {
    CheckOccupancyMapperParams(p, "mapping.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mapping.yaml: p_hit"), std::string::npos) << e.what();
  }
  p = {};
  p.resolution_m = 0.0;
  EXPECT_THROW(CheckOccupancyMapperParams(p, "m"), InputError);
  p = {};
  p.beam_stride = 0;
  EXPECT_THROW(CheckOccupancyMapperParams(p, "m"), InputError);
  EXPECT_NO_THROW(CheckOccupancyMapperParams({}, "m"));
  ScanMatchedMappingParams s;
  s.matcher.field_sigma_m = -1.0;
  EXPECT_THROW(CheckScanMatchedMappingParams(s, "m"), InputError);
  EXPECT_NO_THROW(CheckScanMatchedMappingParams({}, "m"));
}

// --- GridMetrics --------------------------------------------------------------------------

OccupancyGrid Blank(int w, int h, int8_t fill) { return OccupancyGrid(w, h, 0.05, {}, fill); }

TEST(GridMetrics, IdenticalGridsScoreOne) {
  OccupancyGrid g = Blank(10, 10, kCellFree);
  for (int x = 0; x < 10; ++x) g.At(x, 4) = kCellOccupied;
  const GridMetrics m = CompareGrids(g, g);
  EXPECT_DOUBLE_EQ(m.occupied_precision, 1.0);
  EXPECT_DOUBLE_EQ(m.occupied_recall, 1.0);
  EXPECT_DOUBLE_EQ(m.occupied_f1, 1.0);
  EXPECT_DOUBLE_EQ(m.iou, 1.0);
  EXPECT_EQ(m.known_cells, 100u);
  EXPECT_EQ(m.reference_occupied, 10u);
}

TEST(GridMetrics, HandMadeGridsGiveKnownValues) {
  // Reference: a wall of 10 cells in row 4. Built: the same wall shifted up one row (all
  // matched within one cell), 2 spurious cells far away, and 2 wall cells missing.
  OccupancyGrid ref = Blank(10, 10, kCellFree);
  for (int x = 0; x < 10; ++x) ref.At(x, 4) = kCellOccupied;
  OccupancyGrid built = Blank(10, 10, kCellFree);
  for (int x = 0; x < 8; ++x) built.At(x, 5) = kCellOccupied;
  built.At(2, 8) = kCellOccupied;
  built.At(7, 0) = kCellOccupied;
  // Two reference cells unknown in the built grid do not count.
  built.At(0, 0) = kCellUnknown;
  built.At(1, 0) = kCellUnknown;
  const GridMetrics m = CompareGrids(built, ref);
  EXPECT_EQ(m.known_cells, 98u);
  EXPECT_EQ(m.built_occupied, 10u);
  EXPECT_EQ(m.built_matched, 8u);
  EXPECT_EQ(m.reference_occupied, 10u);
  // Cells 0..8 of row 4 have a built cell within one (x 8 touches x 7 of row 5).
  EXPECT_EQ(m.reference_recalled, 9u);
  EXPECT_DOUBLE_EQ(m.occupied_precision, 0.8);
  EXPECT_DOUBLE_EQ(m.occupied_recall, 0.9);
  EXPECT_NEAR(m.occupied_f1, 2 * 0.8 * 0.9 / 1.7, 1e-12);
  // Union: 10 + 10 cells (no overlap); agreeing: 8 built + 9 reference.
  EXPECT_NEAR(m.iou, 17.0 / 20.0, 1e-12);

  // Without tolerance the shifted wall matches nothing.
  const GridMetrics strict = CompareGrids(built, ref, {0.65, 0.196, 0});
  EXPECT_DOUBLE_EQ(strict.occupied_precision, 0.0);
  EXPECT_DOUBLE_EQ(strict.occupied_recall, 0.0);
  EXPECT_DOUBLE_EQ(strict.iou, 0.0);
}

TEST(GridMetrics, ReadsPercentCellsWithMapServerThresholds) {
  OccupancyGrid ref = Blank(4, 1, kCellFree);
  ref.At(0, 0) = kCellOccupied;
  ref.At(3, 0) = kCellOccupied;
  OccupancyGrid built = Blank(4, 1, kCellFree);
  built.At(0, 0) = 66;  // > 0.65: occupied
  built.At(3, 0) = 65;  // not above 0.65: unknown, so the cell is left out
  built.At(1, 0) = 19;  // < 0.196: free
  built.At(2, 0) = 20;  // unknown
  const GridMetrics m = CompareGrids(built, ref, {0.65, 0.196, 0});
  EXPECT_EQ(m.known_cells, 2u);
  EXPECT_EQ(m.built_occupied, 1u);
  EXPECT_EQ(m.reference_occupied, 1u);
  EXPECT_DOUBLE_EQ(m.occupied_f1, 1.0);
}

TEST(GridMetrics, SamplesTheBuiltGridAtReferenceCentres) {
  // The built grid is offset by 3 cells; the comparison goes through world coordinates.
  OccupancyGrid ref = Blank(10, 10, kCellFree);
  for (int y = 0; y < 10; ++y) ref.At(6, y) = kCellOccupied;
  OccupancyGrid built(20, 20, 0.05, {-0.15, -0.15, 0.0}, kCellFree);
  for (int y = 0; y < 20; ++y) built.At(9, y) = kCellOccupied;
  const GridMetrics m = CompareGrids(built, ref, {0.65, 0.196, 0});
  EXPECT_DOUBLE_EQ(m.occupied_f1, 1.0);
  EXPECT_EQ(m.known_cells, 100u);
  const auto entries = GridReportEntries(m);
  ASSERT_EQ(entries.size(), 4u);
  EXPECT_EQ(entries[0].first, "occupied_precision");
  EXPECT_EQ(entries[3].first, "iou");
  EXPECT_THROW(CompareGrids(OccupancyGrid(2, 2, 0.1, {}), ref), std::invalid_argument);
}

void PrintMetrics(const char* what, const GridMetrics& m) {
  std::printf("%s: precision %.3f recall %.3f f1 %.3f iou %.3f (known %zu)\n", what,
              m.occupied_precision, m.occupied_recall, m.occupied_f1, m.iou, m.known_cells);
}

// --- ScanMatcher on a known map ------------------------------------------------------------

// A room whose walls run along cell centres of the 5 cm lattice at the origin, so that the
// occupied cells' centres lie exactly on the surfaces, with a pillar, a partial wall and a
// cabinet inside: every direction is constrained.
std::vector<Segment> KnownRoom() {
  auto c = [](int k) { return (k + 0.5) * 0.05; };  // the centre of cell k
  std::vector<Segment> s;
  auto box = [&](int x0, int y0, int x1, int y1) {
    s.push_back({{c(x0), c(y0)}, {c(x1), c(y0)}});
    s.push_back({{c(x1), c(y0)}, {c(x1), c(y1)}});
    s.push_back({{c(x1), c(y1)}, {c(x0), c(y1)}});
    s.push_back({{c(x0), c(y1)}, {c(x0), c(y0)}});
  };
  box(10, 10, 120, 80);                           // the room, 5.5 x 3.5 m
  box(40, 30, 50, 40);                            // pillar
  box(20, 60, 30, 66);                            // cabinet
  s.push_back({{c(80), c(10)}, {c(80), c(40)}});  // partial wall
  s.push_back({{c(80), c(40)}, {c(100), c(40)}});
  return s;
}

OccupancyGrid KnownRoomGrid(const std::vector<Segment>& segments) {
  OccupancyGrid grid(131, 91, 0.05, {0.0, 0.0, 0.0}, kCellUnknown);
  for (int y = 10; y <= 80; ++y) {
    for (int x = 10; x <= 120; ++x) grid.At(x, y) = kCellFree;
  }
  for (const Segment& seg : segments) {
    const Vec2 d = seg.b - seg.a;
    const int steps = static_cast<int>(std::lround(d.Norm() / 0.05));
    for (int i = 0; i <= steps; ++i) {
      const CellIndex cell = grid.WorldToCell(seg.a + d * (static_cast<double>(i) / steps));
      grid.At(cell.x, cell.y) = kCellOccupied;
    }
  }
  return grid;
}

TEST(ScanMatcher, RecoversAPlantedOffsetOnAKnownMap) {
  const std::vector<Segment> room = KnownRoom();
  ScanMatcher matcher;
  matcher.SetMap(KnownRoomGrid(room));
  Rng rng(3);
  const Pose2 planted{0.15, -0.1, 0.08};
  const Pose2 poses[] = {{1.5, 1.2, 0.3}, {3.0, 3.0, -2.0}, {5.0, 3.2, 1.0},
                         {3.2, 1.0, 2.5}, {5.4, 1.0, -0.7}, {1.2, 2.4, 3.0}};
  for (const Pose2& truth : poses) {
    const LaserScan scan = CastScan(room, truth, rng);
    const Pose2 guess{truth.x + planted.x, truth.y + planted.y, truth.yaw_rad + planted.yaw_rad};
    const ScanMatchResult r = matcher.Match(scan, guess);
    EXPECT_NEAR(r.pose.x, truth.x, 0.02) << truth.x << " " << truth.y;
    EXPECT_NEAR(r.pose.y, truth.y, 0.02) << truth.x << " " << truth.y;
    EXPECT_NEAR(NormalizeAngle(r.pose.yaw_rad - truth.yaw_rad), 0.0, 0.01);
    EXPECT_GT(r.score, 0.8);
    EXPECT_GT(r.beams, 250);  // the rest see nothing within 3.5 m
    // Stage 1 alone is within a cell and an angular step.
    EXPECT_LT((r.correlative_pose.Position() - truth.Position()).Norm(), 0.075);
  }
}

TEST(ScanMatcher, WithoutAMapKeepsTheGuess) {
  ScanMatcher matcher;
  Rng rng(1);
  const LaserScan scan = CastScan(KnownRoom(), {2.0, 2.0, 0.0}, rng);
  const Pose2 guess{2.1, 1.9, 0.05};
  ScanMatchResult r = matcher.Match(scan, guess);
  EXPECT_EQ(r.pose, guess);
  matcher.SetMap(OccupancyGrid(50, 50, 0.05, {}, kCellFree));  // no obstacle
  r = matcher.Match(scan, guess);
  EXPECT_DOUBLE_EQ(r.score, 0.0);
  EXPECT_NEAR((r.pose.Position() - guess.Position()).Norm(), 0.0, 1e-9);
}

// --- ScanMatcher: no bias on pure rotations and translations ---------------------------------

// The room of KnownRoom in a frame of the map: with the frame (-0.075, -0.075, 0) it is
// KnownRoom itself (its walls along cell centres), with any other one its walls lie at
// arbitrary, sub-cell positions of the 5 cm lattice and, turned, cross the cells obliquely.
struct PlacedRoom {
  Pose2 frame;  // the room's frame in the map
  std::vector<Segment> segments;
};

PlacedRoom PlaceRoom(const Pose2& frame) {
  PlacedRoom room;
  room.frame = frame;
  auto add = [&](Vec2 a, Vec2 b) {
    room.segments.push_back({frame.Transform(a), frame.Transform(b)});
  };
  auto box = [&](double x0, double y0, double x1, double y1) {
    add({x0, y0}, {x1, y0});
    add({x1, y0}, {x1, y1});
    add({x1, y1}, {x0, y1});
    add({x0, y1}, {x0, y0});
  };
  box(0.6, 0.6, 6.1, 4.1);      // the room, 5.5 x 3.5 m
  box(2.1, 1.6, 2.6, 2.1);      // pillar
  box(1.1, 3.1, 1.6, 3.4);      // cabinet
  add({4.1, 0.6}, {4.1, 2.1});  // partial wall
  add({4.1, 2.1}, {5.1, 2.1});
  return room;
}

// A pose inside a PlacedRoom, clear of the pillar, cabinet and partial wall, facing anywhere.
Pose2 RoomPose(const PlacedRoom& room, Rng& rng) {
  static const Pose2 spots[] = {{1.4, 1.4, 0.0}, {3.2, 3.0, 0.0}, {5.2, 3.2, 0.0},
                                {3.3, 1.2, 0.0}, {1.5, 2.4, 0.0}, {4.8, 2.9, 0.0}};
  Pose2 p = spots[static_cast<size_t>(rng.Uniform(0.0, 6.0)) % 6];
  p.x += rng.Uniform(-0.1, 0.1);
  p.y += rng.Uniform(-0.1, 0.1);
  p.yaw_rad = rng.Uniform(-M_PI, M_PI);
  return room.frame.Compose(p);
}

struct OffsetErrors {
  std::vector<double> yaw, x, y;
  void Add(const Pose2& found, const Pose2& truth) {
    yaw.push_back(NormalizeAngle(found.yaw_rad - truth.yaw_rad));
    x.push_back(found.x - truth.x);
    y.push_back(found.y - truth.y);
  }
  static double Mean(const std::vector<double>& v) {
    double s = 0.0;
    for (double e : v) s += e;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
  static double MaxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (double e : v) m = std::max(m, std::abs(e));
    return m;
  }
  void Print(const char* what) const {
    std::printf(
        "%s: %zu cases, yaw mean %+.5f max %.5f rad, x mean %+.4f max %.4f m, y mean "
        "%+.4f max %.4f m\n",
        what, yaw.size(), Mean(yaw), MaxAbs(yaw), Mean(x), MaxAbs(x), Mean(y), MaxAbs(y));
  }
  // Every case within the tolerances, and no sign bias: the mean error within a fifth of them.
  void Expect(double yaw_tol, double xy_tol) const {
    EXPECT_LT(MaxAbs(yaw), yaw_tol);
    EXPECT_LT(MaxAbs(x), xy_tol);
    EXPECT_LT(MaxAbs(y), xy_tol);
    EXPECT_LT(std::abs(Mean(yaw)), 0.2 * yaw_tol);
    EXPECT_LT(std::abs(Mean(x)), 0.2 * xy_tol);
    EXPECT_LT(std::abs(Mean(y)), 0.2 * xy_tol);
  }
};

enum class MatchMap {
  kAnalytic,  // KnownRoomGrid of KnownRoom: the exact map
  kOneScan,   // the map of one scan of a PlacedRoom in a random frame
};

// The robot turning in place (the start of a coverage tour) or driving: the map is taken
// with the robot at `before`, the scan at `truth`, a pure rotation (0.05-0.25 rad, both
// ways) or a pure translation (0.05-0.25 m, any direction) of it, and the guess is `before`:
// the matcher has to find the whole offset. Seeded cases 1..60.
OffsetErrors MatchOffsets(MatchMap map_kind, bool rotation, const ScanMatcherParams& params = {}) {
  OffsetErrors errors;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    Rng rng(seed, 7);
    const PlacedRoom room =
        map_kind == MatchMap::kAnalytic
            ? PlaceRoom({-0.075, -0.075, 0.0})
            : PlaceRoom({rng.Uniform(0.0, 0.05), rng.Uniform(0.0, 0.05), rng.Uniform(-0.2, 0.2)});
    const Pose2 before = RoomPose(room, rng);
    Pose2 truth = before;
    if (rotation) {
      const double sign = seed % 2 == 0 ? 1.0 : -1.0;
      truth.yaw_rad = NormalizeAngle(before.yaw_rad + sign * rng.Uniform(0.05, 0.25));
    } else {
      const double d = rng.Uniform(0.05, 0.25), a = rng.Uniform(-M_PI, M_PI);
      truth.x += d * std::cos(a);
      truth.y += d * std::sin(a);
    }
    ScanMatcher matcher(params);
    if (map_kind == MatchMap::kAnalytic) {
      matcher.SetMap(KnownRoomGrid(room.segments));
    } else {
      OccupancyMapper mapper;
      mapper.Integrate(CastScan(room.segments, before, rng), before);
      MapWindow window;
      Aabb box;
      box.Extend(Vec2{before.x - 5.0, before.y - 5.0});
      box.Extend(Vec2{before.x + 5.0, before.y + 5.0});
      mapper.ExtractWindow(box, matcher.params().occupied_thresh, &window);
      matcher.SetMap(window);
    }
    const ScanMatchResult r = matcher.Match(CastScan(room.segments, truth, rng), before);
    errors.Add(r.pose, truth);
  }
  return errors;
}

TEST(ScanMatcherBias, PureRotationOnAnAnalyticMap) {
  const OffsetErrors e = MatchOffsets(MatchMap::kAnalytic, true);
  e.Print("rotation, analytic map");
  e.Expect(0.005, 0.02);
}

TEST(ScanMatcherBias, PureRotationOnAOneScanMap) {
  const OffsetErrors e = MatchOffsets(MatchMap::kOneScan, true);
  e.Print("rotation, one-scan map");
  e.Expect(0.005, 0.02);
}

// The translation prior holds the pose within about gn_prior_radius_m of the guess on
// purpose (the odometry is good in translation over one step): a guess 5-10 cm off, as here,
// is pulled 1-3 cm back towards. Off, the scan alone has to find the translation.
ScanMatcherParams NoTranslationPrior() {
  ScanMatcherParams p;
  p.gn_translation_weight = 0.0;
  return p;
}

TEST(ScanMatcherBias, PureTranslationOnAnAnalyticMap) {
  const OffsetErrors e = MatchOffsets(MatchMap::kAnalytic, false, NoTranslationPrior());
  e.Print("translation, analytic map");
  e.Expect(0.005, 0.02);
}

TEST(ScanMatcherBias, PureTranslationOnAOneScanMap) {
  const OffsetErrors e = MatchOffsets(MatchMap::kOneScan, false, NoTranslationPrior());
  e.Print("translation, one-scan map");
  e.Expect(0.005, 0.02);
}

// --- A simulated coverage tour of the paper world -------------------------------------------

struct SimRun {
  World world;
  Pose2 start;
  std::vector<LaserScan> scans;
  std::vector<OdometryReading> odometry;  // the reading taken with each scan
  std::vector<Pose2> truth;               // the true base pose at each scan
  bool tour_done = false;
};

// The coverage tour of `semloc map build` on the paper world, from the corridor's centre;
// the simulator's wheel odometry drifts (systematic radius and base errors, slip).
const SimRun& PaperTour() {
  static const SimRun run = [] {
    SimRun r;
    GeneratorParams gp;
    gp.template_name = "paper";
    r.world = GenerateWorld(gp);
    r.start = {6.0, 7.0, 0.0};
    const SimulationParams sp;
    const OccupancyGrid config_space = ConfigurationSpace(r.world, sp.robot);
    Simulation sim(r.world, sp, r.start, 11);
    sim.SetController(std::make_unique<CoverageTour>(r.world, config_space, r.start, sp.robot));
    while (sim.TimeS() < 1500.0 && !sim.controller()->Done()) {
      if (!sim.Step()) continue;
      r.scans.push_back(sim.LastScan());
      r.odometry.push_back(sim.OdometryNow());
      r.truth.push_back(sim.TruePose());
    }
    r.tour_done = sim.controller()->Done();
    return r;
  }();
  return run;
}

struct DrivenMap {
  OccupancyGrid grid;  // in the reference's frame
  GridMetrics metrics;
  double max_error_m = 0.0;
  size_t integrated = 0;
};

// Ground truth mode: every scan at its true pose.
DrivenMap MapWithTruth(const SimRun& run, const OccupancyGrid& reference) {
  OccupancyMapperParams p;
  p.lattice_origin = reference.origin.Position();
  OccupancyMapper mapper(p);
  for (size_t i = 0; i < run.scans.size(); ++i) mapper.Integrate(run.scans[i], run.truth[i]);
  DrivenMap out;
  out.grid = mapper.ToOccupancyGridLike(reference);
  out.metrics = CompareGrids(out.grid, reference);
  out.integrated = run.scans.size();
  return out;
}

// Scan-matched mode, or with scan_matching off, raw odometry.
DrivenMap MapWithOdometry(const SimRun& run, const OccupancyGrid& reference, bool scan_matching,
                          size_t scans = std::numeric_limits<size_t>::max()) {
  ScanMatchedMappingParams p;
  p.mapper.lattice_origin = reference.origin.Position();
  p.scan_matching = scan_matching;
  ScanMatchedMapping mapping(p, run.start);
  DrivenMap out;
  for (size_t i = 0; i < run.scans.size() && i < scans; ++i) {
    mapping.AddScan(run.odometry[i], run.scans[i]);
    out.max_error_m = std::max(out.max_error_m,
                               (mapping.CurrentPose().Position() - run.truth[i].Position()).Norm());
  }
  out.grid = mapping.mapper().ToOccupancyGridLike(reference);
  out.metrics = CompareGrids(out.grid, reference);
  out.integrated = mapping.Trajectory().size();
  std::printf(
      "%s: %zu of %zu scans integrated, matching %.3f s, integrating %.3f s, max pose "
      "error %.3f m\n",
      scan_matching ? "scan-matched" : "raw odometry", out.integrated,
      std::min(scans, run.scans.size()), mapping.MatchSeconds(), mapping.IntegrateSeconds(),
      out.max_error_m);
  return out;
}

TEST(MappingPaperWorld, GroundTruthPosesGiveAnAccurateGrid) {
  const SimRun& run = PaperTour();
  ASSERT_TRUE(run.tour_done);
  const OccupancyGrid reference = RasterizeWorld(run.world);
  const DrivenMap truth = MapWithTruth(run, reference);
  PrintMetrics("ground truth", truth.metrics);
  EXPECT_GE(truth.metrics.occupied_f1, 0.9);
  EXPECT_GE(truth.metrics.iou, 0.9);
}

TEST(MappingPaperWorld, ScanMatchedPosesBeatRawOdometry) {
  const SimRun& run = PaperTour();
  ASSERT_TRUE(run.tour_done);
  const OccupancyGrid reference = RasterizeWorld(run.world);
  const DrivenMap odometry = MapWithOdometry(run, reference, false);
  const DrivenMap matched = MapWithOdometry(run, reference, true);
  PrintMetrics("raw odometry", odometry.metrics);
  PrintMetrics("scan-matched", matched.metrics);
  EXPECT_GE(matched.metrics.occupied_f1, 0.9);
  EXPECT_LT(odometry.metrics.occupied_f1, 0.6);  // the odometry drifts by metres
  EXPECT_GT(odometry.max_error_m, 0.5);
  EXPECT_LT(matched.max_error_m, 0.1);
  // The motion filter (0.1 m / 0.1 rad) keeps about a third of the 5 Hz scans.
  EXPECT_LT(matched.integrated, run.scans.size() / 2);
}

TEST(MappingPaperWorld, SameInputsSameMap) {
  const SimRun& run = PaperTour();
  const OccupancyGrid reference = RasterizeWorld(run.world);
  const DrivenMap a = MapWithOdometry(run, reference, true, 400);
  const DrivenMap b = MapWithOdometry(run, reference, true, 400);
  EXPECT_EQ(a.grid.cells, b.grid.cells);
  EXPECT_EQ(a.integrated, b.integrated);
}

TEST(MappingScanMatched, MotionFilterAndDeadReckoningBetweenScans) {
  ScanMatchedMappingParams p;
  p.scan_matching = false;
  const Pose2 origin{1.0, 2.0, M_PI / 2};
  ScanMatchedMapping mapping(p, origin);
  const LaserScan scan = BeamScan({1.0f});
  OdometryReading odom;
  odom.pose = {0.5, 0.0, 0.0};
  EXPECT_TRUE(mapping.AddScan(odom, scan));  // the first scan, at origin * odom
  EXPECT_NEAR(mapping.Trajectory()[0].pose.x, 1.0, 1e-12);
  EXPECT_NEAR(mapping.Trajectory()[0].pose.y, 2.5, 1e-12);
  odom.pose = {0.55, 0.0, 0.05};  // below both thresholds
  EXPECT_FALSE(mapping.AddScan(odom, scan));
  EXPECT_NEAR(mapping.CurrentPose().y, 2.55, 1e-12);
  EXPECT_NEAR(mapping.CurrentPose().yaw_rad, M_PI / 2 + 0.05, 1e-12);
  odom.pose = {0.5, 0.0, 0.12};  // the rotation threshold
  EXPECT_TRUE(mapping.AddScan(odom, scan));
  EXPECT_EQ(mapping.Trajectory().size(), 2u);
  EXPECT_EQ(mapping.mapper().IntegratedScans(), 2u);
}

// --- The Intel Research Lab log with its corrected poses ------------------------------------

std::string CarmenDataDir() { return std::string(SEMLOC_SOURCE_DIR) + "/../shared/data/carmen/"; }

// The map as a picture: ROS map_server's trinary colours, row 0 at the bottom.
void WritePng(const OccupancyGrid& grid, const std::string& path) {
  cv::Mat img(grid.height, grid.width, CV_8UC1);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const int8_t v = grid.At(x, y);
      img.at<uint8_t>(grid.height - 1 - y, x) = v < 0 ? 205 : (v > 65 ? 0 : (v < 20 ? 254 : 205));
    }
  }
  cv::imwrite(path, img);
}

// The fraction of the valid end points of `scans`, from their poses composed with `offset`,
// that fall within one cell of an occupied cell of `grid`.
double EndPointsOnWalls(const OccupancyGrid& grid, const std::vector<const CarmenScan*>& scans,
                        const Pose2& offset) {
  size_t on = 0, all = 0;
  for (const CarmenScan* s : scans) {
    const Pose2 laser = s->pose.Compose(offset).Compose(s->scan.sensor_pose);
    for (size_t i = 0; i < s->scan.ranges_m.size(); ++i) {
      if (!s->scan.Valid(i)) continue;
      const double r = s->scan.ranges_m[i], a = laser.yaw_rad + s->scan.BeamAngle(i);
      const CellIndex c = grid.WorldToCell({laser.x + r * std::cos(a), laser.y + r * std::sin(a)});
      ++all;
      bool hit = false;
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        for (int dx = -1; dx <= 1 && !hit; ++dx) {
          hit = grid.Inside(c.x + dx, c.y + dy) && grid.At(c.x + dx, c.y + dy) > 65;
        }
      }
      on += hit;
    }
  }
  return all > 0 ? static_cast<double>(on) / static_cast<double>(all) : 0.0;
}

TEST(MappingIntelLog, CorrectedPosesGiveWallsThatLineUp) {
  const std::string path = CarmenDataDir() + "intel-corrected.log.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const CarmenLog log = ReadCarmenLog(path);
  ASSERT_GT(log.scans.size(), 100u);
  // Every fifth scan is held out; the others build the map.
  OccupancyMapper mapper;
  std::vector<const CarmenScan*> held_out;
  for (size_t i = 0; i < log.scans.size(); ++i) {
    if (i % 5 == 2) {
      held_out.push_back(&log.scans[i]);
    } else {
      mapper.Integrate(log.scans[i].scan, log.scans[i].pose);
    }
  }
  const OccupancyGrid grid = mapper.ToOccupancyGrid(4);
  const double aligned = EndPointsOnWalls(grid, held_out, {});
  // The same scans 10 cm and 1 degree off their poses miss the walls far more often.
  const double shifted = EndPointsOnWalls(grid, held_out, {0.1, 0.0, 0.0175});
  std::printf(
      "intel: %d x %d cells, %zu held-out scans, end points on walls %.3f (shifted "
      "%.3f)\n",
      grid.width, grid.height, held_out.size(), aligned, shifted);
  EXPECT_GT(aligned, 0.8);
  EXPECT_LT(shifted, aligned - 0.1);
  // About 36 m x 36 m with the default margins; the map server files round-trip.
  EXPECT_NEAR(grid.width * grid.resolution_m, 36.0, 8.0);
  testing::TempDir dir("intel_map");
  SaveMapServer(grid, dir.path().string());
  const OccupancyGrid back = LoadMapServer(dir.File("map.yaml"));
  EXPECT_EQ(back.width, grid.width);
  EXPECT_EQ(back.height, grid.height);
  WritePng(grid, (std::filesystem::temp_directory_path() / "semloc_intel_map.png").string());
}

}  // namespace
}  // namespace semloc
