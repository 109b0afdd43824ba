// KLD-sampling: the normal quantile, the sample-size bound, the histogram bins, and the
// particle count shrinking once a tracking filter has converged.
#include <gtest/gtest.h>

#include <cmath>

#include "localization/amcl_filter.h"
#include "localization/kld_sampling.h"
#include "localization/particle_bins.h"
#include "tests/amcl_test_support.h"

namespace semloc {
namespace {

TEST(AmclKld, InverseNormalCdfMatchesKnownQuantiles) {
  EXPECT_NEAR(InverseNormalCdf(0.99), 2.326347874040841, 1e-12);
  EXPECT_NEAR(InverseNormalCdf(0.95), 1.644853626951472, 1e-12);
  EXPECT_NEAR(InverseNormalCdf(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(InverseNormalCdf(0.8413447460685429), 1.0, 1e-10);
  EXPECT_EQ(InverseNormalCdf(0.5), 0.0);
  EXPECT_NEAR(InverseNormalCdf(0.01), -2.326347874040841, 1e-12);
  EXPECT_NEAR(InverseNormalCdf(1e-10), -6.361340902404056, 1e-9);
  EXPECT_NEAR(InverseNormalCdf(1.0 - 1e-12), 7.034483825301131, 1e-4);  // 1 - p rounded
  // Round trip through the CDF over the whole range.
  for (double p = 0.001; p < 1.0; p += 0.0123) {
    const double x = InverseNormalCdf(p);
    EXPECT_NEAR(0.5 * std::erfc(-x / std::sqrt(2.0)), p, 1e-13) << p;
  }
}

TEST(AmclKld, SampleLimitFollowsTheWilsonHilfertyBound) {
  KldParams k;
  k.epsilon = 0.05;
  k.z = InverseNormalCdf(0.99);
  k.min_particles = 1;
  k.max_particles = 1'000'000;
  // Table 8.4 for k = 100 bins: 99 / 0.1 * (1 - 2/891 + sqrt(2/891) z)^3.
  const double b = 2.0 / 891.0;
  const double expected = std::ceil(990.0 * std::pow(1.0 - b + std::sqrt(b) * k.z, 3));
  EXPECT_EQ(KldSampleLimit(100, k), static_cast<int>(expected));
  EXPECT_EQ(KldSampleLimit(100, k), 1347);
  // ROS amcl's reading of kld_z = 0.99 as z itself gives 1129: the proper quantile keeps
  // the stated confidence.
  KldParams ros = k;
  ros.z = 0.99;
  EXPECT_EQ(KldSampleLimit(100, ros), 1129);
  // Monotone in k; bounded; one bin gives the minimum (table 8.4 has no bound for k = 1).
  for (int bins = 2; bins < 5000; bins += 37) {
    EXPECT_LE(KldSampleLimit(bins, k), KldSampleLimit(bins + 1, k));
  }
  k.min_particles = 500;
  k.max_particles = 2000;
  EXPECT_EQ(KldSampleLimit(0, k), 500);
  EXPECT_EQ(KldSampleLimit(1, k), 500);
  EXPECT_EQ(KldSampleLimit(30, k), 500);
  EXPECT_EQ(KldSampleLimit(100000, k), 2000);
}

TEST(AmclKld, BinsAreHalfMetreByTenDegreesAndWrapInYaw) {
  EXPECT_EQ(PoseBin(0.1f, 0.1f, 0.0f), PoseBin(0.49f, 0.01f, 0.1f));
  EXPECT_NE(PoseBin(0.1f, 0.1f, 0.0f), PoseBin(0.51f, 0.1f, 0.0f));
  EXPECT_NE(PoseBin(-0.1f, 0.1f, 0.0f), PoseBin(0.1f, 0.1f, 0.0f));
  const BinIndex a = UnpackBin(PoseBin(-0.26f, 3.2f, -3.14159f));
  EXPECT_EQ(a.ix, -1);
  EXPECT_EQ(a.iy, 6);
  EXPECT_EQ(a.iyaw, 0);
  EXPECT_EQ(UnpackBin(PoseBin(0, 0, 3.14159f)).iyaw, kYawBins - 1);
  const BinIndex far = UnpackBin(PackBin(-400000, 300000, 35));
  EXPECT_EQ(far.ix, -400000);
  EXPECT_EQ(far.iy, 300000);
  EXPECT_EQ(far.iyaw, 35);

  BinTable t;
  t.Reset(4);
  bool inserted = false;
  const int32_t id0 = t.Insert(PackBin(1, 2, 3), &inserted);
  EXPECT_TRUE(inserted);
  EXPECT_EQ(t.Insert(PackBin(1, 2, 3), &inserted), id0);
  EXPECT_FALSE(inserted);
  // Many more bins than announced still work (the table grows).
  for (int i = 0; i < 5000; ++i) t.Insert(PackBin(i, -i, i % 36), &inserted);
  EXPECT_EQ(t.Find(PackBin(4999, -4999, 4999 % 36)), static_cast<int32_t>(t.size()) - 1);
  EXPECT_EQ(t.Find(PackBin(7, 7, 7)), -1);
  t.Reset(4);  // O(1) clear
  EXPECT_EQ(t.size(), 0u);
  EXPECT_EQ(t.Find(PackBin(1, 2, 3)), -1);
}

TEST(AmclKld, BinSetCountsDistinctBins) {
  BinSet set;
  set.Reset();
  EXPECT_TRUE(set.Insert(PackBin(0, 0, 0)));
  EXPECT_FALSE(set.Insert(PackBin(0, 0, 0)));
  EXPECT_TRUE(set.Insert(PackBin(0, 0, 35)));  // same column, other yaw
  EXPECT_TRUE(set.Insert(PackBin(-1, 0, 0)));
  EXPECT_EQ(set.size(), 3u);
  // Growth keeps what is in the set.
  for (int i = 0; i < 3000; ++i) set.Insert(PackBin(i % 97, i / 97, i % 36));
  const size_t n = set.size();
  EXPECT_FALSE(set.Insert(PackBin(0, 0, 35)));
  EXPECT_FALSE(set.Insert(PackBin(5, 3, (3 * 97 + 5) % 36)));
  EXPECT_EQ(set.size(), n);
  set.Reset();
  EXPECT_EQ(set.size(), 0u);
  EXPECT_TRUE(set.Insert(PackBin(0, 0, 0)));
}

TEST(AmclKld, ParticleCountShrinksAfterConvergence) {
  using namespace amcl_testing;
  const TestWorld w = MakeTestWorld("office", 4, 0.0, 2);
  Rng pick(3);
  const Pose2 start = RandomClearPose(*w.map, pick);
  AmclParams p;
  p.min_particles = 200;
  p.max_particles = 5000;
  Amcl amcl(w.map, p, 8);
  // A wide initial cloud: 1 m and 0.5 rad around the start, 5000 particles.
  amcl.InitializeGaussian(start, 1.0, 0.5);
  EXPECT_EQ(amcl.particle_count(), 5000u);
  WanderingRobot robot(w.map, start, 4);
  const TrialLog log = RunTrial(amcl, robot, w, 60, 5);
  ASSERT_EQ(log.particle_count.size(), 60u);
  EXPECT_LT(log.error_m.back(), 0.2);
  // The converged cloud occupies a few dozen bins (nav2's 0.2 alphas keep it ~0.2 m and
  // ~0.2 rad wide): KLD keeps about a thousand particles of the 5000.
  EXPECT_LT(log.particle_count.back(), 1500);
  EXPECT_GT(log.particle_count.front(), log.particle_count.back());
}

}  // namespace
}  // namespace semloc
