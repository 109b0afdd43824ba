// One global-localization trial in the simulator (issue 5/7 protocol): the robot starts at a
// pose the filter does not know, wanders (the same seeded control for every method), and the
// filter, initialised without that knowledge, runs on the simulated odometry and lidar under
// update_min_d / update_min_a. The trial ends at the iteration or simulated-time cap, or a
// fixed number of filter updates after convergence (the estimate must stay right over them).
// Converged / success follow localization/convergence.h, the one definition.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "localization/amcl_filter.h"
#include "localization/amcl_map.h"
#include "localization/amcl_params.h"
#include "localization/convergence.h"
#include "localization/filter_trace.h"
#include "localization/semantic_localizer.h"
#include "localization/semantic_observation.h"
#include "sim/rgbd_camera.h"
#include "sim/simulation.h"
#include "worlds/world.h"

namespace semloc {

// How the robot moves during a trial (the same for every method): the wander controller's
// local random walk (wander_controller.h; the paper's protocol) or errands to random goals
// across the building (errand_controller.h), for large buildings whose identical rooms only
// the way out of them tells apart.
enum class TrialMotion { kWander, kErrands };
// "wander" / "errands"; ParseTrialMotion throws InputError naming `field` for anything else.
const char* TrialMotionName(TrialMotion m);
TrialMotion ParseTrialMotion(const std::string& name, const std::string& field);

struct TrialParams {
  int max_iterations = 300;            // filter updates (the paper's slowest AMCL run took 163)
  double max_sim_time_s = 300.0;       // simulated seconds
  int updates_after_convergence = 10;  // the estimate must hold this long to count
  double wander_cruise_v_mps = 0.2;
  TrialMotion motion = TrialMotion::kWander;
  // Look-around (0: off): before the filter starts, the robot turns in place by this angle at
  // look_around_w_radps (the wander controller's turn-in-place rate), the same for every
  // method. The semantic methods take a camera frame every look_around_frame_step_rad of
  // odometry yaw (about half the 0.96 rad field of view, so consecutive frames overlap) and
  // start from all of them (observation_panorama.h); the filter's iterations and the motion
  // controller start after it, while the simulated time counts it.
  double look_around_rad = 0.0;
  double look_around_w_radps = 0.8;
  double look_around_frame_step_rad = 0.45;
  // errands: the world's ConfigurationSpace (astar_planner.h), shared by the trials on one
  // world; made by the trial when null.
  std::shared_ptr<const OccupancyGrid> config_space;
};

// The iteration of the frames a trial hands out during a look-around, before the filter has a
// belief (filter null).
inline constexpr int kLookAroundIteration = -1;

// What a trial hands to the caller once with the initial belief (iteration 0) and after every
// filter update (videos, snapshots); with a look-around, first once per look-around frame
// step of the turn (iteration kLookAroundIteration, no filter).
struct TrialFrame {
  int iteration = 0;
  double sim_time_s = 0.0;
  const Amcl* filter = nullptr;
  const Simulation* sim = nullptr;
  const RgbdFrame* camera = nullptr;  // the latest camera frame (semantic methods), else null
  // Max_weight as convergence reads it (with semantic+'s twin guard, scaled by the estimate's
  // posterior among its twins); NaN before the first update. And the twins not yet told
  // apart (semantic+, switch f).
  double max_weight = std::numeric_limits<double>::quiet_NaN();
  std::vector<Pose2> twins;
  // The particle cluster the trial reports as the estimate (semantic+'s hysteresis may keep
  // it at the place reported last); null before the first update: the filter's heaviest.
  const ParticleCluster* estimate = nullptr;
};

struct TrialResult {
  std::string method;
  int particles = 0;
  uint64_t seed = 0;
  Pose2 start;
  ConvergenceSummary summary;
  FilterTrace trace;  // one entry per filter update, as summary's curves
  double wall_time_s = 0.0;
};

// Sets up the initial belief of a method (e.g. uniform for amcl, Algorithm 2 for semantic);
// called once with the filter and the simulation at the trial's start.
using BeliefInitializer = std::function<void(Amcl&, const Simulation&)>;
using TrialObserver = std::function<void(const TrialFrame&)>;

class LocalizationTrial {
 public:
  // `map`: the localizer's map (e.g. from MAPDIR), in the world frame. `start`: the true start.
  LocalizationTrial(const World& world, std::shared_ptr<const AmclMap> map,
                    const SimulationParams& sim_params, const AmclParams& amcl_params,
                    const Pose2& start, uint64_t seed, const TrialParams& params = {});

  void SetMethodName(std::string name) { method_ = std::move(name); }
  void SetInitializer(BeliefInitializer init) { initializer_ = std::move(init); }
  void SetObserver(TrialObserver observer) { observer_ = std::move(observer); }
  // The semantic methods: an RGB-D camera (`camera` must pass CheckRgbdCameraParams; trials
  // use the d435_320x240 preset) whose frames' semantic observations (Eq. 8-10) go to
  // `localizer`: one frame at the start for the initial belief (Algorithm 2, replacing the
  // initializer), and one at every filter update when the localizer needs them (switches d-f).
  // Without this call no camera is built and a trial pays nothing for it.
  void SetSemanticLocalizer(std::shared_ptr<SemanticLocalizer> localizer,
                            const RgbdCameraParams& camera,
                            const SemanticObservationParams& observation = {});

  TrialResult Run();

 private:
  const World& world_;
  std::shared_ptr<const AmclMap> map_;
  SimulationParams sim_params_;
  AmclParams amcl_params_;
  Pose2 start_;
  uint64_t seed_;
  TrialParams params_;
  std::string method_ = "amcl";
  BeliefInitializer initializer_;
  TrialObserver observer_;
  std::shared_ptr<SemanticLocalizer> localizer_;
  RgbdCameraParams camera_params_;
  SemanticObservationParams observation_params_;
};

// The trial's start: a free pose drawn from a stream that depends on (seed, trial) only, so
// trial i of every method starts at the same pose.
Pose2 TrialStartPose(const World& world, const SimulationParams& sim_params, uint64_t seed,
                     int trial_index);

}  // namespace semloc
