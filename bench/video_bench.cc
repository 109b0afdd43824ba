// Convergence videos: one 1280x720 top-down frame of the paper world with 10,000 particles,
// lidar endpoints and a camera inset, rendered (EGL / llvmpipe, read back, OpenCV overlay)
// and encoded as H.264 (OpenCV VideoWriter, FFmpeg libx264). Issue 8's target: >= 30 frames/s.
// Run alone (llvmpipe and libx264 use every core they are given):
//   semloc_bench --benchmark_filter=Video
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "render/topdown_renderer.h"
#include "render/video_writer.h"
#include "worlds/generator.h"
#include "worlds/random.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

struct BenchScene {
  World world;
  OccupancyGrid grid;
  LandmarkMap landmarks;
  std::vector<float> x, y, yaw, w;
  std::vector<Vec2> scan;
  RgbdFrame camera;
  TopDownScene scene;
};

// The paper world; 10,000 particles, a third in a tight cluster (a converging belief) and the
// rest uniform over the free cells; 360 lidar endpoints on a circle; a 320x240 camera image
// with two masked detections.
BenchScene& Scene() {
  static BenchScene s = [] {
    BenchScene b;
    GeneratorParams gp;
    gp.template_name = "paper";
    gp.seed = 1;
    b.world = GenerateWorld(gp);
    b.grid = RasterizeWorld(b.world);
    b.landmarks = LandmarksFromWorld(b.world);
    std::vector<Vec2> free;
    for (int cy = 0; cy < b.grid.height; ++cy) {
      for (int cx = 0; cx < b.grid.width; ++cx) {
        if (b.grid.IsFree(cx, cy)) free.push_back(b.grid.CellCentre(cx, cy));
      }
    }
    Rng rng(5);
    const int n = 10000;
    const Vec2 centre = free[free.size() / 2];
    for (int i = 0; i < n; ++i) {
      const bool clustered = i % 3 == 0;
      const Vec2 p = clustered ? Vec2{centre.x + 0.3 * rng.Normal(), centre.y + 0.3 * rng.Normal()}
                               : free[static_cast<size_t>(rng.Uniform() * (free.size() - 1))];
      b.x.push_back(static_cast<float>(p.x));
      b.y.push_back(static_cast<float>(p.y));
      b.yaw.push_back(static_cast<float>(M_PI * (2.0 * rng.Uniform() - 1.0)));
      b.w.push_back(static_cast<float>(clustered ? 3.0 : 0.5 + rng.Uniform()));
    }
    for (int k = 0; k < 360; ++k) {
      const double a = k * M_PI / 180.0;
      b.scan.push_back({centre.x + 3.0 * std::cos(a), centre.y + 2.0 * std::sin(a)});
    }
    CameraIntrinsics& in = b.camera.intrinsics;
    in.width = 320;
    in.height = 240;
    b.camera.rgb.assign(320 * 240 * 3, 150);
    b.camera.instance_ids.assign(320 * 240, 0);
    for (int v = 120; v < 200; ++v) {
      for (int u = 40; u < 140; ++u) b.camera.instance_ids[v * 320 + u] = 1;
      for (int u = 200; u < 260; ++u) b.camera.instance_ids[v * 320 + u] = 2;
    }
    b.camera.detections = {{1, ObjectClass::kTable, 0.93f, 8000, -1},
                           {2, ObjectClass::kChair, 0.81f, 4800, -1}};
    TopDownScene& s = b.scene;
    s.grid = &b.grid;
    s.landmarks = &b.landmarks;
    s.particle_x_m = b.x;
    s.particle_y_m = b.y;
    s.particle_yaw_rad = b.yaw;
    s.particle_weight = b.w;
    s.truth = Pose2{centre.x, centre.y, 0.3};
    s.estimate = Pose2{centre.x + 0.05, centre.y - 0.04, 0.28};
    s.estimate_covariance.diagonal() << 0.09, 0.04, 0.01;
    s.scan_endpoints = b.scan;
    s.camera = &b.camera;
    s.hud = {"semantic+", 17, 12.5, 0.41, 0.06, 0.02, ""};
    return b;
  }();
  return s;
}

void BM_VideoFrameRenderEncode(benchmark::State& state) {
  BenchScene& b = Scene();
  TopDownRenderer renderer;  // 1280x720
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("semloc_video_bench_" + std::to_string(::getpid()) + ".mp4"))
                               .string();
  Mp4VideoWriter video(path, renderer.params().width, renderer.params().height, 10.0);
  int iteration = 0;
  for (auto _ : state) {
    b.scene.hud.iteration = ++iteration;
    video.Write(renderer.Render(b.scene));
  }
  video.Close();
  std::filesystem::remove(path);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["particles"] = static_cast<double>(b.x.size());
  state.SetLabel("1280x720 " + std::string(renderer.egl().PlatformName()));
}
BENCHMARK(BM_VideoFrameRenderEncode)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_VideoFrameRenderOnly(benchmark::State& state) {
  BenchScene& b = Scene();
  TopDownRenderer renderer;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(b.scene).data);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VideoFrameRenderOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace semloc
