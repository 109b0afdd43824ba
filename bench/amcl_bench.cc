// The localizer's speed (issue: >= 500 million particle-beam evaluations per second with 60
// beams, a filter iteration at 30,000 particles under 10 ms, resampling at 30,000 under
// 1 ms, on one core), beside the plain reference implementation measured the same way.
// The setup is RunAmclBench's (localization/amcl_bench_runner.h): a generated 20-room hotel,
// a 60-beam scan, particles uniform over the free space.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "localization/amcl_beams.h"
#include "localization/amcl_bench_runner.h"
#include "localization/amcl_filter.h"
#include "localization/amcl_reference.h"
#include "localization/free_space_evidence.h"
#include "localization/likelihood_field_model.h"

namespace semloc {
namespace {

const AmclBenchSetup& Setup() {
  static const AmclBenchSetup s = MakeAmclBenchSetup();
  return s;
}

// n particles uniform over the map's free space (seed 1).
ParticleSet UniformSet(const AmclMap& map, size_t n) {
  const std::vector<Pose2> poses = UniformPoses(map, n, 1);
  ParticleSet set;
  set.Resize(n);
  for (size_t i = 0; i < n; ++i) set.SetPose(i, poses[i]);
  return set;
}

AmclParams FixedCount(int n) {
  AmclParams p;
  p.min_particles = p.max_particles = n;
  p.update_min_d = p.update_min_a = 0.0;
  return p;
}

// --- Particle-beam evaluations of the likelihood field ----------------------------------

void BM_LikelihoodField(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const size_t n = static_cast<size_t>(state.range(0));
  const ParticleSet set = UniformSet(*s.map, n);
  LikelihoodFieldModel model(s.map, {});
  ScanBeams beams;
  std::vector<float> out(n);
  for (auto _ : state) {
    SelectBeams(s.scan, 60, -1.0, -1.0, &beams);
    model.LogLikelihoods(beams, set, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["particle_beam_evals_per_s"] = benchmark::Counter(
      static_cast<double>(n) * s.beams, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LikelihoodField)->Arg(30000)->Unit(benchmark::kMillisecond);

void BM_LikelihoodFieldReference(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const size_t n = static_cast<size_t>(state.range(0));
  ReferenceAmcl ref(s.map, FixedCount(static_cast<int>(n)), 1);
  ref.SetParticles(UniformPoses(*s.map, n, 1));
  for (auto _ : state) ref.Reweight(s.scan);
  state.counters["particle_beam_evals_per_s"] = benchmark::Counter(
      static_cast<double>(n) * s.beams, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LikelihoodFieldReference)->Arg(30000)->Unit(benchmark::kMillisecond);

// semantic+'s free-space term (switch i, free_space_evidence.h) at its default 12 beams, with
// the likelihood field's 60 beams above as the scale: what it adds to a sensor update.
void BM_FreeSpaceTerm(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const size_t n = static_cast<size_t>(state.range(0));
  const ParticleSet set = UniformSet(*s.map, n);
  ScanBeams beams;
  SelectBeams(s.scan, 60, -1.0, -1.0, &beams);
  std::vector<float> out(n);
  for (auto _ : state) {
    AddFreeSpaceLogLikelihoods(s.map->grid, beams, set, 12, 0.2, 0.05, 0.1, 1.0, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FreeSpaceTerm)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

// --- One filter iteration: motion + sensor + resample + clusters -------------------------

void BM_Iteration(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const int n = static_cast<int>(state.range(0));
  const std::vector<Pose2> poses = UniformPoses(*s.map, static_cast<size_t>(n), 2);
  Amcl amcl(s.map, FixedCount(n), 7);
  OdometryReading odom;
  amcl.SetParticles(poses);
  amcl.Update(odom, s.scan);
  for (auto _ : state) {
    state.PauseTiming();
    amcl.SetParticles(poses);  // every iteration from the same uniform belief
    odom.pose.x += 0.3;
    state.ResumeTiming();
    amcl.Update(odom, s.scan);
  }
}
BENCHMARK(BM_Iteration)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

void BM_IterationReference(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const int n = static_cast<int>(state.range(0));
  const std::vector<Pose2> poses = UniformPoses(*s.map, static_cast<size_t>(n), 2);
  ReferenceAmcl ref(s.map, FixedCount(n), 7);
  Pose2 prev, now;
  for (auto _ : state) {
    state.PauseTiming();
    ref.SetParticles(poses);
    now.x = prev.x + 0.3;
    state.ResumeTiming();
    ref.Propagate(prev, now);
    ref.Reweight(s.scan);
    ref.Resample();
    prev = now;
  }
}
BENCHMARK(BM_IterationReference)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

// --- Resampling (KLD-sampling, systematic) -----------------------------------------------

void BM_Resample(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const int n = static_cast<int>(state.range(0));
  const std::vector<Pose2> poses = UniformPoses(*s.map, static_cast<size_t>(n), 2);
  Amcl amcl(s.map, FixedCount(n), 7);
  for (auto _ : state) {
    state.PauseTiming();
    amcl.SetParticles(poses);
    amcl.Reweight(s.scan);
    state.ResumeTiming();
    amcl.Resample();
  }
}
BENCHMARK(BM_Resample)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

void BM_ResampleReference(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const int n = static_cast<int>(state.range(0));
  const std::vector<Pose2> poses = UniformPoses(*s.map, static_cast<size_t>(n), 2);
  ReferenceAmcl ref(s.map, FixedCount(n), 7);
  for (auto _ : state) {
    state.PauseTiming();
    ref.SetParticles(poses);
    ref.Reweight(s.scan);
    state.ResumeTiming();
    ref.Resample();
  }
}
BENCHMARK(BM_ResampleReference)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

// --- The same with two threads (results are identical; only the time changes) -----------

void BM_IterationTwoThreads(benchmark::State& state) {
  const AmclBenchSetup& s = Setup();
  const int n = static_cast<int>(state.range(0));
  const std::vector<Pose2> poses = UniformPoses(*s.map, static_cast<size_t>(n), 2);
  AmclParams p = FixedCount(n);
  p.num_threads = 2;
  Amcl amcl(s.map, p, 7);
  OdometryReading odom;
  amcl.SetParticles(poses);
  amcl.Update(odom, s.scan);
  for (auto _ : state) {
    state.PauseTiming();
    amcl.SetParticles(poses);
    odom.pose.x += 0.3;
    state.ResumeTiming();
    amcl.Update(odom, s.scan);
  }
}
BENCHMARK(BM_IterationTwoThreads)->Arg(30000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace semloc
