// What `semloc localize --world`, `semloc experiment` and `semloc scenario check` share: the
// world, the localizer's map bundle (grid, and landmarks for the semantic methods) and
// parameters, loaded once, and one call that runs trial i of a method with a particle count.
// Trial i starts at TrialStartPose(world, seed_i, i) with seed_i = TrialSeed(S, i)
// (sim/experiment.h), whatever the method: the same start, noise and control for all, so
// `semloc localize --seed S --trial i` reruns trial i of `semloc experiment --seed S`.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/landmark_map.h"
#include "localization/landmark_symmetry.h"
#include "localization/semantic_localizer.h"
#include "localization/semantic_params.h"
#include "localization/trial_record.h"
#include "sim/localization_trial.h"
#include "sim/rgbd_camera.h"
#include "sim/simulation.h"
#include "worlds/occupancy_grid.h"
#include "worlds/world.h"

namespace semloc::cli {

struct TrialSetupOptions {
  std::string world, map_dir, params;
  std::string camera_preset = "d435_320x240";  // the semantic methods' camera
  int max_iterations = 300;
  double max_sim_time_s = 300.0;
  TrialMotion motion = TrialMotion::kWander;
  bool look_around = false;  // a full turn in place before the filter starts (TrialParams)
};

class TrialSetup {
 public:
  // Loads and checks everything the methods need; throws InputError naming the file.
  TrialSetup(const TrialSetupOptions& options, const std::vector<std::string>& methods);
  // From parts already in memory (a scenario's world and sensors, a rasterized map);
  // `landmarks` may be null when no semantic method is asked for.
  TrialSetup(World world, const SimulationParams& sim_params, const OccupancyGrid& map,
             std::shared_ptr<const LandmarkMap> landmarks, const TrialSetupOptions& options,
             const std::vector<std::string>& methods);

  // Safe to call from several threads at once. `stats`, when given, receives the semantic
  // localizer's counters (semantic methods only).
  TrialRecord Run(const std::string& method, int particles, int trial, uint64_t trial_seed) const;
  // `observer`, when given, sees the initial belief and every filter update (videos).
  TrialRecord RunFrom(const std::string& method, int particles, int trial, uint64_t trial_seed,
                      const Pose2& start, SemanticLocalizerStats* stats = nullptr,
                      const TrialObserver& observer = {}) const;

  Pose2 StartPose(int trial, uint64_t trial_seed) const;
  const World& world() const { return world_; }
  const SimulationParams& sim_params() const { return sim_params_; }
  const OccupancyGrid& grid() const { return map_->grid; }
  // The landmark map when one was loaded (semantic methods), else null.
  const std::shared_ptr<const LandmarkMap>& landmarks() const { return landmarks_; }
  // The AMCL parameters a method runs with at `particles` (0: the file's max_particles).
  AmclParams MethodAmclParams(const std::string& method, int particles) const;
  const SemanticParams* MethodSemanticParams(const std::string& method) const;

 private:
  void PrepareMethods(const std::vector<std::string>& methods);

  TrialSetupOptions options_;
  World world_;
  AmclParams params_;
  std::shared_ptr<const AmclMap> map_;
  std::shared_ptr<const LandmarkMap> landmarks_;
  std::map<std::string, SemanticParams> semantic_;  // per semantic method
  // The landmark map's symmetries, once for all trials (when a method runs the twin guard).
  std::shared_ptr<const LandmarkSymmetries> symmetries_;
  // The occupancy grid's, likewise (grid_twins).
  std::shared_ptr<const GridSymmetries> grid_symmetries_;
  // The robot's configuration space, once for all trials (errands).
  std::shared_ptr<const OccupancyGrid> config_space_;
  RgbdCameraParams camera_;
  SimulationParams sim_params_;
};

// The methods this build runs, for messages.
const std::vector<std::string>& AvailableMethods();
// Throws InputError (field `field` of `source`) naming the available methods when `method`
// is not one of them.
void CheckMethodAvailable(const std::string& method, const std::string& source,
                          const std::string& field);
bool IsSemanticMethod(const std::string& method);

}  // namespace semloc::cli
