#include "localization/free_space_evidence.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "localization/beam_model.h"

namespace semloc {

namespace {

// One beam to check: its direction in the base frame, the same turned by -spread and
// +spread, and the length its ray must be free.
struct CheckedBeam {
  float c, s;        // direction
  float c_lo, s_lo;  // turned by -spread
  float c_hi, s_hi;  // turned by +spread
  float length_m;
  float angle_rad;  // atan2(s, c), the order of evenly spaced picks
};

// The beams of a scan with a positive length left to check, in the order of ScanBeams:
// the returned beams up to their range less the margin, then the free rays up to range_max
// less the margin.
std::vector<CheckedBeam> BeamsToCheck(const ScanBeams& beams, double margin_m, double spread_rad) {
  std::vector<CheckedBeam> out;
  const float cs = static_cast<float>(std::cos(spread_rad));
  const float ss = static_cast<float>(std::sin(spread_rad));
  const auto add = [&](float c, float s, double length_m) {
    if (!(length_m > 0.0)) return;
    out.push_back({c, s, c * cs + s * ss, s * cs - c * ss, c * cs - s * ss, s * cs + c * ss,
                   static_cast<float>(length_m), std::atan2(s, c)});
  };
  for (size_t k = 0; k < beams.size(); ++k) {
    add(beams.dir_cos[k], beams.dir_sin[k], beams.range_m[k] - margin_m);
  }
  for (size_t k = 0; k < beams.free_dir_cos.size(); ++k) {
    add(beams.free_dir_cos[k], beams.free_dir_sin[k], beams.range_max_m - margin_m);
  }
  return out;
}

// Whether a beam from a sensor pose goes through a wall: its ray, and its rays turned by
// +-spread, all meet an occupied cell within the beam's length.
class WallTest {
 public:
  explicit WallTest(const OccupancyGrid& grid)
      : grid_(grid), nudge_m_(static_cast<float>(0.01 * grid.resolution_m)) {}

  // The sensor at (x, y) with heading (cos_yaw, sin_yaw) in the world. The turned rays start
  // lateral_m to the beam's right (-spread) and left (+spread) of the sensor.
  bool Through(float x, float y, float cos_yaw, float sin_yaw, const CheckedBeam& b,
               float lateral_m) const {
    const float wc = cos_yaw * b.c - sin_yaw * b.s, ws = sin_yaw * b.c + cos_yaw * b.s;
    const float ox = -ws * lateral_m, oy = wc * lateral_m;  // the beam's left, lateral_m long
    const auto world_blocked = [&](float sx, float sy, float c, float s) {
      return Blocked(sx, sy, cos_yaw * c - sin_yaw * s, sin_yaw * c + cos_yaw * s, b.length_m);
    };
    return Blocked(x, y, wc, ws, b.length_m) && world_blocked(x - ox, y - oy, b.c_lo, b.s_lo) &&
           world_blocked(x + ox, y + oy, b.c_hi, b.s_hi);
  }

  // The same from the beam's world angle, each ray's direction by its own sine and cosine:
  // the twin guard's form (session 22), kept to the bit so that its evidence, and every
  // trial measured with it, stays as it was.
  bool ThroughAtAngle(float x, float y, double angle_rad, double spread_rad,
                      const CheckedBeam& b) const {
    const auto at = [&](double a) {
      return Blocked(x, y, static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)),
                     b.length_m);
    };
    return at(angle_rad) && at(angle_rad - spread_rad) && at(angle_rad + spread_rad);
  }

 private:
  // Whether the ray along the unit world direction (dx, dy) meets an occupied cell within
  // len (the cell entry point nudged by a hundredth of a cell into the cell that stopped the
  // ray: CastRay stops at any cell not free, and an unknown one says nothing).
  bool Blocked(float x, float y, float dx, float dy, float len) const {
    const float hit = CastRay(grid_, x, y, dx, dy, len);
    if (!(hit < len)) return false;
    const CellIndex cell =
        grid_.WorldToCell({x + (hit + nudge_m_) * dx, y + (hit + nudge_m_) * dy});
    return grid_.Inside(cell.x, cell.y) && CellOccupied(grid_.At(cell.x, cell.y));
  }

  const OccupancyGrid& grid_;
  float nudge_m_;
};

}  // namespace

FreeSpaceCount CountBeamsThroughWalls(const OccupancyGrid& grid, const ScanBeams& beams,
                                      const Pose2& base_pose, double margin_m, double spread_rad) {
  FreeSpaceCount count;
  const Pose2 sensor = base_pose.Compose(beams.sensor_pose);
  const float x = static_cast<float>(sensor.x), y = static_cast<float>(sensor.y);
  const WallTest test(grid);
  for (const CheckedBeam& b : BeamsToCheck(beams, margin_m, spread_rad)) {
    ++count.checked;
    if (test.ThroughAtAngle(x, y, base_pose.yaw_rad + b.angle_rad, spread_rad, b)) {
      ++count.through_walls;
    }
  }
  return count;
}

void AddFreeSpaceLogLikelihoods(const OccupancyGrid& grid, const ScanBeams& beams,
                                const ParticleSet& particles, int max_beams, double margin_m,
                                double spread_rad, double lateral_m, double log_penalty,
                                std::span<float> log_likelihood) {
  std::vector<CheckedBeam> all = BeamsToCheck(beams, margin_m, spread_rad);
  if (all.empty() || max_beams <= 0) return;
  // Evenly spaced in angle over the returned and the free beams together.
  std::sort(all.begin(), all.end(),
            [](const CheckedBeam& a, const CheckedBeam& b) { return a.angle_rad < b.angle_rad; });
  std::vector<CheckedBeam> picked;
  const size_t n = all.size(), m = std::min(n, static_cast<size_t>(max_beams));
  for (size_t k = 0; k < m; ++k) picked.push_back(all[k * n / m]);
  const WallTest test(grid);
  const float penalty = static_cast<float>(log_penalty);
  const float lateral = static_cast<float>(lateral_m);
  for (size_t i = 0; i < particles.size(); ++i) {
    const Pose2 sensor = particles.Pose(i).Compose(beams.sensor_pose);
    const float x = static_cast<float>(sensor.x), y = static_cast<float>(sensor.y);
    const float c = static_cast<float>(std::cos(sensor.yaw_rad));
    const float s = static_cast<float>(std::sin(sensor.yaw_rad));
    int through = 0;
    for (const CheckedBeam& b : picked) through += test.Through(x, y, c, s, b, lateral) ? 1 : 0;
    log_likelihood[i] -= penalty * static_cast<float>(through);
  }
}

}  // namespace semloc
