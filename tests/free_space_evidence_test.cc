// CountBeamsThroughWalls (localization/free_space_evidence.h) on a drawn grid: a wall across
// the beams' path counts, a wall the reading ended on or a wall the ray only grazes does not,
// and an unknown cell says nothing.
#include "localization/free_space_evidence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "localization/amcl_map.h"

namespace semloc {
namespace {

constexpr double kRes = 0.05;
constexpr double kMarginM = 0.2;
constexpr double kSpreadRad = 0.05;

// A 10 m x 4 m free grid with its origin at (0, 0); boxes (metres) are drawn as walls.
struct Hall {
  OccupancyGrid grid{200, 80, kRes, Pose2{0.0, 0.0, 0.0}, kCellFree};
  void Fill(double x0, double y0, double x1, double y1, int8_t v) {
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const Vec2 c = grid.CellCentre(x, y);
        if (c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1) grid.At(x, y) = v;
      }
    }
  }
};

// Beams from a sensor at the base's origin: readings (range, angle) and free rays (angle).
ScanBeams Beams(const std::vector<std::pair<double, double>>& readings,
                const std::vector<double>& free_angles, double range_max_m = 3.5) {
  ScanBeams b;
  b.range_min_m = 0.1;
  b.range_max_m = range_max_m;
  for (const auto& [r, a] : readings) {
    b.dir_cos.push_back(static_cast<float>(std::cos(a)));
    b.dir_sin.push_back(static_cast<float>(std::sin(a)));
    b.end_x_m.push_back(static_cast<float>(r * std::cos(a)));
    b.end_y_m.push_back(static_cast<float>(r * std::sin(a)));
    b.range_m.push_back(static_cast<float>(r));
  }
  for (const double a : free_angles) {
    b.free_dir_cos.push_back(static_cast<float>(std::cos(a)));
    b.free_dir_sin.push_back(static_cast<float>(std::sin(a)));
  }
  return b;
}

TEST(FreeSpaceEvidence, AWallAcrossTheBeamsCountsAndTheWallTheyEndedOnDoesNot) {
  Hall h;
  h.Fill(3.0, 1.0, 3.1, 3.0, kCellOccupied);  // a wall across the hall, 2 m ahead of the pose
  const Pose2 pose{1.0, 2.0, 0.0};
  // Free rays ahead (they saw nothing within 3.5 m) cross the wall: 5 of 5. Readings that end
  // on the wall (2.0 m ahead: the wall was seen) or short of it do not count, nor do free
  // rays backwards (the hall's left end is 1 m behind, but nothing is drawn there).
  const ScanBeams through = Beams({}, {-0.2, -0.1, 0.0, 0.1, 0.2});
  FreeSpaceCount c = CountBeamsThroughWalls(h.grid, through, pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.checked, 5);
  EXPECT_EQ(c.through_walls, 5);
  const ScanBeams seen = Beams({{2.0, 0.0}, {2.02, 0.1}, {1.5, -0.1}}, {M_PI, M_PI - 0.3});
  c = CountBeamsThroughWalls(h.grid, seen, pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.checked, 5);
  EXPECT_EQ(c.through_walls, 0);
  // A reading 0.3 m beyond the wall went through where the map has the wall.
  c = CountBeamsThroughWalls(h.grid, Beams({{2.3, 0.0}}, {}), pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.through_walls, 1);
  // Within the margin it is the wall's own surface: 0.15 m beyond does not count.
  c = CountBeamsThroughWalls(h.grid, Beams({{2.15, 0.0}}, {}), pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.through_walls, 0);
  // The sensor's mount is folded in: a sensor mounted 1.5 m ahead of a base at (-0.5, 2)
  // stands where the pose above stood, and casts the same ray.
  ScanBeams mounted = Beams({{2.3, 0.0}}, {});
  mounted.sensor_pose = {1.5, 0.0, 0.0};
  c = CountBeamsThroughWalls(h.grid, mounted, {-0.5, 2.0, 0.0}, kMarginM, kSpreadRad);
  EXPECT_EQ(c.through_walls, 1);
  // The pose's heading turns the beams: facing back (pi), the free rays point away from it.
  c = CountBeamsThroughWalls(h.grid, through, {1.0, 2.0, M_PI}, kMarginM, kSpreadRad);
  EXPECT_EQ(c.through_walls, 0);
}

TEST(FreeSpaceEvidence, ARayThatGrazesAWallItRunsAlongDoesNotCount) {
  Hall h;
  h.Fill(0.0, 0.0, 10.0, 0.1, kCellOccupied);  // the hall's lower wall
  // 0.16 m above the wall, a free ray 0.03 rad below the wall's direction meets it about 2 m
  // on; the ray turned 0.05 rad up does not, so the beam is a graze, not a wall in its way.
  const Pose2 pose{1.0, 0.16, 0.0};
  const ScanBeams grazing = Beams({}, {-0.03});
  EXPECT_EQ(CountBeamsThroughWalls(h.grid, grazing, pose, kMarginM, kSpreadRad).through_walls, 0);
  // Without the turned rays it would count.
  EXPECT_EQ(CountBeamsThroughWalls(h.grid, grazing, pose, kMarginM, 0.0).through_walls, 1);
  // Turned steeply into the wall, all three rays meet it.
  const ScanBeams into = Beams({}, {-0.3});
  EXPECT_EQ(CountBeamsThroughWalls(h.grid, into, pose, kMarginM, kSpreadRad).through_walls, 1);
}

TEST(FreeSpaceEvidence, AnUnknownCellOrTheMapsEdgeSaysNothing) {
  Hall h;
  h.Fill(3.0, 0.0, 10.0, 4.0, kCellUnknown);  // unobserved beyond x = 3
  h.Fill(3.5, 1.0, 3.6, 3.0, kCellOccupied);  // a wall behind the unknown's edge
  const Pose2 pose{1.0, 2.0, 0.0};
  const ScanBeams ahead = Beams({}, {-0.1, 0.0, 0.1});
  FreeSpaceCount c = CountBeamsThroughWalls(h.grid, ahead, pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.checked, 3);
  EXPECT_EQ(c.through_walls, 0);
  // Near the map's right edge a free ray leaves the map: nothing either.
  Hall open;
  c = CountBeamsThroughWalls(open.grid, ahead, {8.0, 2.0, 0.0}, kMarginM, kSpreadRad);
  EXPECT_EQ(c.through_walls, 0);
  // A reading shorter than the margin has no ray to check.
  c = CountBeamsThroughWalls(open.grid, Beams({{0.15, 0.0}}, {}), pose, kMarginM, kSpreadRad);
  EXPECT_EQ(c.checked, 0);
}

// The filter's form (AddFreeSpaceLogLikelihoods): each particle loses log_penalty per checked
// beam that goes through a wall at its pose, and only max_beams beams, evenly spaced in
// angle over the returned and the free ones, are checked.
TEST(FreeSpaceEvidence, TheFiltersTermCountsTheBeamsThroughWallsAtEachParticle) {
  Hall h;
  h.Fill(3.0, 1.0, 3.1, 3.0, kCellOccupied);  // the wall across the hall, as above
  // Four free rays ahead and four readings 2.3 m ahead (0.3 m beyond the wall), all within
  // +-0.2 rad.
  const ScanBeams beams =
      Beams({{2.3, -0.15}, {2.3, -0.05}, {2.3, 0.05}, {2.3, 0.15}}, {-0.2, -0.1, 0.1, 0.2});
  ParticleSet particles;
  particles.Resize(3);
  particles.SetPose(0, {1.0, 2.0, 0.0});   // facing the wall 2 m ahead: all 8 go through
  particles.SetPose(1, {1.0, 2.0, M_PI});  // facing back: none
  particles.SetPose(2, {3.5, 2.0, 0.0});   // beyond the wall: none
  const double penalty = 0.75;
  std::vector<float> ll(3, -1.0f);
  AddFreeSpaceLogLikelihoods(h.grid, beams, particles, 100, kMarginM, kSpreadRad, 0.0, penalty, ll);
  EXPECT_FLOAT_EQ(ll[0], -1.0f - 8 * 0.75f);
  EXPECT_FLOAT_EQ(ll[1], -1.0f);
  EXPECT_FLOAT_EQ(ll[2], -1.0f);
  // The same as counting the beams one pose at a time.
  EXPECT_EQ(
      CountBeamsThroughWalls(h.grid, beams, particles.Pose(0), kMarginM, kSpreadRad).through_walls,
      8);
  // Three of the eight checked: the penalty of three.
  std::fill(ll.begin(), ll.end(), 0.0f);
  AddFreeSpaceLogLikelihoods(h.grid, beams, particles, 3, kMarginM, kSpreadRad, 0.0, penalty, ll);
  EXPECT_FLOAT_EQ(ll[0], -3 * 0.75f);
  EXPECT_FLOAT_EQ(ll[1], 0.0f);
  // Only the readings that end on the wall: nothing goes through it.
  std::fill(ll.begin(), ll.end(), 0.0f);
  AddFreeSpaceLogLikelihoods(h.grid, Beams({{2.0, -0.1}, {2.0, 0.0}, {2.0, 0.1}}, {}), particles,
                             12, kMarginM, kSpreadRad, 0.0, penalty, ll);
  EXPECT_FLOAT_EQ(ll[0], 0.0f);
  // The turned rays started 0.1 m to either side still meet a wall across the hall.
  std::fill(ll.begin(), ll.end(), 0.0f);
  AddFreeSpaceLogLikelihoods(h.grid, beams, particles, 100, kMarginM, kSpreadRad, 0.1, penalty, ll);
  EXPECT_FLOAT_EQ(ll[0], -8 * 0.75f);
}

TEST(FreeSpaceEvidence, TheFiltersTermLetsABeamPassBesideALegNearTheSensor) {
  // A leg held as two by two cells (0.1 m) 0.2 m ahead: a free ray that the real leg let
  // pass just beside it meets the map's cells, and so do its rays turned by 0.05 rad, 0.01 m
  // away there. Started 0.1 m to either side, one of the turned rays passes.
  Hall h;
  h.Fill(1.2, 1.95, 1.3, 2.05, kCellOccupied);
  ParticleSet particles;
  particles.Resize(1);
  particles.SetPose(0, {1.0, 2.0, 0.0});
  const ScanBeams beside = Beams({}, {0.0});
  std::vector<float> ll(1, 0.0f);
  AddFreeSpaceLogLikelihoods(h.grid, beside, particles, 12, kMarginM, kSpreadRad, 0.0, 1.0, ll);
  EXPECT_FLOAT_EQ(ll[0], -1.0f);
  ll[0] = 0.0f;
  AddFreeSpaceLogLikelihoods(h.grid, beside, particles, 12, kMarginM, kSpreadRad, 0.1, 1.0, ll);
  EXPECT_FLOAT_EQ(ll[0], 0.0f);
}

}  // namespace
}  // namespace semloc
