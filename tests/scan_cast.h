// Test helper shared by the mapping and pose-graph tests: line segments and an LDS-01-like
// scan of them cast analytically.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "robot/laser_scan.h"
#include "worlds/geometry.h"
#include "worlds/random.h"

namespace semloc::testing {

struct Segment {
  Vec2 a, b;
};

// An LDS-01-like scan of the segments (360 beams, 0.12-3.5 m, Gaussian range noise of
// sigma_m, 5 mm unless given; 0: exact ranges, no draw) from `base`.
inline LaserScan CastScan(const std::vector<Segment>& segments, const Pose2& base, Rng& rng,
                          double sigma_m = 0.005) {
  LaserScan scan;
  scan.angle_increment_rad = 2.0 * M_PI / 360.0;
  scan.range_min_m = 0.12;
  scan.range_max_m = 3.5;
  scan.sensor_pose = {-0.064, 0.0, 0.0};
  const Pose2 laser = base.Compose(scan.sensor_pose);
  for (int i = 0; i < 360; ++i) {
    const double a = laser.yaw_rad + scan.BeamAngle(static_cast<size_t>(i));
    const Vec2 dir{std::cos(a), std::sin(a)};
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& seg : segments) {
      // laser + t dir = seg.a + u (seg.b - seg.a), t > 0, u in [0, 1].
      const Vec2 e = seg.b - seg.a, w = seg.a - laser.Position();
      const double den = dir.Cross(e);
      if (std::abs(den) < 1e-12) continue;
      const double t = w.Cross(e) / den, u = w.Cross(dir) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    const double r = sigma_m > 0.0 ? best + rng.Normal(0.0, sigma_m) : best;
    scan.ranges_m.push_back(r < scan.range_max_m ? static_cast<float>(r)
                                                 : std::numeric_limits<float>::infinity());
  }
  return scan;
}

}  // namespace semloc::testing
