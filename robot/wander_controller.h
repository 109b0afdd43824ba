// Wandering with obstacle avoidance from the lidar alone, to move the robot during
// localization trials without a map or a pose it could trust. A small dynamic window
// (Fox, Burgard & Thrun 1997): each tick it rolls out a fan of (v, w) arcs, keeps those whose
// whole horizon stays clear of every scan return by a margin around the robot's circumscribed
// disk, and picks the best by heading, clearance and speed. When no forward arc is clear it
// turns in place (always safe for a disk) until the way ahead opens. The wished-for heading
// changes at seeded random times, so a trial explores; same seed and inputs, same commands.
#pragma once

#include <cstdint>
#include <vector>

#include "robot/controller.h"
#include "robot/robot_description.h"
#include "worlds/geometry.h"
#include "worlds/random.h"

namespace semloc {

struct WanderParams {
  uint64_t seed = 0;
  double cruise_v_mps = 0.2;           // below the Waffle's 0.26 m/s, as TurtleBot3 nav (0.22)
  double max_w_radps = 1.0;            // turn rates sampled while driving
  double turn_in_place_w_radps = 0.8;  // when blocked
  double robot_radius_m = 0.0;         // 0: the robot's circumscribed radius
  double clearance_margin_m = 0.08;    // kept between the robot's disk and any return
  // Roll-out horizon and step (DWA's sim_time; dwb_local_planner uses 1.7 s, 0.1 s steps).
  double horizon_s = 2.0;
  double rollout_step_s = 0.1;
  int v_samples = 3;   // cruise / n, 2 cruise / n, ..., cruise
  int w_samples = 11;  // evenly over [-max_w, max_w]
  // The DWA objective of Fox et al. 1997, alpha * heading + beta * clearance + gamma * speed,
  // each term in [0, 1]. Weights tuned on the generated worlds: heading leads, clearance
  // keeps the robot off walls, speed breaks ties. Clearance saturates at
  // clearance_saturation_m (beyond it a wall no longer matters).
  double heading_weight = 1.0;
  double clearance_weight = 0.6;
  double speed_weight = 0.3;
  double clearance_saturation_m = 0.8;
  // After turning away from a blockage, drive on only once an arc is clear for this many
  // horizons (hysteresis against stop-and-go at a wall); after a full turn, for one.
  double unblock_horizons = 2.0;
  // Random heading changes: exponential intervals with this mean, uniform change within
  // +-heading_change_max_rad.
  double heading_change_mean_interval_s = 20.0;
  double heading_change_max_rad = M_PI / 2.0;
  double far_range_m = 3.0;  // range cap when weighing which way is more open
};

class WanderController : public Controller {
 public:
  WanderController(const RobotDescription& robot, const WanderParams& params = {});

  // Without a scan the robot cannot see: it stops (zero velocity).
  VelocityCommand Update(const ControllerInput& in) override;
  // Wandering never finishes; the trial's duration ends it.
  bool Done() const override { return false; }

  bool Blocked() const { return blocked_; }
  double DesiredYawRad() const { return desired_yaw_rad_; }

 private:
  // Scan returns as points in the base frame, those beyond reach of any roll-out dropped.
  void CollectObstacles(const LaserScan& scan);
  // Smallest distance between the robot's disk and a return along the arc (v, w), sampled
  // every rollout_step_s from now (t = 0) to horizon_s.
  double ArcClearanceM(double v, double w, double horizon_s) const;
  // The admissible arc (clearance >= required_m over horizon_s) of the best objective for
  // heading towards desired_yaw_rad; false when none is admissible.
  bool BestArc(double yaw_rad, double desired_yaw_rad, double horizon_s, double required_m,
               VelocityCommand* best) const;
  // +1 to turn left (counter-clockwise), -1 right: towards the more open half of the scan.
  int OpenSide(const LaserScan& scan) const;

  RobotDescription robot_;
  WanderParams params_;
  double radius_m_ = 0.0;
  Rng rng_;
  bool started_ = false;
  double desired_yaw_rad_ = 0.0;
  double next_heading_change_s_ = 0.0;
  bool blocked_ = false;
  int turn_sign_ = 1;
  double blocked_turn_rad_ = 0.0;  // turned in place since blocked
  double last_yaw_rad_ = 0.0;
  // The returns in the base frame as a structure of arrays (float: millimetre precision is
  // plenty), so the clearance loop over them vectorizes.
  std::vector<float> obstacle_x_, obstacle_y_;
  // Scratch of ArcClearanceM: the returns near one arc, kept to avoid allocating per arc.
  mutable std::vector<float> nearby_x_, nearby_y_;
  VelocityCommand last_;
  VelocityCommand chosen_;             // the arc chosen at the last scan
  double last_scan_stamp_s_ = -1e300;  // the scan it was chosen on
};

}  // namespace semloc
