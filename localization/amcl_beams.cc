#include "localization/amcl_beams.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace semloc {

void SelectBeams(const LaserScan& scan, int max_beams, double min_range_m, double max_range_m,
                 ScanBeams* out) {
  out->sensor_pose = scan.sensor_pose;
  out->range_min_m =
      min_range_m >= 0.0 ? std::max(scan.range_min_m, min_range_m) : scan.range_min_m;
  out->range_max_m =
      max_range_m >= 0.0 ? std::min(scan.range_max_m, max_range_m) : scan.range_max_m;
  out->end_x_m.clear();
  out->end_y_m.clear();
  out->dir_cos.clear();
  out->dir_sin.clear();
  out->range_m.clear();
  out->free_dir_cos.clear();
  out->free_dir_sin.clear();
  const int64_t n = static_cast<int64_t>(scan.ranges_m.size());
  if (n == 0 || max_beams < 1 || !(out->range_max_m > out->range_min_m) ||
      !std::isfinite(out->range_max_m)) {
    return;
  }
  const int64_t count = std::min<int64_t>(n, max_beams);
  const double mount_c = std::cos(scan.sensor_pose.yaw_rad);
  const double mount_s = std::sin(scan.sensor_pose.yaw_rad);
  for (int64_t k = 0; k < count; ++k) {
    const int64_t i = count == n ? k : (count == 1 ? 0 : k * (n - 1) / (count - 1));
    const double r = scan.ranges_m[static_cast<size_t>(i)];
    // NaN fails every comparison; +-inf fails one of the two.
    const bool usable = r >= out->range_min_m && r < out->range_max_m;
    const bool no_return = r >= out->range_max_m;  // +inf too; never NaN
    if (!usable && !no_return) continue;
    const double a = scan.BeamAngle(static_cast<size_t>(i));
    const double lc = std::cos(a), ls = std::sin(a);
    const double dc = mount_c * lc - mount_s * ls;  // direction in the base frame
    const double ds = mount_s * lc + mount_c * ls;
    if (no_return) {
      out->free_dir_cos.push_back(static_cast<float>(dc));
      out->free_dir_sin.push_back(static_cast<float>(ds));
      continue;
    }
    out->dir_cos.push_back(static_cast<float>(dc));
    out->dir_sin.push_back(static_cast<float>(ds));
    out->end_x_m.push_back(static_cast<float>(scan.sensor_pose.x + r * dc));
    out->end_y_m.push_back(static_cast<float>(scan.sensor_pose.y + r * ds));
    out->range_m.push_back(static_cast<float>(r));
  }
}

}  // namespace semloc
