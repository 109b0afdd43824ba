// The measurement step: beam selection, invalid readings, the distance field, the
// likelihood field in both weightings (fast loop, plain loop and the reference), ray casting
// and the beam model.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "localization/amcl_beams.h"
#include "localization/amcl_filter.h"
#include "localization/amcl_reference.h"
#include "localization/beam_model.h"
#include "localization/likelihood_field_model.h"
#include "tests/amcl_test_support.h"

namespace semloc {
namespace {

using amcl_testing::MakeTestWorld;
using amcl_testing::RandomClearPose;
using amcl_testing::ScanSpec;
using amcl_testing::SimulateScan;
using amcl_testing::TestWorld;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A 4 m x 3 m room of free cells inside a one-cell wall, origin at (-1, -1).
OccupancyGrid Room() {
  OccupancyGrid g(82, 62, 0.05, {-1.05, -1.05, 0}, kCellFree);
  for (int x = 0; x < g.width; ++x) g.At(x, 0) = g.At(x, g.height - 1) = kCellOccupied;
  for (int y = 0; y < g.height; ++y) g.At(0, y) = g.At(g.width - 1, y) = kCellOccupied;
  return g;
}

const TestWorld& Office() {
  static const TestWorld w = MakeTestWorld("office", 4, 0.0, 3);
  return w;
}

ParticleSet SetOf(const std::vector<Pose2>& poses) {
  ParticleSet s;
  s.Resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) s.SetPose(i, poses[i]);
  s.SetUniformWeights();
  return s;
}

// Poses on a grid of offsets around p (x, y by 0.1 m; yaw by 0.1 rad), p itself first.
std::vector<Pose2> AroundPose(const Pose2& p) {
  std::vector<Pose2> poses{p};
  for (int dx = -2; dx <= 2; ++dx) {
    for (int dy = -2; dy <= 2; ++dy) {
      for (int da = -2; da <= 2; ++da) {
        if (dx || dy || da) poses.push_back({p.x + 0.1 * dx, p.y + 0.1 * dy, p.yaw_rad + 0.1 * da});
      }
    }
  }
  return poses;
}

TEST(AmclSensor, SelectBeamsSpacesEvenlyAndDropsInvalidReadings) {
  LaserScan scan;
  scan.angle_min_rad = -1.0;
  scan.angle_increment_rad = 0.01;
  scan.range_min_m = 0.1;
  scan.range_max_m = 5.0;
  scan.sensor_pose = {0.2, 0.0, M_PI / 2};
  scan.ranges_m.assign(181, 1.0f);
  ScanBeams b;
  SelectBeams(scan, 10, -1, -1, &b);
  ASSERT_EQ(b.size(), 10u);
  // First and last beams of the scan, evenly spaced between: floor(k * 180 / 9) = 20 k.
  for (size_t k = 0; k < 10; ++k) {
    const double a = M_PI / 2 + (-1.0 + 0.01 * 20.0 * k);  // mount yaw + beam angle
    EXPECT_NEAR(b.dir_cos[k], std::cos(a), 1e-6);
    EXPECT_NEAR(b.dir_sin[k], std::sin(a), 1e-6);
    EXPECT_NEAR(b.end_x_m[k], 0.2 + std::cos(a), 1e-6);
    EXPECT_NEAR(b.end_y_m[k], std::sin(a), 1e-6);
  }
  // NaN, +-inf, too short, at or beyond the maximum: dropped.
  scan.ranges_m[0] = kNaN;
  scan.ranges_m[20] = kInf;
  scan.ranges_m[40] = -kInf;
  scan.ranges_m[60] = 0.05f;
  scan.ranges_m[80] = 5.0f;
  scan.ranges_m[100] = 7.0f;
  SelectBeams(scan, 10, -1, -1, &b);
  EXPECT_EQ(b.size(), 4u);
  // Of those, the readings without a return (+inf, 5.0 and 7.0: at or beyond the maximum)
  // keep their directions as free rays; NaN, -inf and too short say nothing.
  ASSERT_EQ(b.free_dir_cos.size(), 3u);
  const double selected[3] = {1.0, 4.0, 5.0};  // scan beams 20, 80 and 100
  for (size_t j = 0; j < 3; ++j) {
    const double a = M_PI / 2 + (-1.0 + 0.01 * 20.0 * selected[j]);
    EXPECT_NEAR(b.free_dir_cos[j], std::cos(a), 1e-6);
    EXPECT_NEAR(b.free_dir_sin[j], std::sin(a), 1e-6);
  }
  // laser_max_range narrows the scan's limit: every 1 m reading is now beyond it.
  SelectBeams(scan, 10, -1, 0.5, &b);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.range_max_m, 0.5);
  EXPECT_EQ(b.free_dir_cos.size(), 10u - 3u);
  // All beams when the scan has fewer than max_beams.
  SelectBeams(scan, 1000, -1, -1, &b);
  EXPECT_EQ(b.size(), 181u - 6u);
}

TEST(AmclSensor, DistanceFieldIsEuclideanToTheNearestOccupiedCellAndCapped) {
  OccupancyGrid g(100, 60, 0.05, {0, 0, 0}, kCellUnknown);
  g.At(30, 20) = kCellOccupied;
  const auto map = MakeAmclMap(g, 1.0);
  EXPECT_FLOAT_EQ(map->distance_m[g.Index(30, 20)], 0.0f);
  EXPECT_NEAR(map->distance_m[g.Index(33, 24)], 0.25, 1e-5);  // 3-4-5 cells
  EXPECT_NEAR(map->distance_m[g.Index(30, 35)], 0.75, 1e-5);
  EXPECT_FLOAT_EQ(map->distance_m[g.Index(99, 59)], 1.0f);  // capped
  EXPECT_TRUE(map->free_cells.empty());                     // unknown cells are not free
}

TEST(AmclSensor, LikelihoodFieldPeaksAtTheTruePoseInBothWeightings) {
  const TestWorld& w = Office();
  Rng rng(21);
  for (const bool product : {false, true}) {
    LikelihoodFieldModel model(w.map, {0.5, 0.5, 0.2, product});
    for (int trial = 0; trial < 5; ++trial) {
      const Pose2 truth = RandomClearPose(*w.map, rng);
      const LaserScan scan = SimulateScan(w.grid, truth, ScanSpec{}, rng);
      ScanBeams beams;
      SelectBeams(scan, 60, -1, -1, &beams);
      ASSERT_GT(beams.size(), 20u);
      const std::vector<Pose2> poses = AroundPose(truth);
      const ParticleSet set = SetOf(poses);
      std::vector<float> ll(poses.size());
      model.LogLikelihoods(beams, set, ll);
      for (size_t i = 1; i < poses.size(); ++i) {
        // 0.2 m or 0.2 rad away fits clearly worse than the truth.
        const bool far = std::abs(poses[i].x - truth.x) > 0.15 ||
                         std::abs(poses[i].y - truth.y) > 0.15 ||
                         std::abs(poses[i].yaw_rad - truth.yaw_rad) > 0.15;
        if (far) {
          EXPECT_LT(ll[i], ll[0]) << "product " << product << " pose " << i;
        }
        ASSERT_TRUE(std::isfinite(ll[i]));
      }
    }
  }
}

TEST(AmclSensor, FastLikelihoodFieldMatchesThePlainLoopAndTheReference) {
  const TestWorld& w = Office();
  Rng rng(5);
  const Pose2 truth = RandomClearPose(*w.map, rng);
  LaserScan scan = SimulateScan(w.grid, truth, ScanSpec{}, rng);
  // 60 beams and max_beams 60: both implementations use every beam.
  LaserScan short_scan = scan;
  short_scan.ranges_m.resize(60);
  short_scan.angle_increment_rad = 2.0 * M_PI / 60.0;
  for (size_t i = 0; i < 60; ++i) short_scan.ranges_m[i] = scan.ranges_m[i * 6];
  std::vector<Pose2> poses;
  for (int i = 0; i < 1000; ++i) poses.push_back(SampleFreePose(*w.map, rng));
  for (int i = 0; i < 20; ++i) poses.push_back({-3.0 - i, 50.0, 0.1 * i});  // off the map
  const ParticleSet set = SetOf(poses);
  ScanBeams beams;
  SelectBeams(short_scan, 60, -1, -1, &beams);

  LikelihoodFieldModel fast(w.map, {0.5, 0.5, 0.2, false});
  std::vector<float> a(poses.size()), b(poses.size());
  fast.LogLikelihoods(beams, set, a);
  fast.UsePlainLoop(true);
  fast.LogLikelihoods(beams, set, b);
  EXPECT_EQ(a, b) << "AVX2 loop available: " << LikelihoodFieldModel::VectorLoopAvailable();

  AmclParams p;
  ReferenceAmcl ref(w.map, p, 1);
  ref.SetParticles(poses);
  ref.Reweight(short_scan);
  // The reference normalizes its weights; compare log-likelihood differences to particle 0.
  // Float end points and double trigonometry put an end point on the other side of a cell
  // boundary now and then; otherwise the two agree to float precision.
  const auto& rp = ref.particles();
  int differ = 0;
  for (size_t i = 1; i < poses.size(); ++i) {
    const double ref_diff = std::log(rp[i].weight) - std::log(rp[0].weight);
    const double d = std::abs((a[i] - a[0]) - ref_diff);
    EXPECT_LT(d, 0.1) << i;
    differ += d > 1e-3;
  }
  EXPECT_LT(differ, static_cast<int>(poses.size() / 20));
}

TEST(AmclSensor, InvalidBeamsAreIgnoredNeverPropagated) {
  const TestWorld& w = Office();
  Rng rng(8);
  const Pose2 truth = RandomClearPose(*w.map, rng);
  // Angles exact in binary, so that beam i of the clean scan and beam 2i of the dirty one
  // point exactly the same way.
  ScanSpec spec;
  spec.beams = 96;
  spec.angle_min_rad = -3.0;
  spec.angle_increment_rad = 0.0625;
  const LaserScan clean = SimulateScan(w.grid, truth, spec, rng);
  // The same returns with an invalid reading between every two: NaN, +inf, -inf, below
  // range_min, at range_max, beyond it, in turn.
  LaserScan dirty = clean;
  dirty.angle_increment_rad = clean.angle_increment_rad / 2.0;
  dirty.ranges_m.clear();
  const float junk[] = {kNaN, kInf, -kInf, 0.01f, static_cast<float>(clean.range_max_m), 99.0f};
  for (size_t i = 0; i < clean.ranges_m.size(); ++i) {
    dirty.ranges_m.push_back(clean.ranges_m[i]);
    dirty.ranges_m.push_back(junk[i % 6]);
  }
  for (const LaserModelType type : {LaserModelType::kLikelihoodField,
                                    LaserModelType::kLikelihoodFieldProb, LaserModelType::kBeam}) {
    AmclParams p;
    p.laser_model_type = type;
    p.laser_max_beams = 1000;  // no subsampling: the same valid beams in both scans
    p.min_particles = 100;
    p.max_particles = 300;
    Amcl a(w.map, p, 3), b(w.map, p, 3);
    a.Reweight(clean);
    b.Reweight(dirty);
    EXPECT_EQ(a.particles(), b.particles()) << LaserModelTypeName(type);
    for (const float wt : b.particles().weight) ASSERT_TRUE(std::isfinite(wt));

    // A scan without one usable beam leaves everything as it was.
    LaserScan none = dirty;
    for (size_t i = 0; i < none.ranges_m.size(); ++i) none.ranges_m[i] = junk[i % 6];
    const ParticleSet before = b.particles();
    b.Reweight(none);
    EXPECT_EQ(b.particles(), before) << LaserModelTypeName(type);
    EXPECT_EQ(b.injection_probability(), 0.0);
  }
}

TEST(AmclSensor, CastRayFindsTheWallsOfABox) {
  const OccupancyGrid g = Room();
  // From (1, 1): the inner faces of the walls are at x = -1 and 3, y = -1 and 2.
  EXPECT_NEAR(CastRay(g, 1.0f, 1.0f, 1.0f, 0.0f, 10.0f), 2.0, 1e-4);
  EXPECT_NEAR(CastRay(g, 1.0f, 1.0f, -1.0f, 0.0f, 10.0f), 2.0, 1e-4);
  EXPECT_NEAR(CastRay(g, 1.0f, 1.0f, 0.0f, 1.0f, 10.0f), 1.0, 1e-4);
  EXPECT_NEAR(CastRay(g, 1.0f, 1.0f, 0.0f, -1.0f, 10.0f), 2.0, 1e-4);
  const float d = static_cast<float>(std::sqrt(0.5));
  EXPECT_NEAR(CastRay(g, 1.0f, 1.0f, d, d, 10.0f), std::sqrt(2.0), 1e-3);
  EXPECT_FLOAT_EQ(CastRay(g, 1.0f, 1.0f, 1.0f, 0.0f, 1.5f), 1.5f);     // nothing within range
  EXPECT_FLOAT_EQ(CastRay(g, -1.02f, 1.0f, 1.0f, 0.0f, 10.0f), 0.0f);  // starts in a wall
}

TEST(AmclSensor, BeamModelPeaksAtTheTruePose) {
  const TestWorld& w = Office();
  Rng rng(13);
  BeamModel model(w.map, {});
  for (int trial = 0; trial < 3; ++trial) {
    const Pose2 truth = RandomClearPose(*w.map, rng);
    const LaserScan scan = SimulateScan(w.grid, truth, ScanSpec{}, rng);
    ScanBeams beams;
    SelectBeams(scan, 60, -1, -1, &beams);
    const std::vector<Pose2> poses = AroundPose(truth);
    std::vector<float> ll(poses.size());
    model.LogLikelihoods(beams, SetOf(poses), ll);
    for (size_t i = 1; i < poses.size(); ++i) {
      const bool far = std::abs(poses[i].x - truth.x) > 0.15 ||
                       std::abs(poses[i].y - truth.y) > 0.15 ||
                       std::abs(poses[i].yaw_rad - truth.yaw_rad) > 0.15;
      if (far) {
        EXPECT_LT(ll[i], ll[0]) << i;
      }
    }
  }
  // The mixture: a hit where expected beats a reading far short or long of it.
  EXPECT_GT(model.BeamProbability(2.0, 2.0, 3.5), model.BeamProbability(1.0, 2.0, 3.5));
  EXPECT_GT(model.BeamProbability(1.0, 2.0, 3.5), model.BeamProbability(3.0, 2.0, 3.5));
}

}  // namespace
}  // namespace semloc
