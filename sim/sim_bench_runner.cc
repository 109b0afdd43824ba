#include "sim/sim_bench_runner.h"

#include <chrono>

#include "robot/wander_controller.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "worlds/generator.h"

namespace semloc {

SimBenchResult RunSimBench(const SimBenchOptions& o) {
  GeneratorParams gp;
  gp.template_name = "hotel";
  gp.rooms = o.rooms;
  gp.similarity = 0.5;
  gp.people = o.people;
  gp.seed = o.seed;
  const World world = GenerateWorld(gp);
  SimulationParams sp;
  sp.lidar = LidarParamsFor(sp.robot);
  const auto owned = MakeWanderingSimulation(world, sp, o.seed, 0x57a27);
  Simulation& sim = *owned;

  SimBenchResult r;
  Pose2 previous = sim.TruePose();
  const auto t0 = std::chrono::steady_clock::now();
  while (sim.TimeS() + 0.5 * sim.StepS() < o.sim_seconds) {
    if (sim.Step()) {
      ++r.scans;
      const Pose2 p = sim.TruePose();
      r.distance_m += (p.Position() - previous.Position()).Norm();
      previous = p;
    }
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.sim_seconds = sim.TimeS();
  r.sim_seconds_per_wall_second = r.sim_seconds / r.wall_seconds;
  r.rooms = o.rooms;
  r.lidar_beams = sp.lidar.beams;
  r.people = o.people;
  return r;
}

}  // namespace semloc
