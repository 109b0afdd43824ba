// The physical world: a top-down Box2D 2.4.1 world (zero gravity) built from a World.
//
// What exists becomes fixtures, in a fixed order (wall pieces, then objects in World order, then
// the robot) so that identical call sequences give identical bytes:
//  - every solid wall piece (doors cut out) is a box of its length x thickness;
//  - every static object gets one fixture per part that matters: parts whose z-range meets the
//    robot's height band block the robot, parts that cut the scan plane are seen by the lidar. A
//    table is four small leg circles for both, its top neither;
//  - all these static fixtures hang off one static body at the origin, in world coordinates.
//    Box2D's step walks every body (island flags, TOI sweeps, force clearing) but never a static
//    body's fixtures, so one body of ~2600 fixtures (a 200-room hotel) costs what one body costs,
//    where a body per wall piece and per object (~1600 bodies) cost most of the step;
//  - every dynamic object (a person) walks its waypoint loop at speed_mps, its path computed
//    in double. Only a person near the robot is in the Box2D step, as a kinematic body of its
//    leg circles steered onto the path by velocity, so that the contact solver pushes the robot
//    aside as a walking person would. A person farther away than robot and person could close
//    in person_wake_horizon_s is a disabled body (no broadphase proxies, no island): Box2D
//    never sees it, and it costs no more than its path arithmetic. Sensing and PoseIsFree see
//    every person where the path puts it, near or far, with the same Box2D shape tests;
//  - the robot is a dynamic body with the footprint box of its RobotDescription, driven by a
//    body-frame velocity command. Box2D's contact solver stops it at obstacles.
//
// Fixture categories keep the two roles apart: collisions pair the robot only with "blocks
// the robot" fixtures, the scan ray cast sees only "cuts the scan plane" fixtures (and never
// the robot itself).
//
// Lifecycle per step (MVSim style): the caller sets the command (SetRobotVelocity), Step()
// re-applies it, moves the people toward their waypoints and integrates; sensors then read
// the world (RobotPose, CastScanRay, ScanFan).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "robot/robot_description.h"
#include "worlds/geometry.h"
#include "worlds/world.h"

class b2Body;
class b2World;
struct b2Transform;

namespace semloc {

struct PhysicsParams {
  // Height of the lidar's scan plane above the floor: parts whose z-range contains it are what
  // the lidar sees. Default: RobotDescription::lidar_height_m, the LDS-01 plane on a Waffle.
  double scan_plane_z_m = 0.17;
  // The robot's height band: a part whose z-range meets (robot_z_min_m, robot_z_max_m) blocks
  // the robot. Default 0..0.2 m: the Waffle's 0.141 m body (ROBOTIS e-Manual, 281 x 306 x
  // 141 mm) with the LDS-01 on top. A chair seat at 0.45 m passes over it; its legs do not.
  double robot_z_min_m = 0.0;
  double robot_z_max_m = 0.2;
  // Box2D solver iterations per step: the Box2D manual's recommended 8 and 3 ("Simulating the
  // World"). More iterations change nothing visible for one robot against static walls.
  int velocity_iterations = 8;
  int position_iterations = 3;
  // Coulomb friction of every fixture (Box2D mixes two as sqrt(a * b)). 0.3: dry plastic
  // bumper on painted plaster, a typical textbook value; it only matters when the robot
  // scrapes along a wall.
  double friction = 0.3;
  // How fast a walking person turns toward the next waypoint: 2 pi rad/s, an about-turn in
  // half a second (the people's position follows the loop exactly; only the heading lags).
  double person_max_turn_radps = 2.0 * M_PI;
  // A person joins the Box2D step when the gap between its bounding circle and the robot's
  // could close within this time at the person's speed plus the robot's commanded speed (plus
  // two steps, plus 0.1 m), and leaves it 0.2 m beyond that. 0.25 s: at walking speed
  // (1.4 m/s) and the Waffle's 0.26 m/s a person joins about 0.5 m before it could touch the
  // robot, 25 steps of 100 Hz to spare; a contact needs only the step in which it forms.
  double person_wake_horizon_s = 0.25;
  // People yield to the robot: a person stops when the gap between its bounding circle and
  // the robot's, ahead of it (within person_yield_cone_rad of its heading), is below
  // person_yield_gap_m, and walks on once the robot has moved out of the way, or after
  // person_max_wait_s (then it walks as if the robot were not there, so a robot parked in a
  // doorway cannot stop a walk for ever). 0.45 m: the near edge of the personal distance
  // people keep from one another (Hall, "The Hidden Dimension", 1966: 0.45-1.2 m); +-60
  // degrees: the sector ahead that pedestrians watch when steering around others. Without
  // yielding a walking person, a kinematic body, shoves the robot aside (up to 0.6 m between
  // two scans), which no wheel odometry records. person_yield_gap_m 0: people do not yield.
  double person_yield_gap_m = 0.45;
  double person_yield_cone_rad = M_PI / 3.0;
  double person_max_wait_s = 5.0;
};

// Default physics step: 100 Hz, fine enough that the robot at 0.26 m/s moves 2.6 mm a step.
inline constexpr double kPhysicsStepS = 0.01;

// What a ray hit.
enum class SurfaceKind : uint8_t { kNone, kWall, kObject };

struct RayHit {
  double range_m = std::numeric_limits<double>::infinity();  // +inf: nothing within max range
  SurfaceKind kind = SurfaceKind::kNone;
  int index = -1;  // index into World::walls (kWall) or World::objects (kObject)
};

class PhysicsWorld {
 public:
  // Builds the bodies of `world` (copied where needed; the World may go away afterwards) and
  // the robot of `robot` at the origin; place it with ResetRobot before stepping.
  PhysicsWorld(const World& world, const RobotDescription& robot, const PhysicsParams& params = {});
  ~PhysicsWorld();
  PhysicsWorld(PhysicsWorld&&) noexcept;
  PhysicsWorld& operator=(PhysicsWorld&&) noexcept;
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  const PhysicsParams& params() const { return params_; }
  const RobotDescription& robot() const { return robot_; }
  double ScanPlaneZ() const { return params_.scan_plane_z_m; }

  // Advances the world by dt_s: applies the robot's velocity command, steers every person
  // toward its next waypoint, then one Box2D step. dt_s in (0, 1) s (std::invalid_argument).
  void Step(double dt_s = kPhysicsStepS);
  // Simulated time: the sum of all dt_s since construction.
  double TimeS() const { return time_s_; }

  // Robot ------------------------------------------------------------------------------------
  // Teleports the robot's base frame to `pose` and zeroes its velocity and command.
  void ResetRobot(const Pose2& pose);
  // The command, in the base frame: forward speed v_mps along +x, yaw rate w_radps about the
  // base origin (the wheel axle). It holds until changed; Step() re-applies it every step so
  // that a contact stops the robot only while the contact lasts.
  void SetRobotVelocity(double v_mps, double w_radps);
  // The true pose of the base frame.
  Pose2 RobotPose() const;
  // The true velocity of the base frame, in the base frame (v forward, w yaw rate).
  void RobotVelocity(double* v_mps, double* w_radps) const;
  // True when the robot's footprint touches an obstacle after the last step.
  bool RobotInContact() const;
  // True when the robot's footprint at `pose`, grown by clearance_m, overlaps no fixture that
  // blocks the robot (walls, furniture parts in the height band, people where they stand now).
  bool PoseIsFree(const Pose2& pose, double clearance_m = 0.0) const;

  // Sensing ----------------------------------------------------------------------------------
  // The closest surface cutting the scan plane along the ray origin + t * unit_dir,
  // 0 < t <= max_range_m. The robot's own body is never hit. A ray starting inside an
  // obstacle does not see that obstacle (Box2D's ray cast reports entries only). Of two
  // equally close surfaces the one of the lower (kind, index) tag wins.
  //
  // One b2World::RayCast through the broadphase tree per call: the reference a whole scan is
  // checked against. A scan casts through ScanFan (sim/scan_fan.h), which gives the same hits
  // bit for bit about four times faster.
  RayHit CastScanRay(const Vec2& origin, const Vec2& unit_dir, double max_range_m) const;

  // People ----------------------------------------------------------------------------------
  size_t PeopleCount() const { return people_.size(); }
  Pose2 PersonPose(size_t i) const;
  // Index into World::objects of person i.
  int PersonObjectIndex(size_t i) const { return people_[i].object_index; }
  // Writes every person's current pose into world.objects (the World it was built from).
  void WriteDynamicPoses(World& world) const;
  // True while person i is in the Box2D step (near the robot).
  bool PersonInStep(size_t i) const { return people_[i].in_step; }

 private:
  friend class ScanFan;  // casts a scan against world_, static_body_ and people_

  // A person's walk along its loop, kept in double so the path is exact.
  struct Walker {
    b2Body* body = nullptr;
    int object_index = -1;
    std::vector<Vec2> waypoints;
    double speed_mps = 0.0;
    size_t target = 0;
    Vec2 position;
    double yaw_rad = 0.0;       // heading of the current leg
    bool leg_heading = false;   // yaw_rad is the current leg's heading
    double body_yaw_rad = 0.0;  // the heading shown, turning toward yaw_rad at a bounded rate
    double reach_m = 0.0;       // radius about position of a circle holding every leg
    bool in_step = false;       // the body is enabled and steered by velocity
    double waited_s = 0.0;      // how long it has stood yielding to the robot
  };

  // The static body, created on first use.
  b2Body* StaticBody();
  void BuildWalls(const World& world);
  void BuildObjects(const World& world);
  void BuildRobot();
  // Walks person w along its loop by dt_s, turning its shown heading toward the leg's.
  void WalkPath(Walker& w, double dt_s) const;
  // Whether person w stands this step to let the robot by (person_yield_gap_m).
  bool YieldsToRobot(Walker& w, double dt_s) const;
  // Moves person w into or out of the Box2D step by its distance from the robot, and steers an
  // enabled body onto the path.
  void SteerBody(Walker& w, double dt_s);
  void ApplyRobotCommand(double dt_s);
  // Where person i's legs are: its body's transform while in the step, else its path pose.
  b2Transform PersonTransform(size_t i) const;

  PhysicsParams params_;
  RobotDescription robot_;
  std::unique_ptr<b2World> world_;
  b2Body* static_body_ = nullptr;
  b2Body* robot_body_ = nullptr;
  double robot_reach_m_ = 0.0;  // radius about the base origin of a circle holding the footprint
  std::vector<Walker> people_;
  double cmd_v_mps_ = 0.0;
  double cmd_w_radps_ = 0.0;
  double time_s_ = 0.0;
};

}  // namespace semloc
