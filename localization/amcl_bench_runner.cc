#include "localization/amcl_bench_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "localization/amcl_beams.h"
#include "localization/amcl_filter.h"
#include "localization/amcl_parallel.h"
#include "localization/amcl_reference.h"
#include "localization/beam_model.h"
#include "localization/likelihood_field_model.h"
#include "worlds/generator.h"
#include "worlds/rasterize.h"
#include "worlds/random.h"

namespace semloc {

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class F>
double TimeSeconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

AmclParams BenchParams(int particles, int threads, int beams) {
  AmclParams p;  // nav2 defaults: likelihood_field, 0.2 alphas
  p.laser_max_beams = beams;
  p.min_particles = particles;
  p.max_particles = particles;
  p.update_min_d = 0.0;
  p.update_min_a = 0.0;
  p.num_threads = threads;
  return p;
}

}  // namespace

std::vector<Pose2> UniformPoses(const AmclMap& map, size_t n, uint64_t seed) {
  Rng rng(seed, 3);
  std::vector<Pose2> poses(n);
  for (Pose2& p : poses) p = SampleFreePose(map, rng);
  return poses;
}

AmclBenchSetup MakeAmclBenchSetup() {
  GeneratorParams gp;
  gp.template_name = "hotel";
  gp.seed = 0;
  AmclBenchSetup s;
  s.map = MakeAmclMap(RasterizeWorld(GenerateWorld(gp)), 2.0);
  const AmclMap& m = *s.map;
  // A pose well inside free space, then a scan of returns only (range_max 20 m).
  Rng rng(1, 5);
  for (;;) {
    s.scan_pose = SampleFreePose(m, rng);
    const CellIndex c = m.grid.WorldToCell(s.scan_pose.Position());
    if (m.distance_m[m.grid.Index(c.x, c.y)] >= 0.6) break;
  }
  LaserScan& scan = s.scan;
  scan.angle_min_rad = -M_PI;
  scan.angle_increment_rad = 2.0 * M_PI / 360.0;
  scan.range_min_m = 0.12;
  scan.range_max_m = 20.0;
  scan.sensor_pose = {-0.064, 0.0, 0.0};
  const Pose2 sensor = s.scan_pose.Compose(scan.sensor_pose);
  for (int i = 0; i < 360; ++i) {
    const double a = sensor.yaw_rad + scan.BeamAngle(static_cast<size_t>(i));
    const float r = CastRay(m.grid, static_cast<float>(sensor.x), static_cast<float>(sensor.y),
                            static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)),
                            static_cast<float>(scan.range_max_m));
    scan.ranges_m.push_back(r >= scan.range_max_m ? std::numeric_limits<float>::infinity() : r);
  }
  ScanBeams beams;
  SelectBeams(scan, 60, -1.0, -1.0, &beams);
  s.beams = static_cast<int>(beams.size());
  return s;
}

AmclBenchResult RunAmclBench(const AmclBenchOptions& options) {
  const AmclBenchSetup setup = MakeAmclBenchSetup();
  const std::shared_ptr<const AmclMap>& map = setup.map;
  const int threads = options.threads;
  AmclBenchResult r;
  r.threads = threads;
  r.repetitions = std::max(1, options.repetitions);
  r.reference = options.reference;
  {
    ScanBeams beams;
    SelectBeams(setup.scan, options.beams, -1.0, -1.0, &beams);
    r.beams = static_cast<int>(beams.size());
  }
  const int reps = r.repetitions;

  // Particle-beam evaluations of the likelihood field, 30,000 uniform particles.
  {
    const size_t n = 30000;
    const std::vector<Pose2> poses = UniformPoses(*map, n, 1);
    ParticleSet set;
    set.Resize(n);
    for (size_t i = 0; i < n; ++i) set.SetPose(i, poses[i]);
    const AmclParams p = BenchParams(static_cast<int>(n), threads, options.beams);
    LikelihoodFieldModel model(map, {p.laser_z_hit, p.laser_z_rand, p.laser_sigma_hit, false});
    std::unique_ptr<AmclWorkers> workers;
    if (threads > 1) workers = std::make_unique<AmclWorkers>(threads);
    std::vector<float> out(n);
    ScanBeams beams;
    SelectBeams(setup.scan, p.laser_max_beams, -1.0, -1.0, &beams);
    model.LogLikelihoods(beams, set, out, workers.get());  // builds the table once
    std::vector<double> t;
    for (int k = 0; k < reps; ++k) {
      t.push_back(TimeSeconds([&] {
        SelectBeams(setup.scan, p.laser_max_beams, -1.0, -1.0, &beams);
        model.LogLikelihoods(beams, set, out, workers.get());
      }));
    }
    r.particle_beam_evals_per_s = static_cast<double>(n) * r.beams / Median(t);

    if (options.reference) {
      ReferenceAmcl ref(map, p, 1);
      ref.SetParticles(poses);
      std::vector<double> tr;
      for (int k = 0; k < std::min(reps, 3); ++k) {
        tr.push_back(TimeSeconds([&] { ref.Reweight(setup.scan); }));
      }
      r.reference_particle_beam_evals_per_s = static_cast<double>(n) * r.beams / Median(tr);
    }
  }

  for (const int n : kAmclBenchCounts) {
    const std::vector<Pose2> poses = UniformPoses(*map, static_cast<size_t>(n), 2);
    const AmclParams p = BenchParams(n, threads, options.beams);
    Amcl amcl(map, p, 7);
    OdometryReading odom;
    amcl.SetParticles(poses);
    amcl.Update(odom, setup.scan);  // sets the odometry reference
    std::vector<double> ti, ts;
    for (int k = 0; k < reps; ++k) {
      amcl.SetParticles(poses);
      odom.pose.x += 0.3;
      ti.push_back(TimeSeconds([&] { amcl.Update(odom, setup.scan); }));
      amcl.SetParticles(poses);
      amcl.Reweight(setup.scan);
      ts.push_back(TimeSeconds([&] { amcl.Resample(); }));
    }
    r.iteration_ms[n] = 1e3 * Median(ti);
    r.resample_ms[n] = 1e3 * Median(ts);

    if (!options.reference) continue;
    ReferenceAmcl ref(map, p, 7);
    std::vector<double> ri, rs;
    const int ref_reps = n >= 30000 ? std::min(reps, 2) : std::min(reps, 3);
    Pose2 prev, now;
    for (int k = 0; k < ref_reps; ++k) {
      ref.SetParticles(poses);
      now.x = prev.x + 0.3;
      ri.push_back(TimeSeconds([&] {
        ref.Propagate(prev, now);
        ref.Reweight(setup.scan);
        ref.Resample();
      }));
      prev = now;
      ref.SetParticles(poses);
      ref.Reweight(setup.scan);
      rs.push_back(TimeSeconds([&] { ref.Resample(); }));
    }
    r.reference_iteration_ms[n] = 1e3 * Median(ri);
    r.reference_resample_ms[n] = 1e3 * Median(rs);
  }
  return r;
}

}  // namespace semloc
