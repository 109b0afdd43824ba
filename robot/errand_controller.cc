#include "robot/errand_controller.h"

#include <utility>

namespace semloc {

ErrandController::ErrandController(const OccupancyGrid& config_space, const RobotDescription& robot,
                                   const ErrandParams& params)
    : robot_(robot),
      params_(params),
      planner_(config_space, params.planner),
      follower_(robot, params.follower),
      rng_(params.seed, 0xe44d) {}

bool ErrandController::NextErrand(const Vec2& from, double time_s) {
  if (!reachable_known_) {
    reachable_known_ = true;
    const std::optional<CellIndex> start = planner_.SnapToTraversable(from);
    if (start) {
      const std::vector<uint8_t> reachable = planner_.ReachableFrom(*start);
      for (size_t i = 0; i < reachable.size(); ++i) {
        if (reachable[i]) reachable_cells_.push_back(static_cast<uint32_t>(i));
      }
    }
  }
  if (reachable_cells_.empty()) return false;
  const int width = planner_.Width();
  // Uniform over the reachable cells, redrawn while nearer than min_goal_distance_m; the
  // farthest draw when none is that far (a small building).
  Vec2 goal;
  double best_d = -1.0;
  for (int draw = 0; draw < params_.max_goal_draws; ++draw) {
    const uint32_t cell = reachable_cells_[rng_.UniformInt(reachable_cells_.size())];
    const Vec2 c = planner_.CellCentre(static_cast<int>(cell % static_cast<uint32_t>(width)),
                                       static_cast<int>(cell / static_cast<uint32_t>(width)));
    const double d = (c - from).Norm();
    if (d > best_d) {
      best_d = d;
      goal = c;
    }
    if (d >= params_.min_goal_distance_m) break;
  }
  AStarPath path = planner_.Plan(from, goal);
  ++goals_drawn_;
  goals_.push_back(goal);
  if (!path.Found()) return false;
  follower_.SetPath(std::move(path.points), last_);
  best_remaining_m_ = follower_.RemainingDistanceM();
  last_progress_s_ = time_s;
  return true;
}

VelocityCommand ErrandController::Update(const ControllerInput& in) {
  if (active_) {
    last_ = follower_.Update(in);
    if (follower_.Done()) {
      ++goals_reached_;
      active_ = false;
    } else if (follower_.RemainingDistanceM() < best_remaining_m_ - 0.1) {
      best_remaining_m_ = follower_.RemainingDistanceM();
      last_progress_s_ = in.time_s;
    } else if (in.time_s - last_progress_s_ > params_.stall_timeout_s) {
      active_ = false;
    }
    if (active_) return last_;
  }
  // A few draws per tick at most: a goal whose path is not found (the snap failed) is
  // replaced at the next tick.
  active_ = NextErrand(in.pose.Position(), in.time_s);
  last_ = active_ ? follower_.Update(in) : LimitVelocityCommand({}, last_, robot_, in.dt_s);
  return last_;
}

}  // namespace semloc
