#include "apps/trial_setup.h"

#include <algorithm>
#include <filesystem>

#include "sim/lidar.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/world_io.h"

namespace semloc::cli {

const std::vector<std::string>& AvailableMethods() {
  static const std::vector<std::string> methods = {"amcl"};
  return methods;
}

void CheckMethodAvailable(const std::string& method, const std::string& source,
                          const std::string& field) {
  const auto& avail = AvailableMethods();
  if (std::find(avail.begin(), avail.end(), method) != avail.end()) return;
  std::string list;
  for (const std::string& a : avail) list += (list.empty() ? "" : ", ") + a;
  throw InputError(source, 0, field,
                   "'" + method + "' is not available in this build (available: " + list + ")");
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
}

TrialSetup::TrialSetup(World world, const SimulationParams& sim_params, const OccupancyGrid& map,
                       const AmclParams& params, const TrialSetupOptions& options,
                       const std::vector<std::string>& methods)
    : options_(options), world_(std::move(world)), params_(params), sim_params_(sim_params) {
  for (const std::string& m : methods) CheckMethodAvailable(m, "command line", "--method");
  map_ = MakeAmclMap(map, params_.laser_likelihood_max_dist);
}

Pose2 TrialSetup::StartPose(int trial, uint64_t trial_seed) const {
  return TrialStartPose(world_, sim_params_, trial_seed, trial);
}

TrialRecord TrialSetup::Run(const std::string& method, int particles, int trial,
                            uint64_t trial_seed) const {
  return RunFrom(method, particles, trial, trial_seed, StartPose(trial, trial_seed));
}

TrialRecord TrialSetup::RunFrom(const std::string& method, int particles, int trial,
                                uint64_t trial_seed, const Pose2& start) const {
  AmclParams p = params_;
  if (particles > 0) {
    p.max_particles = particles;
    p.min_particles = std::min(p.min_particles, p.max_particles);
  }
  CheckAmclParams(p, "command line");
  TrialParams tp;
  tp.max_iterations = options_.max_iterations;
  tp.max_sim_time_s = options_.max_sim_time_s;
  LocalizationTrial t(world_, map_, sim_params_, p, start, trial_seed, tp);
  t.SetMethodName(method);
  const TrialResult r = t.Run();
  TrialRecord rec;
  rec.method = method;
  rec.particles = r.particles;
  rec.trial = trial;
  rec.seed = trial_seed;
  rec.start = start;
  rec.summary = r.summary;
  rec.wall_time_s = r.wall_time_s;
  return rec;
}

}  // namespace semloc::cli
