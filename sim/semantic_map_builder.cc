#include "sim/semantic_map_builder.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "robot/coverage_tour.h"
#include "sim/scenario.h"
#include "worlds/rasterize.h"

namespace semloc {

SemanticMapBuildResult BuildSemanticMap(const World& world, const SemanticMapBuildParams& p,
                                        const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  SemanticMapBuildResult r;
  SimulationParams sp = p.sim;
  // The tour starts at a free pose drawn from the seed; the map frame is the world frame
  // (the start is known, as a robot's map frame is wherever mapping began).
  const PhysicsWorld probe(world, sp.robot);
  Rng start_rng(p.seed, 0x3a9);
  const Pose2 start = DrawFreePose(world, probe, start_rng, 0.1);
  Simulation sim(world, sp, start, p.seed);
  const OccupancyGrid cspace = ConfigurationSpace(world, sp.robot);
  auto tour_owner = std::make_unique<CoverageTour>(world, cspace, start, sp.robot);
  const CoverageTour* tour = tour_owner.get();
  sim.SetController(std::move(tour_owner));

  RgbdCameraParams cam = RgbdCameraParamsFor(sp.robot);
  ApplyCameraPreset(p.camera_preset, &cam);
  cam.rate_hz = p.camera_hz;
  RgbdCamera camera(world, cam);
  r.egl_platform = std::string(camera.EglPlatformName());
  Rng camera_rng(p.seed, 0xca3);

  ScanMatchedMappingParams mp = p.mapping;
  mp.mapper.resolution_m = p.resolution_m;
  mp.scan_matching = p.poses == MappingPoses::kScanMatched;
  const bool back_end = mp.scan_matching && p.pose_graph.enabled;
  mp.keep_scans = back_end;
  if (back_end) CheckPoseGraphMappingParams(p.pose_graph, "map build parameters");
  ScanMatchedMapping mapping(mp, start);  // odom frame origin = the start in the world frame
  OccupancyMapper truth_mapper(mp.mapper);
  SemanticMapper semantic(p.semantic);

  // Scan-matched poses exist at the scans (5 Hz) and the camera's frames (3 Hz) fall between
  // them: a frame waits for the scan after it and takes the corrected pose interpolated to
  // its time between the two (as a tf lookup waits for the transform at the frame's stamp).
  // The pose at the scan before would be up to a scan period old, 0.05-0.1 rad behind a robot
  // turning at 0.6 rad/s.
  struct PendingFrame {
    double stamp_s;
    std::vector<SemanticObservation> observations;
  };
  std::vector<PendingFrame> pending;
  // With the back end, every frame is kept with its pose relative to the newest trajectory
  // node instead, and the landmarks are fused once the poses are optimised (as the grid is
  // rebuilt): a landmark seen on the way out and on the way back would otherwise keep both
  // front-end poses of the moment, half a corridor's drift apart.
  struct AnchoredFrame {
    size_t node;     // index into mapping.Trajectory(), or kNoNode: pose is absolute
    Pose2 relative;  // the frame's pose in that node's frame
    std::vector<SemanticObservation> observations;
  };
  constexpr size_t kNoNode = static_cast<size_t>(-1);
  std::vector<AnchoredFrame> anchored;
  auto integrate_scan_matched = [&](std::vector<SemanticObservation> observations,
                                    const Pose2& pose) {
    if (!back_end) {
      semantic.Integrate(observations, pose);
      return;
    }
    const std::vector<MappedScan>& t = mapping.Trajectory();
    if (t.empty()) {
      anchored.push_back({kNoNode, pose, std::move(observations)});
    } else {
      anchored.push_back(
          {t.size() - 1, InversePose(t.back().pose).Compose(pose), std::move(observations)});
    }
  };
  double prev_scan_s = 0.0;
  Pose2 prev_scan_pose = start;
  bool have_scan = false;
  auto interpolate = [](const Pose2& a, const Pose2& b, double f) {
    return Pose2{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
                 NormalizeAngle(a.yaw_rad + f * NormalizeAngle(b.yaw_rad - a.yaw_rad))};
  };

  size_t last_stop = 0;
  while (!tour->Done() && sim.TimeS() < p.max_sim_time_s) {
    if (sim.Step()) {
      ++r.scans;
      if (p.poses == MappingPoses::kScanMatched) {
        if (mapping.AddScan(sim.OdometryNow(), sim.LastScan())) {
          r.true_poses.push_back(sim.TruePose());
        }
        const double now_s = sim.LastScan().stamp_s;
        const Pose2 now_pose = mapping.CurrentPose();
        for (PendingFrame& f : pending) {
          const double span = now_s - prev_scan_s;
          const double frac = have_scan && span > 0.0
                                  ? std::clamp((f.stamp_s - prev_scan_s) / span, 0.0, 1.0)
                                  : 1.0;
          integrate_scan_matched(std::move(f.observations),
                                 interpolate(prev_scan_pose, now_pose, frac));
        }
        pending.clear();
        prev_scan_s = now_s;
        prev_scan_pose = now_pose;
        have_scan = true;
      } else {
        truth_mapper.Integrate(sim.LastScan(), sim.TruePose());
      }
    }
    if (camera.Update(sim.physics(), sim.TimeS(), camera_rng)) {
      ++r.frames;
      std::vector<SemanticObservation> observations =
          ExtractSemanticObservations(camera.LastFrame(), p.observation);
      if (p.poses == MappingPoses::kGroundTruth) {
        semantic.Integrate(observations, sim.TruePose());
      } else if (have_scan && sim.TimeS() <= prev_scan_s + 1e-9) {
        integrate_scan_matched(std::move(observations), prev_scan_pose);  // taken with the scan
      } else {
        pending.push_back({sim.TimeS(), std::move(observations)});
      }
    }
    if (progress && tour->CurrentStop() != last_stop) {
      last_stop = tour->CurrentStop();
      progress(last_stop, tour->Stops().size(), sim.TimeS());
    }
  }
  if (back_end) {
    const auto tb = std::chrono::steady_clock::now();
    const PoseGraphMappingResult g =
        OptimizeTrajectory(mapping.Trajectory(), mapping.Scans(), p.pose_graph, mp.mapper);
    mapping.SetPoses(g.poses);
    r.loop_closures = g.closures;
    const std::vector<MappedScan>& t = mapping.Trajectory();
    for (const AnchoredFrame& f : anchored) {
      semantic.Integrate(f.observations,
                         f.node == kNoNode ? f.relative : t[f.node].pose.Compose(f.relative));
    }
    r.pose_graph_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
  }
  RasterizeOptions ro;
  ro.resolution_m = p.resolution_m;
  const OccupancyGrid truth = RasterizeWorld(world, ro);
  const OccupancyMapper& mapper =
      p.poses == MappingPoses::kScanMatched ? mapping.mapper() : truth_mapper;
  r.grid = mapper.ToOccupancyGridLike(truth);
  if (p.poses == MappingPoses::kScanMatched) r.trajectory = mapping.Trajectory();
  r.grid_metrics = CompareGrids(r.grid, truth);
  r.landmarks = semantic.Build();
  r.landmark_metrics = EvaluateLandmarks(r.landmarks, world);
  r.sim_time_s = sim.TimeS();
  r.rooms_toured = static_cast<int>(tour->Stops().size());
  r.tour_complete = tour->Done();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace semloc
