// Occupancy grid mapping with known poses: Probabilistic Robotics table 9.1
// (occupancy_grid_mapping) with the log-odds update of Eq. 1 of the paper,
//     l_t,i = l_t-1,i + log(p(z | s=1) / p(z | s=0)),
// where the measurement term is the inverse sensor model of PR table 9.2 reduced to its two
// values: l_hit for the cell a beam ends in, l_miss for the cells the beam crosses before it
// (the prior l_0 = 0, p = 0.5, so PR's "- l_0" vanishes). Log-odds are clamped to
// [logit(p_min), logit(p_max)] so that a cell can change its mind (OctoMap's clamping
// policy, Hornung et al. 2013).
//
// Per scan, every cell is updated at most once and a hit takes precedence over a miss: the
// many beams of one scan that cross the cells next to the sensor are one observation of
// them, not hundreds, and a grazing beam does not erase the wall cell another beam of the
// same scan ends in.
//
// Beams, in the LaserScan conventions (REP 117):
//   finite, in [range_min_m, range_max_m)  free cells along the ray, a hit at its end point;
//                                          a range above max_range_m is cut there, no hit;
//   +inf, or >= range_max_m (no return)    free cells up to min(no_return_clear_m,
//                                          range_max_m), no hit;
//   NaN (dropout), -inf (below range_min)  skipped.
// Rays are traced with Bresenham's line algorithm between the laser's cell and the end
// cell; the end cell of a hit is occupied, that of a cut or no-return ray free.
//
// Cells lie on a fixed lattice, lattice_origin + resolution_m * (i, j), so a grid that grows
// keeps every cell where it was, and a map built on a reference grid's origin lines up with
// it cell for cell. The grid grows to fit whatever a scan reaches (growth_margin_m beyond
// it, to amortise the copies), or is sized up front with Reserve().
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/laser_scan.h"
#include "worlds/geometry.h"
#include "worlds/occupancy_grid.h"

namespace semloc {

struct OccupancyMapperParams {
  double resolution_m = 0.05;  // ROS map_server / TurtleBot3 maps use 0.05 m
  // Cells are aligned to this point (e.g. the origin of a reference grid to compare with).
  Vec2 lattice_origin{0.0, 0.0};
  // Inverse sensor model: OctoMap's defaults (Hornung et al. 2013; octomap_server prob_hit
  // 0.7, prob_miss 0.4, clamping thresholds 0.1192 and 0.971, rounded). One hit makes a cell occupied for
  // map_server (> 0.65), four misses make it free (< 0.196).
  double p_hit = 0.7;
  double p_miss = 0.4;
  double p_min = 0.12;
  double p_max = 0.97;
  // A no-return beam (+inf) clears free space this far (never beyond the scan's
  // range_max_m): Cartographer's missing_data_ray_length default, 5 m.
  double no_return_clear_m = 5.0;
  // Returns beyond this range are cut here: free space up to it, no hit (GMapping's
  // maxUrange). 0: no cut, the scan's own range_max_m.
  double max_range_m = 0.0;
  // Use every beam_stride-th beam (1: all).
  int beam_stride = 1;
  // How far beyond the reached area the grid grows at once.
  double growth_margin_m = 5.0;
};

// Throws InputError naming `source` and the field: a non-positive or non-finite resolution,
// probabilities outside (0, 1) or not p_min < p_miss < 0.5 < p_hit < p_max, negative ranges,
// beam_stride < 1, a negative growth margin.
void CheckOccupancyMapperParams(const OccupancyMapperParams& params, const std::string& source);

// A window of a map as a scan matcher reads it: which cells were ever observed, and the
// obstacles as points, one per occupied cell: the mean of the end points of the beams that
// hit it (where in the cell the surface lies; the cell centre is up to half a cell off it).
struct MapWindow {
  Vec2 origin;  // lower-left corner of cell (0, 0)
  double resolution_m = 0.05;
  int width = 0, height = 0;
  std::vector<uint8_t> observed;  // per cell, row-major from the bottom row: 1 observed
  std::vector<Vec2> obstacles;    // one point per occupied cell, row by row from the bottom
};

// log(p / (1 - p)).
inline double LogOdds(double p) { return std::log(p / (1.0 - p)); }
// The inverse, 1 - 1 / (1 + exp(l)).
inline double ProbabilityFromLogOdds(double l) { return 1.0 - 1.0 / (1.0 + std::exp(l)); }

class OccupancyMapper {
 public:
  // `params` must pass CheckOccupancyMapperParams.
  explicit OccupancyMapper(const OccupancyMapperParams& params = {});

  // Grows the grid to cover `bounds` now (it still grows later when a beam leaves it).
  void Reserve(const Aabb& bounds);
  // PR table 9.1 lines 2-7 for one scan taken with the robot's base at `base_pose` (map
  // frame); the beams start at base_pose * scan.sensor_pose.
  void Integrate(const LaserScan& scan, const Pose2& base_pose);

  // The lattice cell holding `p` (it need not be inside the grid).
  CellIndex LatticeCell(const Vec2& p) const;
  // Log-odds of a lattice cell; 0 (p = 0.5) for a cell never observed or outside the grid.
  float CellLogOdds(const CellIndex& c) const;
  // True when some beam has updated the cell.
  bool CellObserved(const CellIndex& c) const;
  // The lattice cells overlapping `bounds` as a scan matcher reads them (see MapWindow); a
  // cell is an obstacle when its occupancy probability is above occupied_thresh.
  void ExtractWindow(const Aabb& bounds, double occupied_thresh, MapWindow* window) const;
  // The lattice corner of a cell (its lower-left point).
  Vec2 CellCorner(const CellIndex& c) const {
    return {params_.lattice_origin.x + c.x * params_.resolution_m,
            params_.lattice_origin.y + c.y * params_.resolution_m};
  }

  // The map as an occupancy grid (int8 percent round(100 p), -1 where never observed),
  // cropped to the observed cells plus padding_cells of unknown around them; the origin is a
  // lattice point. An empty map gives a 0 x 0 grid.
  OccupancyGrid ToOccupancyGrid(int padding_cells = 0) const;
  // The lattice cells that overlap `bounds`, observed or not (a local map window).
  OccupancyGrid ToOccupancyGrid(const Aabb& bounds) const;
  // The map resampled into the frame of `frame` (its size, resolution and origin; its cells
  // are ignored): each cell takes the value of the lattice cell under its centre.
  OccupancyGrid ToOccupancyGridLike(const OccupancyGrid& frame) const;

  const OccupancyMapperParams& params() const { return params_; }
  float LogOddsHit() const { return l_hit_; }
  float LogOddsMiss() const { return l_miss_; }
  float LogOddsMin() const { return l_min_; }
  float LogOddsMax() const { return l_max_; }
  size_t IntegratedScans() const { return scans_; }
  // Lattice cells held in memory (the grown grid, not only the observed part).
  int StoredWidth() const { return width_; }
  int StoredHeight() const { return height_; }

 private:
  // Grows the stored block to cover lattice cells [lo, hi] (inclusive) plus the margin.
  void EnsureCovers(CellIndex lo, CellIndex hi);
  size_t Offset(int gx, int gy) const {
    return static_cast<size_t>(gy - y0_) * static_cast<size_t>(width_) +
           static_cast<size_t>(gx - x0_);
  }
  bool Stored(int gx, int gy) const {
    return gx >= x0_ && gy >= y0_ && gx < x0_ + width_ && gy < y0_ + height_;
  }
  int8_t CellPercent(int gx, int gy) const;
  void UpdateMiss(size_t offset);
  void TraceFree(int x0, int y0, int x1, int y1);

  OccupancyMapperParams params_;
  float l_hit_, l_miss_, l_min_, l_max_;
  // The stored block: lattice cells [x0_, x0_ + width_) x [y0_, y0_ + height_), row-major.
  int x0_ = 0, y0_ = 0, width_ = 0, height_ = 0;
  std::vector<float> log_odds_;
  // The number of the last scan that updated the cell (0: never observed).
  std::vector<uint32_t> last_scan_;
  // Per cell: the sum of its hits' end points relative to its lower-left corner, their number.
  std::vector<float> hit_sum_x_, hit_sum_y_, hit_count_;
  uint32_t scan_number_ = 0;
  size_t scans_ = 0;
  // Bounding box of the observed lattice cells (valid once scans_ > 0 and observed_ is set).
  bool observed_any_ = false;
  CellIndex observed_lo_, observed_hi_;
  // Per-scan scratch: beam start and end cells, whether the end is a hit.
  struct Ray {
    int x1, y1;
    bool hit;
    float ex, ey;  // the end point relative to its cell's lower-left corner
  };
  std::vector<Ray> rays_;
};

}  // namespace semloc
