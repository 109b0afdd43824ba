// Errands through a building, for localization trials: the robot drives to a seeded random
// goal in the free space it can reach, at least min_goal_distance_m away, along an A* path
// (astar_planner.h) tracked by regulated pure pursuit (waypoint_follower.h); on arrival, or
// when it stalls, it draws the next goal. A service robot's motion: it leaves the room it
// starts in and passes corridors and doors, which is what breaks the tie between identical
// rooms, where the wander controller's local random walk mostly stays put. It steers by the
// pose it is given (the simulator's ground truth, ControllerInput), so it is the same for
// every method under test; same seed and inputs, same commands.
#pragma once

#include <cstdint>
#include <vector>

#include "robot/astar_planner.h"
#include "robot/controller.h"
#include "robot/robot_description.h"
#include "robot/waypoint_follower.h"
#include "worlds/occupancy_grid.h"
#include "worlds/random.h"

namespace semloc {

struct ErrandParams {
  uint64_t seed = 0;
  // A goal lies at least this far (straight line) from where it is drawn: farther than a
  // hotel room is deep (5 m), so every errand leaves the room.
  double min_goal_distance_m = 6.0;
  int max_goal_draws = 200;  // cells drawn per goal before settling for the farthest
  // A leg that makes no 0.1 m of progress for this long is abandoned for a new goal.
  double stall_timeout_s = 20.0;
  AStarParams planner;
  WaypointFollowerParams follower;
};

class ErrandController : public Controller {
 public:
  // `config_space`: the robot's configuration-space grid (ConfigurationSpace).
  ErrandController(const OccupancyGrid& config_space, const RobotDescription& robot,
                   const ErrandParams& params = {});

  VelocityCommand Update(const ControllerInput& in) override;
  // Errands never finish; the trial's duration ends them.
  bool Done() const override { return false; }

  int GoalsDrawn() const { return goals_drawn_; }
  int GoalsReached() const { return goals_reached_; }
  const std::vector<Vec2>& Goals() const { return goals_; }

 private:
  // Draws a goal reachable from `from` and starts following the path to it; false when the
  // robot stands on no traversable cell (it then stays still).
  bool NextErrand(const Vec2& from, double time_s);

  RobotDescription robot_;
  ErrandParams params_;
  AStarPlanner planner_;
  WaypointFollower follower_;
  Rng rng_;
  bool reachable_known_ = false;
  std::vector<uint32_t> reachable_cells_;  // traversable cells connected to the start
  bool active_ = false;
  double best_remaining_m_ = 0.0;
  double last_progress_s_ = 0.0;
  int goals_drawn_ = 0;
  int goals_reached_ = 0;
  std::vector<Vec2> goals_;
  VelocityCommand last_;
};

}  // namespace semloc
