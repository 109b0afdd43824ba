// A* global planner on a configuration-space occupancy grid (obstacles already inflated by the
// robot radius, see ConfigurationSpace): 8-connected, octile heuristic, unknown cells blocked, plus
// a cost that rises near obstacles so paths keep off walls (in the spirit of costmap_2d's
// inflation layer). Hart, Nilsson & Raphael 1968; LaValle, Planning Algorithms, sec. 2.2.2.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "robot/robot_description.h"
#include "worlds/geometry.h"
#include "worlds/occupancy_grid.h"
#include "worlds/world.h"

namespace semloc {

// The grid the planners work on: the world rasterized at 0.05 m over the heights the base
// can hit (0-0.2 m: legs, bases and walls, not table tops) with every obstacle inflated by
// the robot's circumscribed radius, so the robot is a point on it. The coverage tour and the
// errands plan on it.
OccupancyGrid ConfigurationSpace(const World& world, const RobotDescription& robot);

struct AStarParams {
  // Start and goal off a traversable cell are moved to the nearest traversable cell within
  // this radius (nav2 NavFn/Smac planners use a goal tolerance of the same order, 0.25-0.5 m).
  double snap_radius_m = 0.5;
  // Travel cost per metre is 1 + clearance_cost_weight * (1 - d / clearance_cost_distance_m)
  // at clearance d < clearance_cost_distance_m from the nearest blocked cell, 1 beyond. The
  // defaults put corridor paths on the centre line of a 1.8 m hotel corridor (1.2 m of free
  // configuration space) and keep room paths ~0.5 m off furniture. Weight 0: shortest paths.
  double clearance_cost_weight = 2.0;
  double clearance_cost_distance_m = 0.5;
  // Drop collinear cells and shortcut by line of sight (never closer to obstacles than the
  // cell path it replaces, less one cell).
  bool simplify = true;
};

struct AStarPath {
  std::vector<Vec2> points;         // world frame, start first; empty when there is no path
  double length_m = 0.0;            // length of the polyline `points`
  double cell_path_length_m = 0.0;  // length of the 8-connected cell path before simplifying
  double cost = 0.0;                // search cost of the cell path (metres weighted by clearance)
  int expanded_cells = 0;
  bool Found() const { return !points.empty(); }
};

class AStarPlanner {
 public:
  // Copies what it needs of the grid; computes the clearance map once (two-pass chamfer
  // distance transform, Borgefors 1986, with the exact 1 / sqrt(2) weights).
  explicit AStarPlanner(const OccupancyGrid& config_space, const AStarParams& params = {});

  // The least-cost path from start to goal, or an empty path when the goal is unreachable
  // (or start or goal has no traversable cell within the snap radius).
  AStarPath Plan(const Vec2& start, const Vec2& goal);
  // Dijkstra from start to whichever of `goals` is cheapest to reach; `reached_goal` gets its
  // index (-1 and an empty path when none is reachable). Goals sharing a cell resolve to the
  // lowest index.
  AStarPath PlanToNearest(const Vec2& start, const std::vector<Vec2>& goals, int* reached_goal);

  // Traversable cells: inside the grid and exactly free (kCellFree).
  bool Traversable(int x, int y) const { return InGrid(x, y) && traversable_[Cell(x, y)]; }
  // Distance from the centre of cell (x, y), inside the grid, to the nearest blocked cell
  // centre (metres; cells beyond the grid count as blocked).
  double ClearanceM(int x, int y) const { return clearance_m_[Cell(x, y)]; }
  // The traversable cell nearest to p within the snap radius.
  std::optional<CellIndex> SnapToTraversable(const Vec2& p) const;
  // Marks every traversable cell connected to `seed` (8-connected, same move rule as the
  // search) with 1; all other cells 0. Empty when seed is not traversable.
  std::vector<uint8_t> ReachableFrom(const CellIndex& seed) const;

  int Width() const { return width_; }
  int Height() const { return height_; }
  double ResolutionM() const { return resolution_m_; }
  CellIndex WorldToCell(const Vec2& p) const;
  Vec2 CellCentre(int x, int y) const;

 private:
  // Cells are stored with a one-cell blocked border, so the search reads neighbours without
  // bounds checks; `cell` below is an index into that padded layout.
  bool InGrid(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  int Cell(int x, int y) const { return (y + 1) * stride_ + (x + 1); }
  int CellX(int cell) const { return cell % stride_ - 1; }
  int CellY(int cell) const { return cell / stride_ - 1; }
  // The search core: returns the reached goal cell (or -1). `heuristic_goal` >= 0 selects A*
  // towards that cell; -1 runs Dijkstra to the nearest cell marked in goal_stamp_ with goal_set_.
  int Search(int start, int heuristic_goal, int* expanded);
  // The path from the search's start to `goal` by the parent links.
  AStarPath BuildPath(int goal, const Vec2& start_point, bool start_exact, const Vec2& goal_point,
                      bool goal_exact, int expanded) const;
  bool LineTraversable(int x0, int y0, int x1, int y1, float min_clearance_m) const;
  void ComputeClearance();

  AStarParams params_;
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;  // width_ + 2
  double resolution_m_ = 0.05;
  Vec2 origin_;
  std::vector<uint8_t> traversable_;
  std::vector<float> clearance_m_;
  // Cost per unit of step length entering the cell: resolution * (1 + clearance penalty);
  // 0 for a blocked cell.
  std::vector<float> step_cost_;

  // Search scratch, reused across queries: a stamp per cell marks it as touched by the
  // current search instead of clearing the arrays. One 16-byte struct per cell.
  struct CellState {
    float g;
    uint32_t stamp;   // g and parent are valid when stamp == stamp_
    uint32_t closed;  // expanded when closed == stamp_
    int parent;
  };
  std::vector<CellState> state_;
  std::vector<uint32_t> goal_stamp_;
  std::vector<int> goal_index_;
  std::vector<uint64_t> heap_;  // binary min-heap of (f, cell) keys
  uint32_t stamp_ = 0;          // the current search's mark in state_
  uint32_t goal_set_ = 0;       // the current goal set's mark in goal_stamp_
};

}  // namespace semloc
