// A mapping tour that shows the camera every room: for each non-corridor room a few interior
// viewpoints from which one full in-place turn sees the whole room within the camera's range,
// the rooms ordered greedily nearest-next by A* path cost, and A* paths between successive
// viewpoints (the corridors are covered on the way). Planned once, at construction.
#pragma once

#include <vector>

#include "robot/astar_planner.h"
#include "robot/controller.h"
#include "robot/robot_description.h"
#include "robot/waypoint_follower.h"
#include "worlds/occupancy_grid.h"
#include "worlds/world.h"

namespace semloc {

struct CoverageTourParams {
  // A viewpoint covers the room points within this distance: the camera's range_max (a
  // RealSense D435 is used at 0.3-4 m). Points nearer than the 0.3 m minimum are where the
  // robot stands and are not asked for.
  double view_range_m = 4.0;
  // The points to cover stand this far inside the room's walls: what the camera must see is
  // the furniture, whose faces stand off the wall by at least about this much.
  double target_wall_inset_m = 0.3;
  int max_viewpoints_per_room = 4;
  double viewpoint_spacing_m = 0.25;  // lattice of candidate viewpoints in a room
  double target_spacing_m = 0.5;      // lattice of room points that must be covered
  // One full turn per viewpoint, slow enough for the camera (~0.6 rad/s: 10 s per turn, a
  // 30 fps camera sees a new frame every 1.1 degrees).
  double spin_w_radps = 0.6;
  double spin_angle_rad = 2.0 * M_PI;
  // A leg is re-planned from the robot's pose when it starts farther than this from the
  // leg's first point (the pose under physics drifts from the plan).
  double replan_distance_m = 0.3;
  // A leg that makes no 0.1 m of progress for this long (the robot is stuck on something the
  // plan did not know) is re-planned from the pose; after max_replans_per_stop the stop is
  // skipped and reported in SkippedStops().
  double stall_timeout_s = 30.0;
  int max_replans_per_stop = 3;
  AStarParams planner;
  WaypointFollowerParams follower;
};

struct TourStop {
  int room_id = -1;
  Vec2 viewpoint;
  std::vector<Vec2> path;  // from the previous stop (the start for the first) to viewpoint
};

class CoverageTour : public Controller {
 public:
  // `config_space`: the robot's configuration-space grid (ConfigurationSpace).
  CoverageTour(const World& world, const OccupancyGrid& config_space, const Pose2& start,
               const RobotDescription& robot, const CoverageTourParams& params = {});

  VelocityCommand Update(const ControllerInput& in) override;
  bool Done() const override { return next_stop_ >= stops_.size(); }

  const std::vector<TourStop>& Stops() const { return stops_; }
  // Ids of non-corridor rooms with no viewpoint reachable from the start (not in the tour).
  const std::vector<int>& UnreachableRooms() const { return unreachable_rooms_; }
  // Sum of the planned path lengths.
  double PlannedLengthM() const { return planned_length_m_; }
  // Index into Stops() of the stop being driven to or turned at.
  size_t CurrentStop() const { return next_stop_; }
  // Indices into Stops() given up after repeated stalls.
  const std::vector<size_t>& SkippedStops() const { return skipped_stops_; }

 private:
  enum class Phase { kStartLeg, kDriving, kSpinning };

  // Viewpoints of one room, the first the reachable cell nearest the room's centroid.
  std::vector<Vec2> RoomViewpoints(const Room& room, const std::vector<uint8_t>& reachable) const;
  void PlanTour(const World& world, const Pose2& start);
  // Follows `path` to the current stop, resetting the stall watch.
  void StartLeg(std::vector<Vec2> path, double time_s);

  RobotDescription robot_;
  CoverageTourParams params_;
  AStarPlanner planner_;
  WaypointFollower follower_;
  std::vector<TourStop> stops_;
  std::vector<int> unreachable_rooms_;
  double planned_length_m_ = 0.0;

  size_t next_stop_ = 0;
  Phase phase_ = Phase::kStartLeg;
  std::vector<size_t> skipped_stops_;
  double best_remaining_m_ = 0.0;
  double last_progress_s_ = 0.0;
  int replans_ = 0;
  double spun_rad_ = 0.0;
  double last_yaw_rad_ = 0.0;
  VelocityCommand last_;
};

}  // namespace semloc
