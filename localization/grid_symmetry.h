// The right-angle self-similarities of an occupancy grid: rigid transforms T (a rotation by a
// multiple of 90 degrees and a translation of the map frame) that carry the walls around one
// place onto the walls around another. They are the twins the landmark map cannot show
// (landmark_symmetry.h): a corridor without furniture is its own copy turned by 180 degrees
// when the building's far side is the near side turned, and the stretches of a hotel corridor
// are copies of each other shifted by the room pitch. Where T holds at the robot's estimate
// x, the lidar cannot tell x from T x, and unless the camera sees a landmark that differs,
// nothing can until the robot moves (issue 6, f).
//
// Found once per map. Candidates: the occupied cells, pooled to coarse_resolution_m, are
// cross-correlated (OpenCV's DFT, the correlation theorem) with their own image under each of
// the four right-angle rotations, the identity excepted; each local maximum of the overlap of
// at least min_overlap_fraction of the occupied cells is a candidate (at most
// max_candidates_per_rotation per rotation, max_candidates in all). The translation found at
// the coarse resolution is then refined on the map's distance field.
//
// T holds at a point p (HoldsAt) when the walls a lidar at p sees within verify_radius_m
// (VisibleWalls: walls behind walls do not count) land, under T, within match_tolerance_m of
// an occupied cell for at least min_match_fraction of them, and the same holds back from T p
// under the inverse: what the lidar sees at the two places is a copy both ways. A room whose
// furniture stands in the grid (a sofa, a wardrobe) is no copy of a room with other furniture.
//
// Right angles only: the procedural buildings are axis-aligned, and so are most maps of real
// buildings drawn in their own frame. A map turned by another angle has only its translations.
#pragma once

#include <memory>
#include <vector>

#include "localization/amcl_map.h"
#include "worlds/geometry.h"

namespace semloc {

struct GridSymmetryParams {
  // Pooling for the correlation: two 0.05 m cells, coarse enough that a wall one cell off in
  // a scan-matched map still overlaps, fine enough to keep the walls apart.
  double coarse_resolution_m = 0.1;
  // A candidate carries at least this share of all occupied cells onto occupied cells: a
  // corridor and the rooms along it (a fifth of a small building's walls).
  double min_overlap_fraction = 0.15;
  int max_candidates_per_rotation = 24;
  int max_candidates = 64;
  // The neighbourhood that must be a copy: the TurtleBot3 lidar's 3.5 m range.
  double verify_radius_m = 3.5;
  // Two cells: the wall error of a scan-matched map (README, Mapping).
  double match_tolerance_m = 0.1;
  // Share of the walls seen that must land on walls both ways, and the fewest seen wall cells
  // that make a view (an open hall shows the lidar almost nothing). On the paper world's
  // scan-matched map the corridor's half turn matches 0.99-1.00 all along it, shifts of the
  // corridor by 0.4 m 0.90-0.94, every other candidate at most 0.93, and no candidate reaches
  // 0.85 in a room (session 8).
  double min_match_fraction = 0.97;
  int min_cells = 40;
  // TwinAt: a shift under the paper corridor's 0.4 m shifts (0.90-0.94 there), over the 2 cm
  // a lidar beam's noise moves a wall.
  double continuum_shift_m = 0.3;
};

class GridSymmetries {
 public:
  explicit GridSymmetries(std::shared_ptr<const AmclMap> map,
                          const GridSymmetryParams& params = {});

  // Each candidate T as a pose: T.Compose(x) is the twin of x. The identity is never one.
  const std::vector<Pose2>& transforms() const { return transforms_; }
  // The occupied cells a 360-degree lidar at p sees within verify_radius_m: the first
  // occupied cell along each ray (a ray ends, too, at an unknown cell), each cell once.
  struct WallView {
    Vec2 at;
    std::vector<CellIndex> walls;
  };
  WallView See(const Vec2& p) const;
  // The share of the walls of `view` that t (any rigid transform) carries within
  // match_tolerance_m of an occupied cell; 0 for a view of fewer than min_cells walls.
  double MatchedFraction(const Pose2& t, const WallView& view) const;
  // Whether t carries what the lidar sees at view.at onto what it sees at t view.at, and back
  // (both matched fractions at least min_match_fraction).
  bool HoldsAt(const Pose2& t, const WallView& view) const;
  bool HoldsAt(const Pose2& t, const Vec2& p) const { return HoldsAt(t, See(p)); }
  // Whether the twin t view.at is a place the robot could be at while the map explains its
  // scans at view.at: what the lidar sees at the twin lands on walls about view.at under the
  // inverse of t (a matched fraction of at least min_match_fraction). One way only: AMCL's
  // likelihood field scores where the beams end, never a wall that no beam reached, so a
  // place whose walls are a part of the estimate's (a corridor junction without the wall
  // that closes the estimate's) fits the scans made there as well as the estimate does. The
  // other way round the twin lacks walls the robot at view.at sees, and the updates tell
  // the two apart. And a copy of one place, not of a stretch of featureless wall: the
  // inverse moved by continuum_shift_m along either map axis must not carry the twin's view
  // too (a corridor seen without its ends is a copy of itself shifted along it, and that
  // belief is the filter's spread along the corridor, not a second place).
  bool TwinAt(const Pose2& t, const WallView& view) const;

 private:
  void FindCandidates();
  // The translation of t moved by up to two coarse cells to where the occupied cells land
  // closest to walls (the DFT peak is only as fine as the coarse grid).
  Pose2 RefineTranslation(const Pose2& t) const;
  double MisfitM(const Pose2& t) const;

  std::shared_ptr<const AmclMap> map_;
  GridSymmetryParams params_;
  std::vector<Vec2> occupied_;  // centres of the occupied cells
  std::vector<Pose2> transforms_;
};

}  // namespace semloc
