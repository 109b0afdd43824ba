// The simulator's hot paths in the 200-room hotel: one 360-beam LDS-01 scan, one 100 Hz
// physics step with the robot and 20 walking people, and building the physics world.
// Run: semloc_bench --benchmark_filter='Lidar|ScanFan|Physics'.
//
// Issue 3 asks for 1000x real time with the lidar at 5 Hz and physics at 100 Hz: 1 ms of CPU
// per simulated second for 5 scans, 100 steps and the controller. The scan benchmarks compare
// the whole-scan cast (ScanFan, what Lidar2D uses) with its reference, one
// PhysicsWorld::CastScanRay per beam, from the same poses.
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <vector>

#include "bench/hotel_fixtures.h"
#include "robot/laser_scan.h"
#include "robot/robot_description.h"
#include "sim/lidar.h"
#include "sim/physics_world.h"
#include "sim/scan_fan.h"
#include "sim/scenario.h"
#include "worlds/generator.h"
#include "worlds/random.h"
#include "worlds/world.h"

namespace semloc {
namespace {

const World& Hotel200() { return BenchHotel(200, 20); }

// 64 free poses all over the hotel (rooms and corridors), where a wandering robot would scan.
std::vector<Pose2> FreePoses(const World& w, const PhysicsWorld& physics) {
  Rng rng(17);
  std::vector<Pose2> poses;
  for (int i = 0; i < 64; ++i) poses.push_back(DrawFreePose(w, physics, rng));
  return poses;
}

void BM_LidarScan360Hotel200(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  physics.ResetRobot(CorridorPose(w, physics));
  const Lidar2D lidar(LidarParamsFor(robot));
  Rng rng(7);
  LaserScan scan;
  lidar.Scan(physics, 0.0, rng, &scan);  // sizes the buffers once
  for (auto _ : state) {
    lidar.Scan(physics, 0.0, rng, &scan);
    benchmark::DoNotOptimize(scan.ranges_m.data());
  }
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
  state.counters["beams_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * scan.ranges_m.size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LidarScan360Hotel200);

void BM_LidarTrueScan360Hotel200(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  physics.ResetRobot(CorridorPose(w, physics));
  const Lidar2D lidar(LidarParamsFor(robot));
  LaserScan scan;
  lidar.TrueScan(physics, 0.0, &scan);
  for (auto _ : state) {
    lidar.TrueScan(physics, 0.0, &scan);
    benchmark::DoNotOptimize(scan.ranges_m.data());
  }
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LidarTrueScan360Hotel200);

// The whole-scan cast alone from 64 free poses, with what it did per scan: candidates
// gathered, bucket entries, and shape ray casts (per beam, about one: the nearest candidate of
// a bucket is nearly always the hit).
void BM_ScanFanFreePosesHotel200(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  const PhysicsWorld physics(w, robot);
  const std::vector<Pose2> poses = FreePoses(w, physics);
  const LidarParams lp = LidarParamsFor(robot);
  ScanFan fan(lp.beams, lp.angle_min_rad, lp.fov_rad / lp.beams, lp.range_max_m);
  for (const Pose2& p : poses) fan.Cast(physics, p.Compose(lp.mount));  // sizes the buffers
  size_t k = 0;
  double candidates = 0, entries = 0, casts = 0;
  for (auto _ : state) {
    fan.Cast(physics, poses[k].Compose(lp.mount));
    k = (k + 1) % poses.size();
    candidates += static_cast<double>(fan.LastCandidateCount());
    entries += static_cast<double>(fan.LastEntryCount());
    casts += static_cast<double>(fan.LastRayCastCount());
    benchmark::DoNotOptimize(fan.hits().data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["candidates"] = candidates / n;
  state.counters["entries"] = entries / n;
  state.counters["casts_per_beam"] = casts / n / static_cast<double>(fan.size());
}
BENCHMARK(BM_ScanFanFreePosesHotel200);

// The reference from the same poses: one b2World::RayCast through the broadphase tree per beam.
void BM_ScanRaysFreePosesHotel200(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  const PhysicsWorld physics(w, robot);
  const std::vector<Pose2> poses = FreePoses(w, physics);
  const LidarParams lp = LidarParamsFor(robot);
  const ScanFan fan(lp.beams, lp.angle_min_rad, lp.fov_rad / lp.beams, lp.range_max_m);
  size_t k = 0;
  for (auto _ : state) {
    const Pose2 sensor = poses[k].Compose(lp.mount);
    k = (k + 1) % poses.size();
    const double c = std::cos(sensor.yaw_rad), s = std::sin(sensor.yaw_rad);
    for (size_t i = 0; i < fan.size(); ++i) {
      benchmark::DoNotOptimize(
          physics.CastScanRay(sensor.Position(), fan.WorldDirection(i, c, s), lp.range_max_m));
    }
  }
}
BENCHMARK(BM_ScanRaysFreePosesHotel200);

void BM_PhysicsStepHotel200People20(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  PhysicsWorld physics(w, robot);
  physics.ResetRobot(CorridorPose(w, physics));
  // A slow arc: the robot meets the corridor wall and keeps pushing, as a stuck robot would.
  physics.SetRobotVelocity(0.2, 0.3);
  for (auto _ : state) physics.Step(kPhysicsStepS);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
  state.counters["people"] = static_cast<double>(physics.PeopleCount());
}
BENCHMARK(BM_PhysicsStepHotel200People20);

void BM_PhysicsWorldBuildHotel200(benchmark::State& state) {
  const World& w = Hotel200();
  const RobotDescription robot;
  for (auto _ : state) {
    PhysicsWorld physics(w, robot);
    benchmark::DoNotOptimize(&physics);
  }
}
BENCHMARK(BM_PhysicsWorldBuildHotel200)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace semloc
