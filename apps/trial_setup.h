// What `semloc localize --world` and `semloc experiment` share: the world, the localizer's
// map bundle and parameters, loaded once, and one call that runs trial i of a method with a
// particle count. Trial i starts at TrialStartPose(world, seed_i, i) with seed_i the trial's
// seed (sim/experiment.h TrialSeed), whatever the method: the same start and control for all.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/trial_record.h"
#include "sim/localization_trial.h"
#include "sim/simulation.h"
#include "worlds/occupancy_grid.h"
#include "worlds/world.h"

namespace semloc::cli {

struct TrialSetupOptions {
  std::string world, map_dir, params;
  int max_iterations = 300;
  double max_sim_time_s = 300.0;
};

class TrialSetup {
 public:
  // Loads and checks everything the methods need; throws InputError naming the file.
  TrialSetup(const TrialSetupOptions& options, const std::vector<std::string>& methods);
  // From parts already in memory (a scenario's world and sensors, a rasterized map).
  TrialSetup(World world, const SimulationParams& sim_params, const OccupancyGrid& map,
             const AmclParams& params, const TrialSetupOptions& options,
             const std::vector<std::string>& methods);

  // Safe to call from several threads at once.
  TrialRecord Run(const std::string& method, int particles, int trial, uint64_t trial_seed) const;
  // The same with the true start given.
  TrialRecord RunFrom(const std::string& method, int particles, int trial, uint64_t trial_seed,
                      const Pose2& start) const;

  Pose2 StartPose(int trial, uint64_t trial_seed) const;
  const World& world() const { return world_; }
  const SimulationParams& sim_params() const { return sim_params_; }

 private:
  TrialSetupOptions options_;
  World world_;
  AmclParams params_;
  std::shared_ptr<const AmclMap> map_;
  SimulationParams sim_params_;
};

// The methods this build runs, for messages.
const std::vector<std::string>& AvailableMethods();
// Throws InputError (field `field` of `source`) naming the available methods when `method`
// is not one of them.
void CheckMethodAvailable(const std::string& method, const std::string& source,
                          const std::string& field);

}  // namespace semloc::cli
