#include "localization/free_space_evidence.h"

#include <cmath>

#include "localization/beam_model.h"

namespace semloc {

FreeSpaceCount CountBeamsThroughWalls(const OccupancyGrid& grid, const ScanBeams& beams,
                                      const Pose2& base_pose, double margin_m, double spread_rad) {
  FreeSpaceCount count;
  const Pose2 sensor = base_pose.Compose(beams.sensor_pose);
  const float sx = static_cast<float>(sensor.x), sy = static_cast<float>(sensor.y);
  // Cell entry point nudged by a hundredth of a cell into the cell that stopped the ray.
  const float nudge_m = static_cast<float>(0.01 * grid.resolution_m);
  // Whether the ray at world angle a meets an occupied cell within len.
  const auto blocked = [&](double a, float len) {
    const float dx = static_cast<float>(std::cos(a)), dy = static_cast<float>(std::sin(a));
    const float hit = CastRay(grid, sx, sy, dx, dy, len);
    if (!(hit < len)) return false;
    const CellIndex cell = grid.WorldToCell({sx + (hit + nudge_m) * dx, sy + (hit + nudge_m) * dy});
    return grid.Inside(cell.x, cell.y) && CellOccupied(grid.At(cell.x, cell.y));
  };
  const auto check = [&](float bc, float bs, double length_m) {
    if (!(length_m > 0.0)) return;
    ++count.checked;
    const double a = base_pose.yaw_rad + std::atan2(bs, bc);  // world angle of the beam
    const float len = static_cast<float>(length_m);
    if (blocked(a, len) && blocked(a - spread_rad, len) && blocked(a + spread_rad, len)) {
      ++count.through_walls;
    }
  };
  for (size_t k = 0; k < beams.size(); ++k) {
    check(beams.dir_cos[k], beams.dir_sin[k], beams.range_m[k] - margin_m);
  }
  for (size_t k = 0; k < beams.free_dir_cos.size(); ++k) {
    check(beams.free_dir_cos[k], beams.free_dir_sin[k], beams.range_max_m - margin_m);
  }
  return count;
}

}  // namespace semloc
