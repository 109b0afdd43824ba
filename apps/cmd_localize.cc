// semloc localize --world WORLD.yaml --map MAPDIR --method amcl ... --report R.json
// semloc localize --log LOG --map MAPDIR --method amcl ... --report R.json
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/cli_common.h"
#include "apps/report_json.h"
#include "apps/trial_setup.h"
#include "localization/amcl_filter.h"
#include "localization/amcl_params.h"
#include "localization/log_replay.h"
#include "localization/particle_clusters.h"
#include "robot/carmen_log.h"
#include "robot/odometry_motion_model.h"
#include "sim/experiment.h"
#include "sim/localization_trial.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/world_io.h"
#include "worlds/yaml_reader.h"

namespace semloc::cli {

namespace {

struct LocalizeOptions {
  std::string world, log, map_dir, method = "amcl", start, params, report;
  std::string camera_preset = "d435_320x240";
  int particles = 0;
  uint64_t seed = 0;
  int trial = 0;
  int max_iterations = 300;
  double max_sim_time_s = 300;
  double odom_alpha = 0.02;  // log replay: noise on corrected-pose increments
  int start_scan = 0;        // log replay: index of the scan the filter starts at
};

Pose2 ParseStart(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError("command line", 0, "--start", "expected X,Y,YAW numbers, got '" + text + "'");
    }
  }
  if (v.size() != 3) throw InputError("command line", 0, "--start", "expected X,Y,YAW, got '" + text + "'");
  return {v[0], v[1], v[2]};
}

AmclParams ReadParams(const LocalizeOptions& o) {
  AmclParams p = o.params.empty() ? AmclParams{} : LoadAmclParams(o.params);
  if (o.particles > 0) {
    p.max_particles = o.particles;
    p.min_particles = std::min(p.min_particles, p.max_particles);
  } else if (o.particles < 0) {
    throw InputError("command line", 0, "--particles", "must be positive");
  }
  CheckAmclParams(p, o.params.empty() ? "command line" : o.params);
  return p;
}

std::shared_ptr<const AmclMap> ReadMap(const std::string& dir, const AmclParams& p) {
  const std::string yaml = (std::filesystem::path(dir) / "map.yaml").string();
  if (!std::filesystem::exists(yaml)) throw InputError(dir, 0, "--map", "no map.yaml in " + dir);
  return MakeAmclMap(LoadMapServer(yaml), p.laser_likelihood_max_dist);
}

// One trial in the simulator, set up as `semloc experiment` sets up its trial --trial of
// --seed (apps/trial_setup.h): the same start, noise, control and method configuration.
void LocalizeInWorld(const LocalizeOptions& o) {
  if (o.particles < 0) throw InputError("command line", 0, "--particles", "must be positive");
  if (o.trial < 0) throw InputError("command line", 0, "--trial", "must be >= 0");
  TrialSetupOptions so;
  so.world = o.world;
  so.map_dir = o.map_dir;
  so.params = o.params;
  so.camera_preset = o.camera_preset;
  so.max_iterations = o.max_iterations;
  so.max_sim_time_s = o.max_sim_time_s;
  const TrialSetup setup(so, {o.method});
  const uint64_t trial_seed = TrialSeed(o.seed, o.trial);
  const Pose2 start = o.start.empty() ? setup.StartPose(o.trial, trial_seed) : ParseStart(o.start);
  if (RoomContaining(setup.world(), start.Position()) < 0) {
    throw InputError("command line", 0, "--start", "the start lies outside every room");
  }
  SemanticLocalizerStats st;
  const TrialRecord rec = setup.RunFrom(o.method, o.particles, o.trial, trial_seed, start, &st);
  TrialResult r;
  r.method = rec.method;
  r.particles = rec.particles;
  r.seed = o.seed;
  r.start = rec.start;
  r.summary = rec.summary;
  r.wall_time_s = rec.wall_time_s;
  nlohmann::ordered_json j = TrialReportJson(r);
  j["trial"] = o.trial;
  j["trial_seed"] = trial_seed;
  if (const SemanticParams* sp2 = setup.MethodSemanticParams(o.method)) {
    j["semantic"] = {{"landmark_particles", st.landmark_particles},
                     {"fallback_uniform", st.fallback_uniform},
                     {"frames", st.frames},
                     {"twins_seeded", st.twins_seeded},
                     {"epsilon", sp2->epsilon},
                     {"ring_sigma_m", sp2->ring_sigma_m},
                     {"switches",
                      {{"a_heading_from_bearing", sp2->heading_from_bearing},
                       {"b_ring_agreement", sp2->ring_agreement},
                       {"c_reject_blocked", sp2->reject_blocked},
                       {"d_measurement_model", sp2->measurement_model},
                       {"e_semantic_recovery", sp2->semantic_recovery},
                       {"f_ambiguity_guard", sp2->ambiguity_guard}}}};
  }
  WriteJsonFile(j, o.report);
  std::cerr << o.method << " with " << r.particles << " particles: "
            << (r.summary.success ? "success" : (r.summary.converged ? "WRONG convergence" : "not converged"))
            << " after " << r.summary.iterations << " updates, final error " << r.summary.final_error_m
            << " m; wrote " << o.report << "\n";
}

// Replays a CARMEN log (localization/log_replay.h): the filter starts uniform at scan
// --start-scan and runs to the end of the log or --max-iterations updates. Corrected logs
// carry no separate odometry, so odometry is the pose increments corrupted by the odometry
// motion model with alpha1..4 = --odom-alpha (variance factors, Probabilistic Robotics
// table 5.6).
void LocalizeOnLog(const LocalizeOptions& o) {
  const AmclParams params = ReadParams(o);
  const auto map = ReadMap(o.map_dir, params);
  const CarmenLog log = ReadCarmenLog(o.log);
  if (log.scans.empty()) throw InputError(o.log, 0, "", "the log has no laser scans");
  if (o.start_scan < 0 || static_cast<size_t>(o.start_scan) >= log.scans.size()) {
    throw InputError("command line", 0, "--start-scan",
                     "must be in [0, " + std::to_string(log.scans.size() - 1) + "]: " + o.log +
                         " has " + std::to_string(log.scans.size()) + " scans");
  }
  const auto t0 = std::chrono::steady_clock::now();
  LogReplayParams rp;
  rp.start_scan = static_cast<size_t>(o.start_scan);
  rp.max_iterations = o.max_iterations;
  rp.odom_alpha = o.odom_alpha;
  rp.seed = o.seed;
  const LogReplayResult replay = ReplayLogGlobal(log, map, params, rp);
  TrialResult r;
  r.method = o.method;
  r.particles = params.max_particles;
  r.seed = o.seed;
  r.start = replay.start;
  r.summary = replay.summary;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::ordered_json j = TrialReportJson(r);
  j["log"] = o.log;
  j["start_scan"] = o.start_scan;
  j["scans_replayed"] = replay.scans_replayed;
  j["distance_m"] = replay.distance_m;
  j["odom_alpha"] = o.odom_alpha;
  WriteJsonFile(j, o.report);
  std::cerr << "log replay from scan " << o.start_scan << ": "
            << (r.summary.success ? "success" : (r.summary.converged ? "WRONG convergence"
                                                                     : "not converged"))
            << " after " << r.summary.iterations << " updates, final error "
            << r.summary.final_error_m << " m; wrote " << o.report << "\n";
}

}  // namespace

void AddLocalizeCommands(CLI::App& app) {
  auto* loc = app.add_subcommand("localize", "Run one global-localization trial");
  static LocalizeOptions o;
  auto* world = loc->add_option("--world", o.world, "World YAML (simulated trial)");
  auto* log = loc->add_option("--log", o.log, "CARMEN log to replay instead of simulating");
  world->excludes(log);
  loc->add_option("--map", o.map_dir, "Map directory (map.yaml, map.pgm)")->required();
  loc->add_option("--method", o.method, "amcl, semantic or semantic+")->capture_default_str();
  loc->add_option("--particles", o.particles, "Maximum (initial) particle count");
  loc->add_option("--seed", o.seed, "Seed")->capture_default_str();
  loc->add_option("--trial", o.trial, "Trial index: picks the start pose with the seed");
  loc->add_option("--start", o.start, "True start X,Y,YAW (default: drawn from seed and trial)");
  loc->add_option("--params", o.params,
                  "AMCL parameter YAML (ROS/nav2 names); an optional `semantic:` block holds the "
                  "semantic methods' parameters (localization/semantic_params.h)");
  loc->add_option("--camera-preset", o.camera_preset,
                  "Semantic methods: RGB-D camera preset (d435_320x240 or d435_640x480)")
      ->capture_default_str();
  loc->add_option("--max-iterations", o.max_iterations, "Cap on filter updates")->capture_default_str();
  loc->add_option("--max-sim-time", o.max_sim_time_s, "Cap on simulated seconds")->capture_default_str();
  loc->add_option("--odom-alpha", o.odom_alpha,
                  "Log replay: odometry noise (alpha1..4) on the corrected-pose increments")
      ->capture_default_str();
  loc->add_option("--start-scan", o.start_scan,
                  "Log replay: index into the log's scans where the replay begins (uniform start)")
      ->capture_default_str();
  loc->add_option("--report", o.report, "Report JSON")->required();
  loc->callback([] {
    if (o.world.empty() == o.log.empty()) {
      throw InputError("command line", 0, "--world/--log", "give exactly one of --world and --log");
    }
    if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "must be >= 1");
    if (!(o.max_sim_time_s > 0)) throw InputError("command line", 0, "--max-sim-time", "must be positive");
    if (!(o.odom_alpha >= 0)) throw InputError("command line", 0, "--odom-alpha", "must be >= 0");
    if (o.world.empty()) {
      LocalizeOnLog(o);
    } else {
      LocalizeInWorld(o);
    }
  });
}

}  // namespace semloc::cli
