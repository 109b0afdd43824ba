// The beam range finder model, Probabilistic Robotics ch. 6.3, table 6.1
// (beam_range_finder_model), in ROS amcl's form (amcl_laser.cpp BeamModel): for a measured
// range z and the range z* ray cast in the map from the particle's sensor pose,
//     pz = z_hit * exp(-(z - z*)^2 / (2 sigma_hit^2))           (unnormalized, as ROS)
//        + z_short * lambda_short * exp(-lambda_short * z)       if z < z*
//        + z_rand / z_max
// and the scan's weight is ROS's p = 1 + sum_k pz_k^3, returned as log p.
//
// The z_max term (a reading at the maximum range) never applies here: REP 117 scans report
// no return as +inf and SelectBeams drops it. In ROS amcl such a beam has pz = 0 and adds
// nothing to 1 + sum pz^3, so dropping it is the same; laser_z_max is accepted for
// compatibility of parameter files.
//
// Ray casting stops at the first cell that is not free: occupied, unknown or off the map, as
// ROS amcl's map_calc_range; it returns the distance at which the ray enters that cell, or
// z_max when none is met within z_max. This model costs a grid traversal per particle and
// beam; the likelihood field is the fast default.
#pragma once

#include <memory>
#include <span>

#include "localization/amcl_beams.h"
#include "localization/amcl_map.h"
#include "localization/amcl_parallel.h"
#include "localization/particle_set.h"

namespace semloc {

struct BeamModelParams {
  // Defaults: nav2_amcl's z_hit, z_short, z_rand, sigma_hit, lambda_short (ROS 1 amcl:
  // 0.95, 0.1, 0.05, 0.2, 0.1).
  double z_hit = 0.5;
  double z_short = 0.05;
  double z_rand = 0.5;
  double sigma_hit_m = 0.2;
  double lambda_short = 0.1;  // 1/m
};

// Distance (m) from (x, y) along the unit direction (dx, dy) to the first cell that is not
// free (CellFree) or off the grid, by a grid traversal (Amanatides & Woo 1987); max_range_m
// when none is met within it; 0 when (x, y) itself is not in a free cell.
float CastRay(const OccupancyGrid& grid, float x, float y, float dx, float dy, float max_range_m);

class BeamModel {
 public:
  BeamModel(std::shared_ptr<const AmclMap> map, const BeamModelParams& params);

  // log p(z | x_i) for every particle; out.size() == particles.size(). No beam: all 0.
  void LogLikelihoods(const ScanBeams& beams, const ParticleSet& particles, std::span<float> out,
                      AmclWorkers* workers = nullptr) const;

  // pz of one beam measuring z_m where the map predicts expected_m.
  double BeamProbability(double z_m, double expected_m, double range_max_m) const;
  // log p(z | x) of a pose at which the map predicts every beam's range exactly: the best any
  // particle could score on this scan (LikelihoodFieldModel::PerfectFitLogLikelihood).
  double PerfectFitLogLikelihood(const ScanBeams& beams) const;
  const BeamModelParams& params() const { return params_; }

 private:
  std::shared_ptr<const AmclMap> map_;
  BeamModelParams params_;
};

}  // namespace semloc
