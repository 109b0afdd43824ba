#include "apps/trial_setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "robot/astar_planner.h"
#include "sim/lidar.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/world_io.h"
#include "worlds/yaml_reader.h"

namespace semloc::cli {

const std::vector<std::string>& AvailableMethods() {
  static const std::vector<std::string> methods = {"amcl", "semantic", "semantic+"};
  return methods;
}

bool IsSemanticMethod(const std::string& method) {
  return method == "semantic" || method == "semantic+";
}

void CheckMethodAvailable(const std::string& method, const std::string& source,
                          const std::string& field) {
  const auto& avail = AvailableMethods();
  if (std::find(avail.begin(), avail.end(), method) != avail.end()) return;
  std::string list;
  for (const std::string& a : avail) list += (list.empty() ? "" : ", ") + a;
  throw InputError(source, 0, field, "unknown method '" + method + "' (expected " + list + ")");
}

namespace {

std::shared_ptr<const LandmarkMap> ReadLandmarks(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "semantic.yaml").string();
  if (!std::filesystem::exists(path)) {
    throw InputError(dir, 0, "--map",
                     "no semantic.yaml in " + dir +
                         " (the semantic methods need the landmark map: semloc map build WORLD)");
  }
  return std::make_shared<const LandmarkMap>(LoadLandmarkMap(path));
}

}  // namespace

void TrialSetup::PrepareMethods(const std::vector<std::string>& methods) {
  camera_ = RgbdCameraParamsFor(sim_params_.robot);
  try {
    ApplyCameraPreset(options_.camera_preset, &camera_);
  } catch (const InputError&) {
    throw InputError("command line", 0, "--camera-preset",
                     "unknown preset '" + options_.camera_preset + "'");
  }
  // The semantic measurement model's field of view and range follow the camera when it differs
  // from the one its defaults describe (the D435: atan(320 / 615) rounded to 0.48 rad, 4 m);
  // the parameter file's `semantic: measurement:` values, when it has them, still win.
  const SemanticMeasurementParams model_defaults;
  const double fov_half_rad = std::atan(camera_.intrinsics.cx / camera_.intrinsics.fx);
  const bool camera_of_defaults = std::abs(fov_half_rad - model_defaults.fov_half_rad) < 0.005 &&
                                  camera_.max_depth_m == model_defaults.max_range_m &&
                                  camera_.min_depth_m == model_defaults.min_range_m;
  for (const std::string& m : methods) {
    CheckMethodAvailable(m, "command line", "--method");
    if (!IsSemanticMethod(m)) continue;
    // The method's defaults (semantic: the paper's Algorithm 2; semantic+: every switch),
    // then the `semantic:` block of the parameter file when there is one.
    SemanticParams p = m == "semantic+" ? SemanticPlusParams() : PaperSemanticParams();
    if (!camera_of_defaults) {
      p.measurement.fov_half_rad = fov_half_rad;
      p.measurement.max_range_m = camera_.max_depth_m;
      p.measurement.min_range_m = camera_.min_depth_m;
    }
    if (!options_.params.empty()) {
      const YamlField root = YamlField::LoadFile(options_.params);
      if (root.IsMap() && root.Has("semantic")) p = ParseSemanticParams(root["semantic"], p);
    }
    CheckSemanticParams(p, options_.params.empty() ? "defaults" : options_.params);
    semantic_[m] = p;
    if (!landmarks_) {
      if (options_.map_dir.empty()) {
        throw InputError("command line", 0, "--map", "the semantic methods need a landmark map");
      }
      landmarks_ = ReadLandmarks(options_.map_dir);
    }
    if (p.ambiguity_guard && !symmetries_) {
      symmetries_ = std::make_shared<const LandmarkSymmetries>(*landmarks_);
    }
    if (p.ambiguity_guard && p.grid_twins && !grid_symmetries_) {
      grid_symmetries_ = std::make_shared<const GridSymmetries>(map_);
    }
  }
  if (options_.motion == TrialMotion::kErrands) {
    config_space_ =
        std::make_shared<const OccupancyGrid>(ConfigurationSpace(world_, sim_params_.robot));
  }
}

TrialSetup::TrialSetup(const TrialSetupOptions& options, const std::vector<std::string>& methods)
    : options_(options) {
  for (const std::string& m : methods) CheckMethodAvailable(m, "command line", "--method");
  world_ = LoadWorld(options.world);
  params_ = options.params.empty() ? AmclParams{} : LoadAmclParams(options.params);
  CheckAmclParams(params_, options.params.empty() ? "defaults" : options.params);
  const std::string yaml = (std::filesystem::path(options.map_dir) / "map.yaml").string();
  if (!std::filesystem::exists(yaml)) {
    throw InputError(options.map_dir, 0, "--map", "no map.yaml in " + options.map_dir);
  }
  map_ = MakeAmclMap(LoadMapServer(yaml), params_.laser_likelihood_max_dist);
  sim_params_.lidar = LidarParamsFor(sim_params_.robot);
  PrepareMethods(methods);
}

TrialSetup::TrialSetup(World world, const SimulationParams& sim_params, const OccupancyGrid& map,
                       std::shared_ptr<const LandmarkMap> landmarks,
                       const TrialSetupOptions& options, const std::vector<std::string>& methods)
    : options_(options),
      world_(std::move(world)),
      landmarks_(std::move(landmarks)),
      sim_params_(sim_params) {
  for (const std::string& m : methods) CheckMethodAvailable(m, "command line", "--method");
  params_ = options.params.empty() ? AmclParams{} : LoadAmclParams(options.params);
  CheckAmclParams(params_, options.params.empty() ? "defaults" : options.params);
  map_ = MakeAmclMap(map, params_.laser_likelihood_max_dist);
  PrepareMethods(methods);
}

Pose2 TrialSetup::StartPose(int trial, uint64_t trial_seed) const {
  return TrialStartPose(world_, sim_params_, trial_seed, trial);
}

const SemanticParams* TrialSetup::MethodSemanticParams(const std::string& method) const {
  const auto it = semantic_.find(method);
  return it == semantic_.end() ? nullptr : &it->second;
}

AmclParams TrialSetup::MethodAmclParams(const std::string& method, int particles) const {
  AmclParams p = params_;
  if (particles > 0) {
    p.max_particles = particles;
    p.min_particles = std::min(p.min_particles, p.max_particles);
  }
  const SemanticParams* s = MethodSemanticParams(method);
  // (e) semantic recovery needs Augmented MCL on: the ROS wiki's suggested rates
  // (recovery_alpha_slow 0.001, recovery_alpha_fast 0.1) when the file leaves both at 0.
  if (s && s->semantic_recovery && p.recovery_alpha_slow == 0.0 && p.recovery_alpha_fast == 0.0) {
    p.recovery_alpha_slow = 0.001;
    p.recovery_alpha_fast = 0.1;
  }
  CheckAmclParams(p, "command line");
  return p;
}

TrialRecord TrialSetup::Run(const std::string& method, int particles, int trial,
                            uint64_t trial_seed) const {
  return RunFrom(method, particles, trial, trial_seed, StartPose(trial, trial_seed));
}

TrialRecord TrialSetup::RunFrom(const std::string& method, int particles, int trial,
                                uint64_t trial_seed, const Pose2& start,
                                SemanticLocalizerStats* stats,
                                const TrialObserver& observer) const {
  const AmclParams p = MethodAmclParams(method, particles);
  TrialParams tp;
  tp.max_iterations = options_.max_iterations;
  tp.max_sim_time_s = options_.max_sim_time_s;
  tp.motion = options_.motion;
  if (options_.look_around) tp.look_around_rad = 2.0 * M_PI;
  tp.config_space = config_space_;
  LocalizationTrial t(world_, map_, sim_params_, p, start, trial_seed, tp);
  t.SetMethodName(method);
  if (observer) t.SetObserver(observer);
  std::shared_ptr<SemanticLocalizer> localizer;
  if (const SemanticParams* s = MethodSemanticParams(method)) {
    localizer = std::make_shared<SemanticLocalizer>(landmarks_, map_, *s, trial_seed ^ 0x5e4a,
                                                    symmetries_, grid_symmetries_);
    t.SetSemanticLocalizer(localizer, camera_);
  }
  const TrialResult r = t.Run();
  if (stats && localizer) *stats = localizer->stats();
  TrialRecord rec;
  rec.method = method;
  rec.particles = r.particles;
  rec.trial = trial;
  rec.seed = trial_seed;
  rec.start = start;
  rec.summary = r.summary;
  rec.trace = r.trace;
  rec.wall_time_s = r.wall_time_s;
  return rec;
}

}  // namespace semloc::cli
