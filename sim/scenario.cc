#include "sim/scenario.h"

#include <cmath>
#include <filesystem>

#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/rasterize.h"
#include "worlds/world_io.h"

namespace semloc {

namespace {

Pose2 ReadPose(const YamlField& f) {
  const auto v = f.AsDoubles(3);
  return {v[0], v[1], v[2]};
}

Vec2 ReadPoint(const YamlField& f) {
  const auto v = f.AsDoubles(2);
  return {v[0], v[1]};
}

World LoadOrGenerateWorld(const YamlField& root, const std::string& base_dir, std::string* src) {
  if (root.Has("world") == root.Has("generate")) {
    root.Fail("give exactly one of 'world' (a world file) and 'generate' (generator options)");
  }
  if (root.Has("world")) {
    const YamlField f = root["world"];
    std::filesystem::path p(f.AsString());
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    if (!std::filesystem::exists(p)) f.Fail("world file not found: " + p.string());
    *src = p.string();
    return LoadWorld(p.string());
  }
  const YamlField g = root["generate"];
  g.CheckKeys({"template", "rooms", "seed", "similarity", "people", "room_width_m", "room_depth_m",
               "corridor_width_m", "rooms_per_side", "door_width_m", "door_position", "jitter_m",
               "jitter_rad"});
  GeneratorParams p;
  p.template_name = g["template"].AsString();
  p.rooms = static_cast<int>(g.GetInt("rooms", 0));
  p.seed = static_cast<uint64_t>(g.GetInt("seed", 0));
  p.similarity = g.GetDouble("similarity", -1);
  p.people = static_cast<int>(g.GetInt("people", 0));
  p.room_width_m = g.GetDouble("room_width_m", 0);
  p.room_depth_m = g.GetDouble("room_depth_m", 0);
  p.corridor_width_m = g.GetDouble("corridor_width_m", 0);
  p.rooms_per_side = static_cast<int>(g.GetInt("rooms_per_side", 0));
  p.door_width_m = g.GetDouble("door_width_m", p.door_width_m);
  p.door_position = g.GetDouble("door_position", p.door_position);
  p.jitter_m = g.GetDouble("jitter_m", 0);
  p.jitter_rad = g.GetDouble("jitter_rad", 0);
  *src = "generated:" + p.template_name;
  try {
    return GenerateWorld(p);
  } catch (const InputError& e) {
    g.Fail(e.what());
  }
}

std::vector<TimedCommand> ReadCommands(const YamlField& f) {
  std::vector<TimedCommand> out;
  for (size_t i = 0; i < f.Size(); ++i) {
    const YamlField c = f.At(i);
    c.CheckKeys({"duration_s", "v_mps", "w_radps"});
    TimedCommand t;
    t.duration_s = c["duration_s"].AsDouble();
    if (t.duration_s <= 0) c["duration_s"].Fail("must be positive");
    t.command.v_mps = c.GetDouble("v_mps", 0);
    t.command.w_radps = c.GetDouble("w_radps", 0);
    out.push_back(t);
  }
  return out;
}

ControllerSpec ReadController(const YamlField& f) {
  f.CheckKeys({"type", "waypoints", "loop", "commands", "seed", "cruise_v_mps", "max_w_radps",
               "heading_change_mean_interval_s", "lookahead_m", "goal_tolerance_m", "view_range_m",
               "spin_w_radps"});
  ControllerSpec c;
  const std::string type = f["type"].AsString();
  if (type == "wander") {
    c.type = ControllerType::kWander;
    c.wander.seed = static_cast<uint64_t>(f.GetInt("seed", 0));
    c.wander.cruise_v_mps = f.GetDouble("cruise_v_mps", c.wander.cruise_v_mps);
    c.wander.max_w_radps = f.GetDouble("max_w_radps", c.wander.max_w_radps);
    c.wander.heading_change_mean_interval_s =
        f.GetDouble("heading_change_mean_interval_s", c.wander.heading_change_mean_interval_s);
    if (c.wander.cruise_v_mps <= 0) f["cruise_v_mps"].Fail("must be positive");
  } else if (type == "waypoints") {
    c.type = ControllerType::kWaypoints;
    const YamlField w = f["waypoints"];
    if (w.Size() == 0) w.Fail("needs at least one waypoint");
    for (size_t i = 0; i < w.Size(); ++i) c.waypoints.push_back(ReadPoint(w.At(i)));
    c.loop = f.GetBool("loop", false);
    c.follower.cruise_v_mps = f.GetDouble("cruise_v_mps", c.follower.cruise_v_mps);
    c.follower.lookahead_m = f.GetDouble("lookahead_m", c.follower.lookahead_m);
    c.follower.goal_tolerance_m = f.GetDouble("goal_tolerance_m", c.follower.goal_tolerance_m);
  } else if (type == "tour") {
    c.type = ControllerType::kTour;
    c.tour.view_range_m = f.GetDouble("view_range_m", c.tour.view_range_m);
    c.tour.spin_w_radps = f.GetDouble("spin_w_radps", c.tour.spin_w_radps);
  } else if (type == "commands") {
    c.type = ControllerType::kCommands;
    c.commands = ReadCommands(f["commands"]);
  } else if (type == "none") {
    c.type = ControllerType::kNone;
  } else {
    f["type"].Fail("unknown controller '" + type +
                   "' (expected wander, waypoints, tour, commands or none)");
  }
  return c;
}

// Drives the waypoints over and over: each lap starts from where the robot is.
class LoopingWaypoints : public Controller {
 public:
  LoopingWaypoints(std::vector<Vec2> waypoints, const RobotDescription& robot,
                   const WaypointFollowerParams& params)
      : waypoints_(std::move(waypoints)), follower_(robot, params) {}
  VelocityCommand Update(const ControllerInput& in) override {
    if (follower_.Done()) {
      std::vector<Vec2> lap{in.pose.Position()};
      lap.insert(lap.end(), waypoints_.begin(), waypoints_.end());
      follower_.SetPath(std::move(lap), last_);
    }
    last_ = follower_.Update(in);
    return last_;
  }
  bool Done() const override { return false; }

 private:
  std::vector<Vec2> waypoints_;
  WaypointFollower follower_;
  VelocityCommand last_;
};

}  // namespace

LidarParams ParseLidarParams(const YamlField& f, LidarParams d) {
  f.CheckKeys({"beams", "angle_min_rad", "fov_rad", "range_min_m", "range_max_m", "rate_hz",
               "height_m", "mount", "sigma_range_m", "sigma_range_fraction", "proportional_noise",
               "dropout_prob", "spurious_prob"});
  d.beams = static_cast<int>(f.GetInt("beams", d.beams));
  d.angle_min_rad = f.GetDouble("angle_min_rad", d.angle_min_rad);
  d.fov_rad = f.GetDouble("fov_rad", d.fov_rad);
  d.range_min_m = f.GetDouble("range_min_m", d.range_min_m);
  d.range_max_m = f.GetDouble("range_max_m", d.range_max_m);
  d.rate_hz = f.GetDouble("rate_hz", d.rate_hz);
  d.height_m = f.GetDouble("height_m", d.height_m);
  if (f.Has("mount")) d.mount = ReadPose(f["mount"]);
  d.sigma_range_m = f.GetDouble("sigma_range_m", d.sigma_range_m);
  d.sigma_range_fraction = f.GetDouble("sigma_range_fraction", d.sigma_range_fraction);
  d.proportional_noise = f.GetBool("proportional_noise", d.proportional_noise);
  d.dropout_prob = f.GetDouble("dropout_prob", d.dropout_prob);
  d.spurious_prob = f.GetDouble("spurious_prob", d.spurious_prob);
  CheckLidarParams(d, f.file() + ":" + std::to_string(f.line()) + ": " + f.path());
  return d;
}

Scenario ParseScenario(const YamlField& root, const std::string& base_dir) {
  root.CheckKeys({"schema_version", "name", "world", "generate", "robot", "lidar", "odometry",
                  "physics_hz", "control_hz", "start", "controller", "duration_s", "seed",
                  "expect"});
  Scenario s;
  s.source = root.file();
  s.name = root.GetString("name", std::filesystem::path(root.file()).stem().string());
  if (root.Has("schema_version") && root["schema_version"].AsInt() != 1) {
    root["schema_version"].Fail("this semloc reads scenario schema version 1");
  }
  s.world = LoadOrGenerateWorld(root, base_dir, &s.world_source);
  if (const auto r = root.Optional("robot")) {
    if (r->IsMap()) {
      s.sim.robot = ParseRobotDescription(*r);
    } else {
      std::filesystem::path p(r->AsString());
      if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
      s.sim.robot = LoadRobotDescription(p.string());
    }
  }
  s.sim.lidar = LidarParamsFor(s.sim.robot);
  if (const auto l = root.Optional("lidar")) s.sim.lidar = ParseLidarParams(*l, s.sim.lidar);
  if (const auto o = root.Optional("odometry")) s.sim.odometry = ParseWheelOdometryParams(*o);
  s.sim.physics_hz = root.GetDouble("physics_hz", s.sim.physics_hz);
  s.sim.control_hz = root.GetDouble("control_hz", s.sim.control_hz);
  CheckSimulationParams(s.sim, root.file());
  if (const auto st = root.Optional("start")) {
    if (st->IsSequence()) {
      s.start = ReadPose(*st);
      if (RoomContaining(s.world, s.start->Position()) < 0)
        st->Fail("start lies outside every room");
    } else if (st->AsString() != "random") {
      st->Fail("expected [x_m, y_m, yaw_rad] or 'random'");
    }
  }
  if (const auto c = root.Optional("controller")) s.controller = ReadController(*c);
  s.duration_s = root.GetDouble("duration_s", s.duration_s);
  if (!(s.duration_s > 0 && s.duration_s <= 1e6)) root["duration_s"].Fail("must be in (0, 1e6] s");
  const int64_t seed = root.GetInt("seed", 0);
  if (seed < 0) root["seed"].Fail("must not be negative");
  s.seed = static_cast<uint64_t>(seed);
  s.expect = root.Optional("expect");
  return s;
}

Scenario LoadScenario(const std::string& path) {
  const YamlField root = YamlField::LoadFile(path);
  return ParseScenario(root, std::filesystem::path(path).parent_path().string());
}

Pose2 DrawFreePose(const World& world, const PhysicsWorld& physics, Rng& rng, double clearance_m) {
  const Aabb b = WorldBounds(world);
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const Pose2 p{rng.Uniform(b.min.x, b.max.x), rng.Uniform(b.min.y, b.max.y),
                  rng.Uniform(-M_PI, M_PI)};
    if (RoomContaining(world, p.Position()) < 0) continue;
    if (physics.PoseIsFree(p, clearance_m)) return p;
  }
  throw std::runtime_error("no free start pose found in the world");
}

std::unique_ptr<Simulation> MakeWanderingSimulation(const World& world,
                                                    const SimulationParams& params, uint64_t seed,
                                                    uint64_t pose_stream) {
  const PhysicsWorld probe(world, params.robot);
  Rng rng(seed, pose_stream);
  const Pose2 start = DrawFreePose(world, probe, rng);
  auto sim = std::make_unique<Simulation>(world, params, start, seed);
  WanderParams wp;
  wp.seed = seed;
  sim->SetController(std::make_unique<WanderController>(params.robot, wp));
  return sim;
}

std::unique_ptr<Controller> MakeController(const Scenario& s, const Pose2& start) {
  const ControllerSpec& c = s.controller;
  switch (c.type) {
    case ControllerType::kWander: {
      WanderParams p = c.wander;
      if (p.seed == 0) p.seed = s.seed;
      return std::make_unique<WanderController>(s.sim.robot, p);
    }
    case ControllerType::kWaypoints: {
      if (c.loop) return std::make_unique<LoopingWaypoints>(c.waypoints, s.sim.robot, c.follower);
      std::vector<Vec2> path{start.Position()};
      path.insert(path.end(), c.waypoints.begin(), c.waypoints.end());
      return std::make_unique<WaypointFollower>(std::move(path), s.sim.robot, c.follower);
    }
    case ControllerType::kTour: {
      const OccupancyGrid cspace = ConfigurationSpace(s.world, s.sim.robot);
      return std::make_unique<CoverageTour>(s.world, cspace, start, s.sim.robot, c.tour);
    }
    case ControllerType::kCommands:
      return std::make_unique<CommandSequence>(c.commands);
    case ControllerType::kNone:
      return nullptr;
  }
  return nullptr;
}

}  // namespace semloc
