#include "sim/camera_bench_runner.h"

#include <time.h>

#include <chrono>
#include <cstdlib>

#include "robot/rgbd_frame.h"
#include "robot/wander_controller.h"
#include "sim/rgbd_camera.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"

namespace semloc {

namespace {

// CPU time of the whole process (every llvmpipe thread included), in seconds.
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

CameraBenchResult RunCameraBench(const CameraBenchOptions& o) {
  if (o.width < 16 || o.width > 4096)
    throw InputError("command line", 0, "--width", "must be in 16..4096");
  if (o.height < 16 || o.height > 4096)
    throw InputError("command line", 0, "--height", "must be in 16..4096");
  if (o.frames < 1) throw InputError("command line", 0, "--frames", "must be at least 1");
  if (o.threads < 1 || o.threads > 64)
    throw InputError("command line", 0, "--threads", "must be in 1..64");
  const std::string lp_threads = o.threads == 1 ? "0" : std::to_string(o.threads);
  ::setenv("LP_NUM_THREADS", lp_threads.c_str(), 1);

  GeneratorParams gp;
  gp.template_name = o.template_name;
  gp.rooms = o.rooms;
  gp.people = o.people;
  gp.seed = o.seed;
  const World world = GenerateWorld(gp);
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  const auto owned = MakeWanderingSimulation(world, sp, o.seed, 0xca3e7a);
  Simulation& sim = *owned;

  RgbdCameraParams cp = RgbdCameraParamsFor(sp.robot);
  cp.intrinsics = D435Intrinsics(o.width, o.height);
  CheckRgbdCameraParams(cp, "command line");
  RgbdCamera camera(world, cp);
  Rng rng(o.seed, 0xf7a3e5);
  RgbdFrame frame;
  camera.Capture(sim.physics(), sim.TimeS(), rng, &frame);  // sizes every buffer once

  CameraBenchResult r;
  double wall_s = 0.0, cpu_s = 0.0;
  int64_t triangles = 0, detections = 0;
  for (int i = 0; i < o.frames; ++i) {
    sim.RunUntil(sim.TimeS() + camera.PeriodS());
    const double c0 = ProcessCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    camera.Capture(sim.physics(), sim.TimeS(), rng, &frame);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_s += ProcessCpuSeconds() - c0;
    triangles += camera.renderer().stats().triangles_drawn;
    detections += static_cast<int64_t>(frame.detections.size());
  }
  r.frames = o.frames;
  r.wall_seconds = wall_s;
  r.frames_per_s = o.frames / wall_s;
  r.ms_per_frame = 1000.0 * wall_s / o.frames;
  r.cpu_ms_per_frame = 1000.0 * cpu_s / o.frames;
  r.width = o.width;
  r.height = o.height;
  r.egl_platform = std::string(camera.EglPlatformName());
  r.gl_renderer = camera.renderer().egl().GlRenderer();
  r.triangles_per_frame = static_cast<double>(triangles) / o.frames;
  r.world_triangles = static_cast<int64_t>(camera.renderer().TriangleCount());
  r.detections_per_frame = static_cast<double>(detections) / o.frames;
  r.threads = o.threads;
  r.objects = static_cast<int>(world.objects.size());
  r.people = o.people;
  return r;
}

}  // namespace semloc
