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
#include "sim/rgbd_camera.h"
#include "sim/trial_video.h"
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
  std::string motion = "wander";
  bool look_around = false;
  double odom_alpha = 0.02;  // log replay: noise on corrected-pose increments
  int start_scan = 0;        // log replay: index of the scan the filter starts at
  // Videos and snapshots (simulated trials).
  std::string video, snapshots, at, compare;
  std::string video_size = "1280x720";
  double video_fps = 10.0;
};

std::vector<int> ParseIterations(const std::string& text) {
  std::vector<int> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const int i = std::stoi(item, &used);
      if (used != item.size() || i < 0) throw std::invalid_argument(item);
      v.push_back(i);
    } catch (const std::exception&) {
      throw InputError("command line", 0, "--at",
                       "expected iterations I,J,K (non-negative integers), got '" + text + "'");
    }
  }
  if (v.empty()) throw InputError("command line", 0, "--at", "no iteration given");
  return v;
}

TopDownRenderParams ParseVideoSize(const std::string& text) {
  TopDownRenderParams p;
  int w = 0, h = 0;
  char x = 0;
  std::stringstream ss(text);
  if (!(ss >> w >> x >> h) || x != 'x' || !ss.eof() || w < 64 || h < 64 || w > 7680 || h > 4320 ||
      w % 4 != 0 || h % 2 != 0) {
    throw InputError(
        "command line", 0, "--video-size",
        "expected WIDTHxHEIGHT, width a multiple of 4, height even, got '" + text + "'");
  }
  p.width = w;
  p.height = h;
  CheckTopDownRender(p);
  return p;
}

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
      throw InputError("command line", 0, "--start",
                       "expected X,Y,YAW numbers, got '" + text + "'");
    }
  }
  if (v.size() != 3)
    throw InputError("command line", 0, "--start", "expected X,Y,YAW, got '" + text + "'");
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
  so.motion = ParseTrialMotion(o.motion, "--motion");
  so.look_around = o.look_around;
  const TrialSetup setup(so, {o.method});
  const uint64_t trial_seed = TrialSeed(o.seed, o.trial);
  const Pose2 start = o.start.empty() ? setup.StartPose(o.trial, trial_seed) : ParseStart(o.start);
  if (RoomContaining(setup.world(), start.Position()) < 0) {
    throw InputError("command line", 0, "--start", "the start lies outside every room");
  }
  // Videos and snapshots: checked (and folders created) before the trial runs.
  const bool recording = !o.video.empty() || !o.snapshots.empty();
  if (!o.snapshots.empty() && o.at.empty()) {
    throw InputError("command line", 0, "--at", "--snapshots needs --at I,J,K");
  }
  if (!o.at.empty() && o.snapshots.empty()) {
    throw InputError("command line", 0, "--snapshots", "--at needs --snapshots DIR");
  }
  if (!o.compare.empty() && o.video.empty()) {
    throw InputError("command line", 0, "--compare", "--compare needs --video");
  }
  if (!(o.video_fps > 0 && o.video_fps <= 120)) {
    throw InputError("command line", 0, "--video-fps", "must be in (0, 120]");
  }
  TrialVideoOptions vo;
  vo.video_path = o.video;
  vo.fps = o.video_fps;
  vo.snapshot_dir = o.snapshots;
  if (!o.at.empty()) vo.snapshot_iterations = ParseIterations(o.at);
  vo.render = ParseVideoSize(o.video_size);
  // The landmarks drawn in the picture: the map bundle's, when it has them.
  std::shared_ptr<const LandmarkMap> shown = setup.landmarks();
  const std::string sem = (std::filesystem::path(o.map_dir) / "semantic.yaml").string();
  if (recording && !shown && std::filesystem::exists(sem)) {
    shown = std::make_shared<const LandmarkMap>(LoadLandmarkMap(sem));
  }
  SemanticLocalizerStats st;
  TrialRecord rec;
  if (!o.compare.empty()) {
    // Side by side: --compare METHOD on the left, --method on the right, the same trial.
    CheckMethodAvailable(o.compare, "command line", "--compare");
    const TrialSetup left_setup(so, {o.compare});
    if (!shown) shown = left_setup.landmarks();
    SideBySideRecorder recorder(setup.grid(), shown.get(), o.compare, o.method, vo);
    const TrialRecord left = left_setup.RunFrom(o.compare, o.particles, o.trial, trial_seed, start,
                                                nullptr, recorder.LeftObserver());
    rec = setup.RunFrom(o.method, o.particles, o.trial, trial_seed, start, &st,
                        recorder.RightObserver());
    recorder.Close();
    std::cerr << o.compare << " (left): "
              << (left.summary.success
                      ? "success"
                      : (left.summary.converged ? "WRONG convergence" : "not converged"))
              << " after " << left.summary.iterations << " updates\n";
  } else if (recording) {
    TrialRecorder recorder(setup.grid(), shown.get(), o.method, vo);
    rec =
        setup.RunFrom(o.method, o.particles, o.trial, trial_seed, start, &st, recorder.Observer());
    recorder.Close();
  } else {
    rec = setup.RunFrom(o.method, o.particles, o.trial, trial_seed, start, &st);
  }
  TrialResult r;
  r.method = rec.method;
  r.particles = rec.particles;
  r.seed = o.seed;
  r.start = rec.start;
  r.summary = rec.summary;
  r.trace = rec.trace;
  r.wall_time_s = rec.wall_time_s;
  nlohmann::ordered_json j = TrialReportJson(r);
  j["trial"] = o.trial;
  j["trial_seed"] = trial_seed;
  j["look_around"] = o.look_around;
  if (const SemanticParams* sp2 = setup.MethodSemanticParams(o.method)) {
    j["semantic"] = {{"landmark_particles", st.landmark_particles},
                     {"fallback_uniform", st.fallback_uniform},
                     {"frames", st.frames},
                     {"twins_found", st.twins_found},
                     {"twins_told_apart", st.twins_told_apart},
                     {"twin_switches", st.twin_switches},
                     {"grid_twins", st.grid_twins},
                     {"epsilon", sp2->epsilon},
                     {"ring_sigma_m", sp2->ring_sigma_m},
                     {"switches",
                      {{"a_heading_from_bearing", sp2->heading_from_bearing},
                       {"b_ring_agreement", sp2->ring_agreement},
                       {"c_reject_blocked", sp2->reject_blocked},
                       {"d_measurement_model", sp2->measurement_model},
                       {"e_semantic_recovery", sp2->semantic_recovery},
                       {"e_recovery_relative_fit", sp2->recovery_relative_fit},
                       {"f_ambiguity_guard", sp2->ambiguity_guard},
                       {"f_estimate_hysteresis", sp2->estimate_hysteresis},
                       {"g_late_landmark_part", sp2->late_landmark_part},
                       {"h_initial_weights", sp2->initial_weights},
                       {"i_free_space_model", sp2->free_space_model}}}};
  }
  WriteJsonFile(j, o.report);
  std::cerr << o.method << " with " << r.particles << " particles: "
            << (r.summary.success ? "success"
                                  : (r.summary.converged ? "WRONG convergence" : "not converged"))
            << " after " << r.summary.iterations << " updates, final error "
            << r.summary.final_error_m << " m; wrote " << o.report << "\n";
}

// Replays a CARMEN log (localization/log_replay.h): the filter starts uniform at scan
// --start-scan and runs to the end of the log or --max-iterations updates. Corrected logs
// carry no separate odometry, so odometry is the pose increments corrupted by the odometry
// motion model with alpha1..4 = --odom-alpha (variance factors, Probabilistic Robotics
// table 5.6).
void LocalizeOnLog(const LocalizeOptions& o) {
  if (o.look_around) {
    throw InputError("command line", 0, "--look-around",
                     "a log already holds the robot's motion: only for simulated trials (--world)");
  }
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
  r.trace = replay.trace;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::ordered_json j = TrialReportJson(r);
  j["log"] = o.log;
  j["start_scan"] = o.start_scan;
  j["scans_replayed"] = replay.scans_replayed;
  j["distance_m"] = replay.distance_m;
  j["odom_alpha"] = o.odom_alpha;
  WriteJsonFile(j, o.report);
  std::cerr << "log replay from scan " << o.start_scan << ": "
            << (r.summary.success ? "success"
                                  : (r.summary.converged ? "WRONG convergence" : "not converged"))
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
                  "Semantic methods: RGB-D camera preset (" + CameraPresetList() + ")")
      ->capture_default_str();
  loc->add_option("--max-iterations", o.max_iterations, "Cap on filter updates")
      ->capture_default_str();
  loc->add_option("--max-sim-time", o.max_sim_time_s, "Cap on simulated seconds")
      ->capture_default_str();
  loc->add_option("--motion", o.motion,
                  "Simulated trials: the robot's motion, wander or errands (as semloc experiment)")
      ->capture_default_str();
  loc->add_flag("--look-around", o.look_around,
                "Simulated trials: a full turn in place before the filter starts (as semloc "
                "experiment)");
  loc->add_option("--odom-alpha", o.odom_alpha,
                  "Log replay: odometry noise (alpha1..4) on the corrected-pose increments")
      ->capture_default_str();
  loc->add_option("--start-scan", o.start_scan,
                  "Log replay: index into the log's scans where the replay begins (uniform start)")
      ->capture_default_str();
  loc->add_option("--video", o.video, "Write an H.264 MP4 of the trial (simulated trials)");
  loc->add_option("--snapshots", o.snapshots, "Write PNG snapshots into this folder (with --at)");
  loc->add_option("--at", o.at, "Snapshot iterations I,J,K (0: the initial belief)");
  loc->add_option("--compare", o.compare,
                  "With --video: run this method too from the same start, side by side (left)");
  loc->add_option("--video-size", o.video_size, "Video frame size WxH")->capture_default_str();
  loc->add_option("--video-fps", o.video_fps, "Video frames per second (one per update)")
      ->capture_default_str();
  loc->add_option("--report", o.report, "Report JSON")->required();
  loc->callback([] {
    if (o.world.empty() == o.log.empty()) {
      throw InputError("command line", 0, "--world/--log", "give exactly one of --world and --log");
    }
    if (o.max_iterations < 1)
      throw InputError("command line", 0, "--max-iterations", "must be >= 1");
    if (!(o.max_sim_time_s > 0))
      throw InputError("command line", 0, "--max-sim-time", "must be positive");
    if (!(o.odom_alpha >= 0)) throw InputError("command line", 0, "--odom-alpha", "must be >= 0");
    if (o.world.empty()) {
      LocalizeOnLog(o);
    } else {
      LocalizeInWorld(o);
    }
  });
}

}  // namespace semloc::cli
