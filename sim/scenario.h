// Scenario files: everything one headless run needs — the world, the robot, its sensors, the
// start, the controller, the duration and the seed (README, "Scenario file format").
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/command_sequence.h"
#include "robot/controller.h"
#include "robot/coverage_tour.h"
#include "robot/wander_controller.h"
#include "robot/waypoint_follower.h"
#include "sim/simulation.h"
#include "worlds/world.h"
#include "worlds/yaml_reader.h"

namespace semloc {

enum class ControllerType { kWander, kWaypoints, kTour, kCommands, kNone };

struct ControllerSpec {
  ControllerType type = ControllerType::kWander;
  std::vector<Vec2> waypoints;
  bool loop = false;  // waypoints: start over at the end
  std::vector<TimedCommand> commands;
  WanderParams wander;
  WaypointFollowerParams follower;
  CoverageTourParams tour;
};

struct Scenario {
  std::string source;             // the file it came from
  std::string name;               // `name:`, or the file's stem
  std::string world_source;       // the world file, or "generated:<template>"
  World world;
  SimulationParams sim;
  std::optional<Pose2> start;     // nullopt: a random free pose drawn from the seed
  ControllerSpec controller;
  double duration_s = 60.0;
  uint64_t seed = 0;
  std::optional<YamlField> expect;  // scenario expectations (semloc scenario check)
};

// Parses and checks a scenario; paths inside are relative to the scenario file.
// Throws InputError naming the file, line and field.
Scenario LoadScenario(const std::string& path);
Scenario ParseScenario(const YamlField& root, const std::string& base_dir);

// Parsers for the parameter blocks (keys are the struct's field names; unknown keys are
// errors). Missing keys keep the defaults passed in.
LidarParams ParseLidarParams(const YamlField& f, LidarParams defaults);

// A random pose whose footprint (plus clearance) is free, inside a room, uniform heading.
Pose2 DrawFreePose(const World& world, const PhysicsWorld& physics, Rng& rng,
                   double clearance_m = 0.05);

// A robot wandering `world` (WanderController with `seed`) from a free pose drawn from the
// stream (seed, pose_stream): the set-up of the speed benchmarks.
std::unique_ptr<Simulation> MakeWanderingSimulation(const World& world,
                                                    const SimulationParams& params,
                                                    uint64_t seed, uint64_t pose_stream);

// The controller a scenario asks for, ready to run from `start`.
std::unique_ptr<Controller> MakeController(const Scenario& scenario, const Pose2& start);

}  // namespace semloc
