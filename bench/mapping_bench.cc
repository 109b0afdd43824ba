// The grid mapper's hot paths on the paper world: one OccupancyMapper update with a 360-beam
// LDS-01 scan (Bresenham rays, log-odds), and one scan-to-map match as ScanMatchedMapping
// does it (the map window around the guess, its likelihood field, then the correlative search
// and Gauss-Newton refinement), split into the window and the match.
// Run: semloc_bench --benchmark_filter='Mapper|ScanMatch'.
//
// The scans are a simulated coverage tour's first 120 s; each benchmark cycles through them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "localization/occupancy_mapper.h"
#include "localization/scan_matcher.h"
#include "robot/coverage_tour.h"
#include "sim/simulation.h"
#include "worlds/generator.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

struct Recording {
  World world;
  Pose2 start;
  std::vector<LaserScan> scans;
  std::vector<OdometryReading> odometry;
  std::vector<Pose2> truth;
};

const Recording& PaperTour() {
  static const Recording rec = [] {
    Recording r;
    GeneratorParams gp;
    gp.template_name = "paper";
    r.world = GenerateWorld(gp);
    r.start = {6.0, 7.0, 0.0};
    const SimulationParams sp;
    const OccupancyGrid config_space = ConfigurationSpace(r.world, sp.robot);
    Simulation sim(r.world, sp, r.start, 11);
    sim.SetController(std::make_unique<CoverageTour>(r.world, config_space, r.start, sp.robot));
    while (sim.TimeS() < 120.0) {
      if (!sim.Step()) continue;
      r.scans.push_back(sim.LastScan());
      r.odometry.push_back(sim.OdometryNow());
      r.truth.push_back(sim.TruePose());
    }
    return r;
  }();
  return rec;
}

// The map of the whole recording at the true poses.
const OccupancyMapper& TruthMap() {
  static const OccupancyMapper mapper = [] {
    const Recording& r = PaperTour();
    OccupancyMapper m;
    for (size_t i = 0; i < r.scans.size(); ++i) m.Integrate(r.scans[i], r.truth[i]);
    return m;
  }();
  return mapper;
}

// PR table 9.1 for one scan: 360 beams traced and updated.
void BM_MapperIntegrate360(benchmark::State& state) {
  const Recording& r = PaperTour();
  OccupancyMapper mapper;
  for (size_t i = 0; i < r.scans.size(); ++i) mapper.Integrate(r.scans[i], r.truth[i]);  // grown
  size_t i = 0;
  for (auto _ : state) {
    mapper.Integrate(r.scans[i], r.truth[i]);
    i = (i + 1) % r.scans.size();
  }
  state.counters["beams"] = static_cast<double>(r.scans[0].ranges_m.size());
  state.counters["scans_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MapperIntegrate360)->Unit(benchmark::kMicrosecond);

// A guess off the truth the way one step of drifting odometry is: 2 cm, 1 cm, 0.01 rad.
Pose2 Guess(const Pose2& truth) { return {truth.x + 0.02, truth.y - 0.01, truth.yaw_rad + 0.01}; }

MapWindow WindowAround(const OccupancyMapper& map, const ScanMatcher& matcher, const Pose2& guess,
                       const LaserScan& scan) {
  const double h = matcher.WindowHalfSizeM(scan);
  Aabb window;
  window.Extend(Vec2{guess.x - h, guess.y - h});
  window.Extend(Vec2{guess.x + h, guess.y + h});
  MapWindow w;
  map.ExtractWindow(window, matcher.params().occupied_thresh, &w);
  return w;
}

// The map window and its likelihood field (ScanMatcher::SetMap), per scan.
void BM_ScanMatchWindow(benchmark::State& state) {
  const Recording& r = PaperTour();
  const OccupancyMapper& map = TruthMap();
  ScanMatcher matcher;
  size_t i = 0;
  for (auto _ : state) {
    const Pose2 guess = Guess(r.truth[i]);
    matcher.SetMap(WindowAround(map, matcher, guess, r.scans[i]));
    i = (i + 1) % r.scans.size();
  }
}
BENCHMARK(BM_ScanMatchWindow)->Unit(benchmark::kMicrosecond);

// The match alone: correlative search (+-0.3 m, +-0.3 rad) and Gauss-Newton.
void BM_ScanMatchMatch(benchmark::State& state) {
  const Recording& r = PaperTour();
  const OccupancyMapper& map = TruthMap();
  // One matcher per scan, its field built once, so that the loop times Match only.
  std::vector<std::unique_ptr<ScanMatcher>> matchers;
  const size_t n = std::min<size_t>(r.scans.size(), 64);
  for (size_t k = 0; k < n; ++k) {
    matchers.push_back(std::make_unique<ScanMatcher>());
    matchers.back()->SetMap(WindowAround(map, *matchers.back(), Guess(r.truth[k]), r.scans[k]));
  }
  size_t i = 0;
  double error_m = 0.0;
  for (auto _ : state) {
    const ScanMatchResult m = matchers[i]->Match(r.scans[i], Guess(r.truth[i]));
    error_m += (m.pose.Position() - r.truth[i].Position()).Norm();
    i = (i + 1) % n;
  }
  state.counters["mean_error_m"] = error_m / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ScanMatchMatch)->Unit(benchmark::kMicrosecond);

// ScanMatchedMapping::AddScan over the recording: the motion filter, window, match and
// update, per (odometry, scan) pair offered.
void BM_ScanMatchedMappingAddScan(benchmark::State& state) {
  const Recording& r = PaperTour();
  size_t offered = 0;
  for (auto _ : state) {
    ScanMatchedMapping mapping({}, r.start);
    for (size_t i = 0; i < r.scans.size(); ++i) mapping.AddScan(r.odometry[i], r.scans[i]);
    offered += r.scans.size();
    benchmark::DoNotOptimize(mapping.CurrentPose());
  }
  state.counters["pairs_per_s"] =
      benchmark::Counter(static_cast<double>(offered), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScanMatchedMappingAddScan)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace semloc
