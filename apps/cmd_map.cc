// semloc map build WORLD.yaml [--seed S] [--poses scan-matched|ground-truth] -o MAPDIR
// semloc map build --log LOG [--poses ground-truth|scan-matched] -o MAPDIR
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/cli_common.h"
#include "apps/output_dir.h"
#include "apps/report_json.h"
#include "render/semantic_map_render.h"
#include "render/world_render.h"
#include "robot/carmen_log.h"
#include "sim/rgbd_camera.h"
#include "sim/semantic_map_builder.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/world_io.h"

namespace semloc::cli {

namespace {

struct MapBuildOptions {
  std::string world, log, out, poses;
  uint64_t seed = 0;
  double camera_hz = 3.0;
  std::string camera = "d435_320x240";
  double resolution_m = 0.05;
};

nlohmann::ordered_json GridJson(const GridMetrics& g) {
  nlohmann::ordered_json j;
  for (const auto& [k, v] : GridReportEntries(g)) j[k] = v;
  return j;
}

// The pose error along a scan-matched tour: `trajectory.csv` (one row per integrated scan:
// the estimated and the true base pose) and its summary for report.json.
nlohmann::ordered_json PoseErrorJson(const SemanticMapBuildResult& r,
                                     const std::filesystem::path& csv) {
  std::ofstream out(csv);
  out << "stamp_s,x,y,yaw_rad,true_x,true_y,true_yaw_rad,error_m,yaw_error_rad,score,matched\n";
  double max_m = 0.0, sum2 = 0.0, max_yaw = 0.0, final_m = 0.0;
  const size_t n = std::min(r.trajectory.size(), r.true_poses.size());
  for (size_t i = 0; i < n; ++i) {
    const Pose2& e = r.trajectory[i].pose;
    const Pose2& t = r.true_poses[i];
    const double err = std::hypot(e.x - t.x, e.y - t.y);
    const double yaw = NormalizeAngle(e.yaw_rad - t.yaw_rad);
    max_m = std::max(max_m, err);
    max_yaw = std::max(max_yaw, std::abs(yaw));
    sum2 += err * err;
    final_m = err;
    out << r.trajectory[i].stamp_s << ',' << e.x << ',' << e.y << ',' << e.yaw_rad << ',' << t.x
        << ',' << t.y << ',' << t.yaw_rad << ',' << err << ',' << yaw << ','
        << r.trajectory[i].score << ',' << (r.trajectory[i].matched ? 1 : 0) << '\n';
  }
  if (!out) throw InputError(csv.string(), 0, "", "cannot write the trajectory");
  return {{"scans", n},
          {"max_m", max_m},
          {"rms_m", n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0},
          {"final_m", final_m},
          {"max_yaw_rad", max_yaw}};
}

void BuildFromWorld(const MapBuildOptions& o) {
  const World world = LoadWorld(o.world);
  SemanticMapBuildParams p;
  p.seed = o.seed;
  p.poses = o.poses == "ground-truth" ? MappingPoses::kGroundTruth : MappingPoses::kScanMatched;
  p.camera_hz = o.camera_hz;
  p.camera_preset = o.camera;
  p.resolution_m = o.resolution_m;
  p.sim.lidar = LidarParamsFor(p.sim.robot);
  CameraPreset(o.camera);  // checks the name (InputError)
  ProgressBar bar("map build");
  const auto staging = StagingDir(o.out);
  try {
    const SemanticMapBuildResult r =
        BuildSemanticMap(world, p, [&](size_t d, size_t t, double) { bar.Update(d, t); });
    SaveMapServer(r.grid, staging.string());
    SaveLandmarkMap(r.landmarks, (staging / "semantic.yaml").string());
    SavePng(RenderSemanticMap(r.grid, r.landmarks), (staging / "semantic_map.png").string());
    nlohmann::ordered_json j;
    j["poses"] = p.poses == MappingPoses::kGroundTruth ? "ground-truth" : "scan-matched";
    j["grid"] = GridJson(r.grid_metrics);
    if (!r.trajectory.empty()) {
      j["pose_error"] = PoseErrorJson(r, staging / "trajectory.csv");
      j["loop_closures"] = r.loop_closures;
      j["pose_graph_s"] = r.pose_graph_s;
    }
    const LandmarkMetrics& l = r.landmark_metrics;
    j["landmarks"] = {{"recall", l.recall},
                      {"precision", l.precision},
                      {"median_centroid_error_m", l.median_centroid_error_m},
                      {"dynamic_in_map", l.dynamic_in_map},
                      {"count", l.count},
                      {"static_objects", l.static_objects},
                      {"class_accuracy", l.class_accuracy}};
    // Extension: the same numbers per class, for the classes of the world or the map.
    nlohmann::ordered_json per_class = nlohmann::ordered_json::object();
    for (const ClassLandmarkMetrics& c : l.per_class) {
      per_class[std::string(ObjectClassName(c.cls))] = {
          {"recall", c.recall},
          {"precision", c.precision},
          {"median_centroid_error_m", c.median_centroid_error_m},
          {"count", c.count},
          {"static_objects", c.static_objects}};
    }
    j["landmarks"]["per_class"] = per_class;
    j["wall_time_s"] = r.wall_time_s;
    j["sim_time_s"] = r.sim_time_s;
    j["scans"] = r.scans;
    j["camera_frames"] = r.frames;
    j["tour_stops"] = r.rooms_toured;
    j["tour_complete"] = r.tour_complete;
    j["egl_platform"] = r.egl_platform;
    j["world"] = o.world;
    j["seed"] = o.seed;
    WriteJsonFile(j, (staging / "report.json").string());
    Publish(staging, o.out);
    if (!r.tour_complete) {
      std::cerr << "warning: the coverage tour did not finish within " << p.max_sim_time_s
                << " s of simulated time; rooms it did not reach are missing from the map\n";
    }
    std::cerr << "wrote " << o.out << ": occupied F1 " << r.grid_metrics.occupied_f1 << ", "
              << l.count << " landmarks (recall " << l.recall << ", precision " << l.precision
              << ", median centroid error " << l.median_centroid_error_m << " m) in "
              << r.wall_time_s << " s wall for " << r.sim_time_s << " s of tour\n";
  } catch (...) {
    std::filesystem::remove_all(staging);
    throw;
  }
}

void BuildFromLog(const MapBuildOptions& o) {
  const CarmenLog log = ReadCarmenLog(o.log);
  if (log.scans.empty()) throw InputError(o.log, 0, "", "the log has no laser scans");
  ScanMatchedMappingParams mp;
  mp.mapper.resolution_m = o.resolution_m;
  const bool matched = o.poses == "scan-matched";
  mp.scan_matching = matched;
  mp.keep_scans = matched;
  const auto t0 = std::chrono::steady_clock::now();
  ScanMatchedMapping mapping(mp);
  OccupancyMapper mapper(mp.mapper);
  ProgressBar bar("map build");
  for (size_t i = 0; i < log.scans.size(); ++i) {
    const CarmenScan& s = log.scans[i];
    if (matched) {
      OdometryReading odom;
      odom.stamp_s = s.scan.stamp_s;
      odom.pose = s.odom_pose;
      mapping.AddScan(odom, s.scan);
    } else {
      mapper.Integrate(s.scan, s.pose);
    }
    if (i % 50 == 0 || i + 1 == log.scans.size()) bar.Update(i + 1, log.scans.size());
  }
  if (matched) {  // the pose graph back end, then the grid from its poses
    const PoseGraphMappingParams pg;
    mapping.SetPoses(
        OptimizeTrajectory(mapping.Trajectory(), mapping.Scans(), pg, mp.mapper).poses);
  }
  const OccupancyGrid grid = (matched ? mapping.mapper() : mapper).ToOccupancyGrid(10);
  const auto staging = StagingDir(o.out);
  try {
    SaveMapServer(grid, staging.string());
    SaveLandmarkMap(LandmarkMap{}, (staging / "semantic.yaml").string());
    SavePng(RenderSemanticMap(grid, LandmarkMap{}), (staging / "semantic_map.png").string());
    nlohmann::ordered_json j;
    j["poses"] = matched ? "scan-matched" : "ground-truth";
    j["log"] = o.log;
    j["scans"] = log.scans.size();
    j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteJsonFile(j, (staging / "report.json").string());
    Publish(staging, o.out);
  } catch (...) {
    std::filesystem::remove_all(staging);
    throw;
  }
  std::cerr << "wrote " << o.out << " (" << grid.width << " x " << grid.height << " cells)\n";
}

}  // namespace

void AddMapCommands(CLI::App& app) {
  CLI::App* map = app.add_subcommand("map", "Build maps");
  map->require_subcommand(1);
  auto* build = map->add_subcommand(
      "build", "Build a semantic grid map from a simulated coverage tour, or a grid from a log");
  static MapBuildOptions o;
  auto* world = build->add_option("world", o.world, "World YAML");
  auto* log = build->add_option("--log", o.log, "CARMEN log (grid only)");
  world->excludes(log);
  build->add_option("--seed", o.seed, "Seed")->capture_default_str();
  build->add_option("--poses", o.poses,
                    "scan-matched (default for worlds) or ground-truth (default for logs)");
  build->add_option("--camera-hz", o.camera_hz, "Camera frames used per second")
      ->capture_default_str();
  build->add_option("--camera", o.camera, "Camera preset: " + CameraPresetList())
      ->capture_default_str();
  build->add_option("--resolution", o.resolution_m, "Grid cell size, m")->capture_default_str();
  build->add_option("-o,--output", o.out, "Output map directory")->required();
  build->callback([] {
    if (o.world.empty() == o.log.empty()) {
      throw InputError("command line", 0, "WORLD/--log", "give a world file or --log, not both");
    }
    if (o.poses.empty()) o.poses = o.world.empty() ? "ground-truth" : "scan-matched";
    if (o.poses != "scan-matched" && o.poses != "ground-truth") {
      throw InputError("command line", 0, "--poses", "expected scan-matched or ground-truth");
    }
    if (!(o.camera_hz > 0 && o.camera_hz <= 30)) {
      throw InputError("command line", 0, "--camera-hz", "must be in (0, 30]");
    }
    if (!(o.resolution_m >= 0.01 && o.resolution_m <= 0.5)) {
      throw InputError("command line", 0, "--resolution", "must be in [0.01, 0.5] m");
    }
    if (o.world.empty()) {
      BuildFromLog(o);
    } else {
      BuildFromWorld(o);
    }
  });
}

}  // namespace semloc::cli
