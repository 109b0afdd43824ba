// The RGB-D camera's hot path at the two D435 presets: one full frame (render, read back,
// segmentation model, depth noise) from a corridor of the 40-room hotel with people walking,
// and the renderer alone, timed in wall time (llvmpipe works in other threads when allowed).
// Single-threaded like `semloc bench camera`: LP_NUM_THREADS=0 unless the caller set it.
// Run: semloc_bench --benchmark_filter=Camera.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <stdexcept>

#include "bench/hotel_fixtures.h"
#include "render/camera_renderer.h"
#include "robot/rgbd_frame.h"
#include "robot/robot_description.h"
#include "sim/physics_world.h"
#include "sim/rgbd_camera.h"
#include "worlds/generator.h"
#include "worlds/random.h"
#include "worlds/world.h"

namespace semloc {
namespace {

const World& Hotel40() { return BenchHotel(40, 10); }

// Mesa reads LP_NUM_THREADS when the first EGL display is initialized.
void SingleThreadedLlvmpipe() { ::setenv("LP_NUM_THREADS", "0", 0); }

void BM_CameraFrame(benchmark::State& state) {
  SingleThreadedLlvmpipe();
  const World& w = Hotel40();
  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  physics.ResetRobot(CorridorPose(w, physics));
  RgbdCameraParams p = RgbdCameraParamsFor(robot);
  p.intrinsics = D435Intrinsics(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  RgbdCamera camera(w, p);
  Rng rng(7);
  RgbdFrame frame;
  camera.Capture(physics, 0.0, rng, &frame);  // sizes every buffer once
  for (auto _ : state) {
    camera.Capture(physics, 0.0, rng, &frame);
    benchmark::DoNotOptimize(frame.depth_mm.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(camera.EglPlatformName()));
}
BENCHMARK(BM_CameraFrame)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CameraRenderOnly(benchmark::State& state) {
  SingleThreadedLlvmpipe();
  const World& w = Hotel40();
  const RobotDescription robot;
  const PhysicsWorld physics(w, robot);
  const Pose2 pose = CorridorPose(w, physics).Compose(robot.camera_mount);
  CameraRenderer renderer(
      w, D435Intrinsics(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))));
  for (auto _ : state) {
    renderer.Render(pose, robot.camera_height_m);
    benchmark::DoNotOptimize(renderer.depth_m().data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(renderer.stats().triangles_drawn);
}
BENCHMARK(BM_CameraRenderOnly)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace semloc
