#include "robot/astar_planner.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include "worlds/rasterize.h"

namespace semloc {

OccupancyGrid ConfigurationSpace(const World& world, const RobotDescription& robot) {
  RasterizeOptions o;
  o.resolution_m = 0.05;
  o.z_low_m = 0.0;
  o.z_high_m = 0.2;
  o.inflation_m = robot.CircumscribedRadius();
  return RasterizeWorld(world, o);
}

namespace {

constexpr float kSqrt2 = 1.41421356f;
constexpr float kInfinity = std::numeric_limits<float>::infinity();
// The eight moves: four orthogonal first, then the diagonals.
constexpr int kMoveX[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kMoveY[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr float kMoveLength[8] = {1, 1, 1, 1, kSqrt2, kSqrt2, kSqrt2, kSqrt2};

// Open-list entries are one 64-bit key: the bits of f (a non-negative float, whose bit pattern
// orders like its value) above the cell index, so the heap compares plain integers and equal
// f resolve by cell index: the expansion order depends on nothing but the inputs.
uint64_t HeapKey(float f, int cell) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(cell);
}
int KeyCell(uint64_t key) { return static_cast<int>(key & 0xffffffffu); }

double PolylineLength(const std::vector<Vec2>& p) {
  double len = 0.0;
  for (size_t i = 1; i < p.size(); ++i) len += (p[i] - p[i - 1]).Norm();
  return len;
}

}  // namespace

AStarPlanner::AStarPlanner(const OccupancyGrid& grid, const AStarParams& params)
    : params_(params),
      width_(grid.width),
      height_(grid.height),
      stride_(grid.width + 2),
      resolution_m_(grid.resolution_m),
      origin_{grid.origin.x, grid.origin.y} {
  const size_t n = static_cast<size_t>(stride_) * (height_ + 2);
  traversable_.assign(n, 0);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) traversable_[Cell(x, y)] = grid.At(x, y) == kCellFree ? 1 : 0;
  }
  ComputeClearance();
  step_cost_.assign(n, 0.0f);
  const double d0 = params_.clearance_cost_distance_m;
  for (size_t i = 0; i < n; ++i) {
    if (!traversable_[i]) continue;
    const double d = clearance_m_[i];
    const double penalty =
        (d0 > 0.0 && d < d0) ? params_.clearance_cost_weight * (1.0 - d / d0) : 0.0;
    step_cost_[i] = static_cast<float>(resolution_m_ * (1.0 + penalty));
  }
  state_.assign(n, CellState{kInfinity, 0, 0, -1});
  goal_stamp_.assign(n, 0);
  goal_index_.assign(n, -1);
}

void AStarPlanner::ComputeClearance() {
  // Two-pass chamfer distance transform with weights 1 and sqrt(2) (Borgefors 1986): a
  // forward raster pass propagates from the lower-left neighbours, a backward pass from the
  // upper-right ones. Blocked cells, and the border beyond the grid, are the seeds.
  const size_t n = traversable_.size();
  std::vector<float> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = traversable_[i] ? kInfinity : 0.0f;
  const int s = stride_;
  for (int y = 0; y < height_; ++y) {
    for (int i = Cell(0, y), end = i + width_; i < end; ++i) {
      if (d[i] == 0.0f) continue;
      d[i] = std::min(
          {d[i], d[i - 1] + 1.0f, d[i - s] + 1.0f, d[i - s - 1] + kSqrt2, d[i - s + 1] + kSqrt2});
    }
  }
  for (int y = height_ - 1; y >= 0; --y) {
    for (int i = Cell(width_ - 1, y), end = i - width_; i > end; --i) {
      if (d[i] == 0.0f) continue;
      d[i] = std::min(
          {d[i], d[i + 1] + 1.0f, d[i + s] + 1.0f, d[i + s + 1] + kSqrt2, d[i + s - 1] + kSqrt2});
    }
  }
  clearance_m_.resize(n);
  for (size_t i = 0; i < n; ++i) clearance_m_[i] = d[i] * static_cast<float>(resolution_m_);
}

CellIndex AStarPlanner::WorldToCell(const Vec2& p) const {
  return {static_cast<int>(std::floor((p.x - origin_.x) / resolution_m_)),
          static_cast<int>(std::floor((p.y - origin_.y) / resolution_m_))};
}

Vec2 AStarPlanner::CellCentre(int x, int y) const {
  return {origin_.x + (x + 0.5) * resolution_m_, origin_.y + (y + 0.5) * resolution_m_};
}

std::optional<CellIndex> AStarPlanner::SnapToTraversable(const Vec2& p) const {
  const CellIndex c = WorldToCell(p);
  if (Traversable(c.x, c.y)) return c;
  const int r = static_cast<int>(std::ceil(params_.snap_radius_m / resolution_m_));
  const double r2 = params_.snap_radius_m * params_.snap_radius_m;
  std::optional<CellIndex> best;
  double best_d2 = r2;
  for (int y = c.y - r; y <= c.y + r; ++y) {
    for (int x = c.x - r; x <= c.x + r; ++x) {
      if (!Traversable(x, y)) continue;
      const Vec2 q = CellCentre(x, y);
      const double d2 = (q - p).Dot(q - p);
      if (d2 <= best_d2 && (!best || d2 < best_d2)) {
        best_d2 = d2;
        best = CellIndex{x, y};
      }
    }
  }
  return best;
}

std::vector<uint8_t> AStarPlanner::ReachableFrom(const CellIndex& seed) const {
  if (!Traversable(seed.x, seed.y)) return {};
  std::vector<uint8_t> reached(static_cast<size_t>(width_) * height_, 0);
  auto mark = [&](int cell) -> uint8_t& {
    return reached[static_cast<size_t>(CellY(cell)) * width_ + CellX(cell)];
  };
  std::vector<int> stack{Cell(seed.x, seed.y)};
  mark(stack.back()) = 1;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    for (int m = 0; m < 8; ++m) {
      const int dx = kMoveX[m], dy = kMoveY[m] * stride_;
      const int ni = cell + dx + dy;
      if (!traversable_[ni]) continue;
      if (m >= 4 && !(traversable_[cell + dx] && traversable_[cell + dy])) continue;
      uint8_t& r = mark(ni);
      if (r) continue;
      r = 1;
      stack.push_back(ni);
    }
  }
  return reached;
}

int AStarPlanner::Search(int start, int heuristic_goal, int* expanded) {
  // Algorithm A* (Hart, Nilsson & Raphael 1968) with lazy deletion: a cell may sit in the
  // heap several times; entries of cells already expanded are skipped when popped. The
  // octile heuristic is consistent with costs >= step length, so a cell's first expansion
  // has its least cost and it is closed from then on.
  // Written plainly on flat arrays: this loop is the planner's whole cost.
  if (++stamp_ == 0) {  // wrapped: forget every stamp
    for (CellState& s : state_) s.stamp = s.closed = 0;
    stamp_ = 1;
  }
  const bool astar = heuristic_goal >= 0;
  const int gx = astar ? CellX(heuristic_goal) : 0;
  const int gy = astar ? CellY(heuristic_goal) : 0;
  const float res = static_cast<float>(resolution_m_);
  auto heuristic = [&](int x, int y) -> float {
    if (!astar) return 0.0f;
    const int dx = std::abs(x - gx), dy = std::abs(y - gy);
    return res * (static_cast<float>(std::max(dx, dy)) +
                  (kSqrt2 - 1.0f) * static_cast<float>(std::min(dx, dy)));
  };
  int offset[8];
  for (int m = 0; m < 8; ++m) offset[m] = kMoveX[m] + kMoveY[m] * stride_;

  heap_.clear();
  state_[start] = {0.0f, stamp_, 0, -1};
  heap_.push_back(HeapKey(heuristic(CellX(start), CellY(start)), start));
  int count = 0;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<uint64_t>{});
    const uint64_t key = heap_.back();
    heap_.pop_back();
    const int cell = KeyCell(key);
    const int x = CellX(cell), y = CellY(cell);
    CellState& current = state_[cell];
    if (current.closed == stamp_) continue;  // stale: expanded already with a lower f
    current.closed = stamp_;
    const float g0 = current.g;
    ++count;
    if (astar ? cell == heuristic_goal : goal_stamp_[cell] == goal_set_) {
      *expanded = count;
      return cell;
    }
    for (int m = 0; m < 8; ++m) {
      const int ni = cell + offset[m];
      const float step = step_cost_[ni];
      if (step == 0.0f) continue;  // blocked (the border too)
      // No corner cutting: a diagonal move needs both orthogonal neighbours free.
      if (m >= 4 && !(traversable_[cell + kMoveX[m]] && traversable_[cell + kMoveY[m] * stride_])) {
        continue;
      }
      const float g = g0 + kMoveLength[m] * step;
      CellState& s = state_[ni];
      if (s.stamp == stamp_ && (g >= s.g || s.closed == stamp_)) continue;
      s.g = g;
      s.stamp = stamp_;
      s.parent = cell;
      heap_.push_back(HeapKey(g + heuristic(x + kMoveX[m], y + kMoveY[m]), ni));
      std::push_heap(heap_.begin(), heap_.end(), std::greater<uint64_t>{});
    }
  }
  *expanded = count;
  return -1;
}

bool AStarPlanner::LineTraversable(int x0, int y0, int x1, int y1, float min_clearance_m) const {
  // Every cell the segment between the two cell centres touches (a supercover traversal in
  // the manner of Amanatides & Woo 1987); at an exact corner crossing both side cells count.
  auto ok = [&](int x, int y) {
    return Traversable(x, y) && clearance_m_[Cell(x, y)] >= min_clearance_m;
  };
  const int dx = std::abs(x1 - x0), dy = std::abs(y1 - y0);
  const int sx = x1 > x0 ? 1 : -1, sy = y1 > y0 ? 1 : -1;
  // err compares the parameter distances to the next vertical and horizontal cell edge.
  int err = dx - dy;
  int x = x0, y = y0;
  while (true) {
    if (!ok(x, y)) return false;
    if (x == x1 && y == y1) return true;
    if (err > 0) {
      x += sx;
      err -= 2 * dy;
    } else if (err < 0) {
      y += sy;
      err += 2 * dx;
    } else {
      if (!ok(x + sx, y) || !ok(x, y + sy)) return false;
      x += sx;
      y += sy;
      err += 2 * dx - 2 * dy;
    }
  }
}

AStarPath AStarPlanner::BuildPath(int goal, const Vec2& start_point, bool start_exact,
                                  const Vec2& goal_point, bool goal_exact, int expanded) const {
  AStarPath path;
  path.expanded_cells = expanded;
  path.cost = state_[goal].g;
  std::vector<int> cells;
  for (int c = goal; c != -1; c = state_[c].parent) cells.push_back(c);
  std::reverse(cells.begin(), cells.end());
  for (size_t i = 1; i < cells.size(); ++i) {
    const bool diagonal =
        CellX(cells[i]) != CellX(cells[i - 1]) && CellY(cells[i]) != CellY(cells[i - 1]);
    path.cell_path_length_m += resolution_m_ * (diagonal ? std::sqrt(2.0) : 1.0);
  }

  std::vector<int> kept;  // indices into `cells`
  if (!params_.simplify || cells.size() <= 2) {
    for (size_t i = 0; i < cells.size(); ++i) kept.push_back(static_cast<int>(i));
  } else {
    // 1. Corners: the cells where the move direction changes.
    std::vector<int> corners{0};
    for (size_t i = 1; i + 1 < cells.size(); ++i) {
      const int d0 = cells[i] - cells[i - 1], d1 = cells[i + 1] - cells[i];
      if (d0 != d1) corners.push_back(static_cast<int>(i));
    }
    corners.push_back(static_cast<int>(cells.size()) - 1);
    // 2. Greedy line-of-sight shortcut over the corners: from each anchor, reach the farthest
    // corner in view whose segment stays as far from obstacles as the cell path it replaces
    // (less one cell, so a staircase may straighten into its line).
    const float slack = static_cast<float>(resolution_m_);
    kept.push_back(0);
    size_t anchor = 0;
    while (corners[anchor] != corners.back()) {
      const int ax = CellX(cells[corners[anchor]]), ay = CellY(cells[corners[anchor]]);
      float min_clear = kInfinity;
      int scanned = corners[anchor];
      size_t best = anchor + 1;
      for (size_t k = anchor + 1; k < corners.size(); ++k) {
        for (; scanned <= corners[k]; ++scanned) {
          min_clear = std::min(min_clear, clearance_m_[cells[scanned]]);
        }
        const int bx = CellX(cells[corners[k]]), by = CellY(cells[corners[k]]);
        if (k == anchor + 1 || LineTraversable(ax, ay, bx, by, min_clear - slack)) {
          best = k;
        } else {
          break;
        }
      }
      kept.push_back(corners[best]);
      anchor = best;
    }
  }
  for (int i : kept) {
    const int c = cells[i];
    path.points.push_back(CellCentre(CellX(c), CellY(c)));
  }
  if (path.points.size() == 1) path.points.push_back(path.points.front());  // start == goal
  if (start_exact) path.points.front() = start_point;
  if (goal_exact) path.points.back() = goal_point;
  path.length_m = PolylineLength(path.points);
  return path;
}

AStarPath AStarPlanner::Plan(const Vec2& start, const Vec2& goal) {
  const std::optional<CellIndex> s = SnapToTraversable(start);
  const std::optional<CellIndex> g = SnapToTraversable(goal);
  if (!s || !g) return {};
  const int si = Cell(s->x, s->y);
  const int gi = Cell(g->x, g->y);
  int expanded = 0;
  const int reached = Search(si, gi, &expanded);
  if (reached < 0) {
    AStarPath none;
    none.expanded_cells = expanded;
    return none;
  }
  return BuildPath(reached, start, s == WorldToCell(start), goal, g == WorldToCell(goal), expanded);
}

AStarPath AStarPlanner::PlanToNearest(const Vec2& start, const std::vector<Vec2>& goals,
                                      int* reached_goal) {
  *reached_goal = -1;
  const std::optional<CellIndex> s = SnapToTraversable(start);
  if (!s) return {};
  if (++goal_set_ == 0) {  // wrapped: forget every mark
    std::fill(goal_stamp_.begin(), goal_stamp_.end(), 0);
    goal_set_ = 1;
  }
  std::vector<std::optional<CellIndex>> snapped(goals.size());
  bool any = false;
  for (size_t k = goals.size(); k-- > 0;) {  // descending, so the lowest index wins a cell
    snapped[k] = SnapToTraversable(goals[k]);
    if (!snapped[k]) continue;
    const int ci = Cell(snapped[k]->x, snapped[k]->y);
    goal_stamp_[ci] = goal_set_;
    goal_index_[ci] = static_cast<int>(k);
    any = true;
  }
  if (!any) return {};
  const int si = Cell(s->x, s->y);
  int expanded = 0;
  const int reached = Search(si, -1, &expanded);
  if (reached < 0) {
    AStarPath none;
    none.expanded_cells = expanded;
    return none;
  }
  const int k = goal_index_[reached];
  *reached_goal = k;
  return BuildPath(reached, start, s == WorldToCell(start), goals[k],
                   snapped[k] == WorldToCell(goals[k]), expanded);
}

}  // namespace semloc
