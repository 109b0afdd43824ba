// The likelihood field range finder model, Probabilistic Robotics ch. 6.4, table 6.3
// (likelihood_field_range_finder_model), as ROS amcl computes it (amcl_laser.cpp
// LikelihoodFieldModel): a beam ending at distance d from the nearest obstacle has
//     pz = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / z_max,
// with d capped at laser_likelihood_max_dist and end points outside the map at the cap.
// (ROS, like this code, leaves out the Gaussian's 1 / sqrt(2 pi) sigma: a constant factor
// per beam that only rescales the weights of the product form and tilts ROS's sum form.)
// The weight of a scan is selectable:
//   kLikelihoodField      p = 1 + sum_k pz_k^3   (ROS amcl's heuristic, robust but flat)
//   kLikelihoodFieldProb  p = prod_k pz_k        (the book's product, as a sum of logs)
//
// Speed: pz depends only on the end point's cell, so it is tabulated once per map and laser
// range (pz^3 or log pz per cell, float, with a one-cell border holding the off-map value).
// The scan's end points are precomputed in the base frame and pre-divided by the cell size;
// per particle one sine and cosine, per beam a rotation, two clamps and one table read.
// Eight particles go through the beams together in AVX2 lanes (one gather per beam) where
// the CPU has AVX2, chosen at run time; the plain loop elsewhere gives the same bits.
// The result is a log-likelihood per particle so that the product form never underflows.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "localization/amcl_beams.h"
#include "localization/amcl_map.h"
#include "localization/amcl_parallel.h"
#include "localization/particle_set.h"

namespace semloc {

struct LikelihoodFieldParams {
  // Defaults: nav2_amcl's z_hit, z_rand, sigma_hit (ROS 1 amcl: 0.95, 0.05, 0.2).
  double z_hit = 0.5;
  double z_rand = 0.5;
  double sigma_hit_m = 0.2;
  // true: product of probabilities (sum of logs); false: ROS's 1 + sum pz^3.
  bool product = false;
};

class LikelihoodFieldModel {
 public:
  // The distance cap is the map's (MakeAmclMap's max_distance_m = laser_likelihood_max_dist).
  LikelihoodFieldModel(std::shared_ptr<const AmclMap> map, const LikelihoodFieldParams& params);

  // log p(z | x_i) for every particle (Algorithm 1 line 5); out.size() == particles.size().
  // Beams must come from SelectBeams (finite, in range). No beam: every value 0.
  void LogLikelihoods(const ScanBeams& beams, const ParticleSet& particles, std::span<float> out,
                      AmclWorkers* workers = nullptr);

  // pz of an end point at distance d_m from the nearest obstacle (the tabulated function).
  double BeamProbability(double d_m, double range_max_m) const;
  // log p(z | x) of a pose at which every one of these beams ends on an obstacle (d = 0): the
  // best any particle could score on this scan. The scale of the scan's likelihood depends on
  // how many beams returned (a room's walls all in range, a corridor's far ends not); this is
  // that scale, for a fit that is relative to it (SemanticParams::recovery_relative_fit).
  double PerfectFitLogLikelihood(const ScanBeams& beams) const;
  const LikelihoodFieldParams& params() const { return params_; }
  // Whether this CPU runs the AVX2 loop, and a switch to the plain loop (for the test that
  // the two agree bit for bit).
  static bool VectorLoopAvailable();
  void UsePlainLoop(bool plain) { plain_loop_ = plain; }

 private:
  void BuildTable(double range_max_m);

  std::shared_ptr<const AmclMap> map_;
  LikelihoodFieldParams params_;
  // (width + 2) x (height + 2), row-major, cell (x, y) at (y + 1) * stride_ + x + 1.
  std::vector<float> table_;
  int stride_ = 0;
  double table_range_max_m_ = -1.0;
  std::vector<float> beam_gx_, beam_gy_;  // end points in cells, base frame (per scan)
  bool plain_loop_ = false;
};

}  // namespace semloc
