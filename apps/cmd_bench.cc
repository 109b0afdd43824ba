// semloc bench {sim,amcl,camera} [options]: one JSON object on stdout (CONTRACT.md).
#include <iostream>
#include <map>
#include <string>
#include <nlohmann/json.hpp>

#include "apps/cli_common.h"
#include "localization/amcl_bench_runner.h"
#include "sim/camera_bench_runner.h"
#include "sim/sim_bench_runner.h"
#include "worlds/input_error.h"

namespace semloc::cli {

namespace {

// {"2000": ..., "10000": ..., "30000": ...}
nlohmann::ordered_json ByCount(const std::map<int, double>& figures) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [n, v] : figures) j[std::to_string(n)] = v;
  return j;
}

// How many times faster the fast filter is: reference time / fast time, per count.
nlohmann::ordered_json Speedup(const std::map<int, double>& fast_ms,
                               const std::map<int, double>& reference_ms) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [n, v] : fast_ms) {
    const auto it = reference_ms.find(n);
    if (it != reference_ms.end() && v > 0.0) j[std::to_string(n)] = it->second / v;
  }
  return j;
}

nlohmann::ordered_json AmclBenchJson(const AmclBenchResult& r) {
  nlohmann::ordered_json j;
  j["particle_beam_evals_per_s"] = r.particle_beam_evals_per_s;
  j["beams"] = r.beams;
  j["iteration_ms"] = ByCount(r.iteration_ms);
  j["resample_ms"] = ByCount(r.resample_ms);
  j["threads"] = r.threads;
  j["repetitions"] = r.repetitions;
  if (r.reference) {
    nlohmann::ordered_json ref;
    ref["implementation"] =
        "ReferenceAmcl: array of structs, double, std::mt19937 + "
        "std::normal_distribution, O(N^2) resampling";
    ref["particle_beam_evals_per_s"] = r.reference_particle_beam_evals_per_s;
    ref["beams"] = r.beams;
    ref["iteration_ms"] = ByCount(r.reference_iteration_ms);
    ref["resample_ms"] = ByCount(r.reference_resample_ms);
    ref["threads"] = 1;
    nlohmann::ordered_json speedup;
    speedup["particle_beam_evals_per_s"] =
        r.reference_particle_beam_evals_per_s > 0.0
            ? r.particle_beam_evals_per_s / r.reference_particle_beam_evals_per_s
            : 0.0;
    speedup["iteration_ms"] = Speedup(r.iteration_ms, r.reference_iteration_ms);
    speedup["resample_ms"] = Speedup(r.resample_ms, r.reference_resample_ms);
    ref["speedup"] = speedup;
    j["reference"] = ref;
  }
  return j;
}

}  // namespace

void AddBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Measure speed; prints one JSON object");
  bench->require_subcommand(1);

  auto* sim = bench->add_subcommand(
      "sim", "Simulated seconds per wall second: one robot, 360-beam lidar, wandering a hotel");
  static SimBenchOptions so;
  sim->add_option("--rooms", so.rooms, "Hotel rooms")->capture_default_str();
  sim->add_option("--people", so.people, "People walking the corridors")->capture_default_str();
  sim->add_option("--sim-seconds", so.sim_seconds, "Simulated duration")->capture_default_str();
  sim->add_option("--seed", so.seed, "Seed")->capture_default_str();
  sim->callback([] {
    if (so.sim_seconds <= 0) throw InputError("command line", 0, "--sim-seconds", "must be positive");
    const SimBenchResult r = RunSimBench(so);
    nlohmann::ordered_json j;
    j["sim_seconds_per_wall_second"] = r.sim_seconds_per_wall_second;
    j["rooms"] = r.rooms;
    j["lidar_beams"] = r.lidar_beams;
    j["people"] = r.people;
    j["sim_seconds"] = r.sim_seconds;
    j["wall_seconds"] = r.wall_seconds;
    j["scans"] = r.scans;
    j["distance_m"] = r.distance_m;
    j["threads"] = 1;
    std::cout << j.dump() << "\n";
  });

  auto* amcl = bench->add_subcommand(
      "amcl",
      "AMCL speed: particle-beam evaluations per second, filter iteration and resampling at "
      "2000, 10000 and 30000 particles, beside the plain reference implementation");
  static AmclBenchOptions ao;
  static bool quick = false;
  amcl->add_option("--threads", ao.threads, "Threads of the fast filter (the reference: 1)")
      ->capture_default_str();
  amcl->add_option("--beams", ao.beams, "Beams the sensor model uses (laser_max_beams)")
      ->capture_default_str();
  amcl->add_option("--repetitions", ao.repetitions, "Timed runs per figure (the median is kept)")
      ->capture_default_str();
  amcl->add_flag("--reference,!--no-reference", ao.reference,
                 "Also measure the reference implementation in the same run")
      ->capture_default_str();
  amcl->add_flag("--quick", quick, "One timed run per figure (a smoke test, noisy figures)");
  amcl->callback([] {
    if (ao.threads < 1) throw InputError("command line", 0, "--threads", "must be >= 1");
    if (ao.beams < 2) throw InputError("command line", 0, "--beams", "must be >= 2");
    if (ao.repetitions < 1) throw InputError("command line", 0, "--repetitions", "must be >= 1");
    AmclBenchOptions options = ao;
    if (quick) options.repetitions = 1;
    std::cout << AmclBenchJson(RunAmclBench(options)).dump() << "\n";
  });

  auto* camera = bench->add_subcommand(
      "camera", "RGB-D frames per second: render, read back, segmentation model, depth noise");
  static CameraBenchOptions co;
  camera->add_option("--width", co.width, "Image width (D435 intrinsics scaled)")
      ->capture_default_str();
  camera->add_option("--height", co.height, "Image height")->capture_default_str();
  camera->add_option("--frames", co.frames, "Frames to time")->capture_default_str();
  camera->add_option("--template", co.template_name, "World template")->capture_default_str();
  camera->add_option("--rooms", co.rooms, "Rooms of the world")->capture_default_str();
  camera->add_option("--people", co.people, "People walking the corridors")->capture_default_str();
  camera->add_option("--seed", co.seed, "Seed")->capture_default_str();
  camera->add_option("--threads", co.threads, "llvmpipe rasterizer threads (1: the caller's)")
      ->capture_default_str();
  camera->callback([] {
    const CameraBenchResult r = RunCameraBench(co);
    nlohmann::ordered_json j;
    j["frames_per_s"] = r.frames_per_s;
    j["width"] = r.width;
    j["height"] = r.height;
    j["egl_platform"] = r.egl_platform;
    j["gl_renderer"] = r.gl_renderer;
    j["frames"] = r.frames;
    j["wall_seconds"] = r.wall_seconds;
    j["ms_per_frame"] = r.ms_per_frame;
    j["cpu_ms_per_frame"] = r.cpu_ms_per_frame;
    j["triangles_per_frame"] = r.triangles_per_frame;
    j["world_triangles"] = r.world_triangles;
    j["detections_per_frame"] = r.detections_per_frame;
    j["objects"] = r.objects;
    j["people"] = r.people;
    j["threads"] = r.threads;
    std::cout << j.dump() << "\n";
  });
}

}  // namespace semloc::cli
