#include "sim/localization_trial.h"

#include <chrono>
#include <utility>

#include "localization/observation_panorama.h"
#include "localization/particle_clusters.h"
#include "robot/command_sequence.h"
#include "robot/errand_controller.h"
#include "robot/wander_controller.h"
#include "sim/scenario.h"
#include "worlds/input_error.h"

namespace semloc {

const char* TrialMotionName(TrialMotion m) {
  return m == TrialMotion::kErrands ? "errands" : "wander";
}

TrialMotion ParseTrialMotion(const std::string& name, const std::string& field) {
  if (name == "wander") return TrialMotion::kWander;
  if (name == "errands") return TrialMotion::kErrands;
  throw InputError("command line", 0, field, "must be wander or errands, got '" + name + "'");
}

LocalizationTrial::LocalizationTrial(const World& world, std::shared_ptr<const AmclMap> map,
                                     const SimulationParams& sim_params,
                                     const AmclParams& amcl_params, const Pose2& start,
                                     uint64_t seed, const TrialParams& params)
    : world_(world),
      map_(std::move(map)),
      sim_params_(sim_params),
      amcl_params_(amcl_params),
      start_(start),
      seed_(seed),
      params_(params) {}

void LocalizationTrial::SetSemanticLocalizer(std::shared_ptr<SemanticLocalizer> localizer,
                                             const RgbdCameraParams& camera,
                                             const SemanticObservationParams& observation) {
  localizer_ = std::move(localizer);
  camera_params_ = camera;
  observation_params_ = observation;
}

TrialResult LocalizationTrial::Run() {
  const auto t0 = std::chrono::steady_clock::now();
  // The robot's motion depends on the seed only, never on the method: the same control for
  // every method (the paper: "the amount of robot state control is the same").
  Simulation sim(world_, sim_params_, start_, seed_);
  std::unique_ptr<Controller> motion;
  if (params_.motion == TrialMotion::kErrands) {
    ErrandParams ep;
    ep.seed = seed_ ^ 0x3a9d;
    ep.follower.cruise_v_mps = params_.wander_cruise_v_mps;
    motion = std::make_unique<ErrandController>(params_.config_space
                                                    ? *params_.config_space
                                                    : ConfigurationSpace(world_, sim_params_.robot),
                                                sim_params_.robot, ep);
  } else {
    WanderParams wp;
    wp.seed = seed_ ^ 0x3a9d;
    wp.cruise_v_mps = params_.wander_cruise_v_mps;
    motion = std::make_unique<WanderController>(sim_params_.robot, wp);
  }

  Amcl filter(map_, amcl_params_, seed_ ^ 0x6a4c);
  // The camera exists only for the semantic methods; its frames are taken from the robot's
  // true pose at the moment the method asks (the start, then inside each filter update).
  std::unique_ptr<RgbdCamera> camera;
  Rng camera_rng(seed_, 0xca3e);
  RgbdFrame frame;
  ObservationSource observe;
  if (localizer_) {
    camera = std::make_unique<RgbdCamera>(world_, camera_params_);
    observe = [&] {
      camera->Capture(sim.physics(), sim.TimeS(), camera_rng, &frame);
      return ExtractSemanticObservations(frame, observation_params_);
    };
  }
  ObservationPanorama panorama;
  if (params_.look_around_rad > 0) {
    // The turn, then half a second to come to rest under the base's acceleration limits.
    const double turn_s = params_.look_around_rad / params_.look_around_w_radps;
    sim.SetController(std::make_unique<CommandSequence>(std::vector<TimedCommand>{
        {turn_s, {0.0, params_.look_around_w_radps}}, {0.5, {0.0, 0.0}}}));
    double turned_rad = 0.0, last_yaw = sim.OdometryNow().pose.yaw_rad;
    double next_frame_rad = 0.0;
    while (!sim.controller()->Done() && sim.TimeS() < params_.max_sim_time_s) {
      if (!sim.Step() || (!localizer_ && !observer_)) continue;
      const double yaw = sim.OdometryNow().pose.yaw_rad;
      turned_rad += std::abs(NormalizeAngle(yaw - last_yaw));
      last_yaw = yaw;
      if (turned_rad >= next_frame_rad) {
        if (localizer_) panorama.Add(observe(), sim.OdometryNow().pose);
        next_frame_rad = turned_rad + params_.look_around_frame_step_rad;
        // The turn as the video shows it: the same frames for every method (the same motion),
        // the camera's where a method has one, no belief yet.
        if (observer_) {
          observer_({kLookAroundIteration,
                     sim.TimeS(),
                     nullptr,
                     &sim,
                     localizer_ ? &frame : nullptr,
                     std::numeric_limits<double>::quiet_NaN(),
                     {}});
        }
      }
    }
  }
  sim.SetController(std::move(motion));
  if (localizer_) {
    if (params_.look_around_rad > 0) {
      panorama.Add(observe(), sim.OdometryNow().pose);
      localizer_->Initialize(filter, panorama.Observations(sim.OdometryNow().pose));
    } else {
      localizer_->Initialize(filter, observe());
    }
    localizer_->Attach(filter, observe);
  } else if (initializer_) {
    initializer_(filter, sim);
  } else {
    filter.InitializeGlobal();
  }
  const RgbdFrame* camera_frame = localizer_ ? &frame : nullptr;
  if (observer_) {
    observer_({0,
               sim.TimeS(),
               &filter,
               &sim,
               camera_frame,
               std::numeric_limits<double>::quiet_NaN(),
               {}});
  }
  ConvergenceTracker tracker(0.0);
  FilterTrace trace;
  int after = 0;
  while (sim.TimeS() < params_.max_sim_time_s) {
    if (!sim.Step()) continue;
    if (!filter.Update(sim.OdometryNow(), sim.LastScan())) continue;
    ConvergenceSample s;
    s.sim_time_s = sim.TimeS();
    // With the twin guard (f) the estimate's posterior among its twins counts as well.
    s.max_weight = localizer_ ? localizer_->ReportedMaxWeight(filter) : filter.max_weight();
    // With semantic+'s hysteresis (f) the estimate is the cluster at the place reported last.
    const ParticleCluster& reported =
        localizer_ ? localizer_->ReportedCluster(filter) : filter.best_cluster();
    s.spread_m = PositionSpread(reported);
    s.estimate = reported.mean;
    s.truth = sim.TruePose();
    s.particle_count = static_cast<int>(filter.particle_count());
    tracker.Add(s);
    trace.Add(filter, localizer_ ? localizer_->open_twins() : 0,
              localizer_ ? localizer_->frame_detections() : 0);
    const int iteration = tracker.Summary().iterations;
    if (observer_) {
      observer_({iteration, sim.TimeS(), &filter, &sim, camera_frame, s.max_weight,
                 localizer_ ? localizer_->TwinPoses(filter.estimate()) : std::vector<Pose2>{},
                 &reported});
    }
    // After the report of this update: twins seeded now are judged by the next laser update.
    if (localizer_) localizer_->AfterUpdate(filter);
    if (tracker.converged() && ++after > params_.updates_after_convergence) break;
    if (iteration >= params_.max_iterations) break;
  }
  // The source refers to this run's camera and simulation.
  if (localizer_) localizer_->Attach(filter, {});
  TrialResult r;
  r.method = method_;
  r.particles = amcl_params_.max_particles;
  r.seed = seed_;
  r.start = start_;
  r.summary = tracker.Summary();
  r.trace = std::move(trace);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Pose2 TrialStartPose(const World& world, const SimulationParams& sim_params, uint64_t seed,
                     int trial_index) {
  const PhysicsWorld probe(world, sim_params.robot);
  Rng rng(seed, 0x7a1a0000ull + static_cast<uint64_t>(trial_index));
  return DrawFreePose(world, probe, rng, 0.1);
}

}  // namespace semloc
