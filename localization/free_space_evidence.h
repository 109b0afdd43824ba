// Negative information from a scan: where a beam went, the map must be free. The likelihood
// field (likelihood_field_model.h) scores only where beams end, so a place whose map has a
// wall that the beams passed through, or a wall where the lidar saw nothing within its range,
// fits the scan as well as the place it was made at: a corridor junction that lacks the wall
// closing another is indistinguishable from it to that model. The beam model's ray casting
// (Probabilistic Robotics 6.3; beam_model.h) sees it, at a grid traversal per beam. This
// counts, at one pose, the beams whose ray meets an occupied map cell well before where the
// reading ended: the returned beams up to their range less a margin, and the beams without a
// return (ScanBeams::free_dir_*) up to range_max_m less the margin. A ray that meets an
// unknown cell or leaves the map first says nothing. A beam counts only when its rays turned
// by +-spread_rad are blocked as well: a ray that grazes a wall it runs along (a corridor's
// side, seen from a pose a cell or a hundredth of a radian off) meets it short of the
// reading, but one of its turned rays does not, whereas a wall across the beam's path blocks
// all three.
#pragma once

#include <span>

#include "localization/amcl_beams.h"
#include "localization/amcl_map.h"
#include "localization/particle_set.h"
#include "worlds/geometry.h"

namespace semloc {

struct FreeSpaceCount {
  int checked = 0;        // beams whose ray was traversed (a positive length left)
  int through_walls = 0;  // of those, rays that met an occupied cell short of the reading
};

// margin_m: how far short of the reading's end a wall must be met to count (map cells on the
// wall's surface, the reading's noise and a pose a cell or a hundredth of a radian off all
// put a wall a little short of the end).
FreeSpaceCount CountBeamsThroughWalls(const OccupancyGrid& grid, const ScanBeams& beams,
                                      const Pose2& base_pose, double margin_m, double spread_rad);

// The same test inside the filter, for every particle: a negative-information term of the
// measurement model (Probabilistic Robotics 6.3's ray-cast view of a beam, which the
// likelihood field lacks). Of the scan's beams, returned and without a return, up to
// max_beams evenly spaced in angle are checked at each particle, and every one that goes
// through a wall adds -log_penalty to log_likelihood[i]. The same beams for every particle.
// Here the turned rays also start lateral_m to either side of the sensor: near the sensor
// the turned rays are a cell apart, and a chair or table leg that the map holds a cell
// larger than it is (the cells its surface touches, a mapping pose a cell off) blocks all
// three rays of a beam that passed beside it, at 0.2 m over 0.25 rad.
void AddFreeSpaceLogLikelihoods(const OccupancyGrid& grid, const ScanBeams& beams,
                                const ParticleSet& particles, int max_beams, double margin_m,
                                double spread_rad, double lateral_m, double log_penalty,
                                std::span<float> log_likelihood);

}  // namespace semloc
