// The one definition of convergence and success of a localization trial, used by every
// method (amcl, semantic, semantic+) and by every report (CONTRACT.md, README).
//
//   converged   at some filter update, the heaviest particle cluster holds at least 0.99 of
//               the weight (the paper's "Max_weight converges to 1") and is compact: its
//               positional spread (PositionSpread, the standard deviation along its major
//               axis) is at most 0.5 m. converged_iteration is the first such update
//               (1-based) and time_to_convergence_s its simulated time since the trial
//               started.
//   success     converged, and from converged_iteration to the end of the trial every
//               estimate lies within 0.5 m and 0.35 rad (about 20 degrees) of the ground
//               truth. A filter that converges on the wrong room first fails, even if it
//               drifts to the right place later: convergence is the moment a user would
//               trust the estimate. Max_weight may dip below 0.99 after convergence (the
//               filter stays converged); the estimate must stay right.
//
// Why the spread bound: clusters join histogram bins (0.5 m x 0.5 m x 10 degrees) that
// touch, as ROS amcl's do, so a dense enough set of particles spread over the whole map
// percolates into one cluster that holds all the weight (8000 uniform particles over the
// 104 m^2 of a six-office building already do). On the weight alone a uniform belief would
// count as converged at the first update, the more so the more particles it has. A belief
// that has collapsed on a pose has a spread of a few centimetres to 0.2 m, so the bound,
// equal to the success tolerance, never delays a real convergence.
//
// Feed ConvergenceTracker once per filter update, from the trial's first update on; it numbers
// the updates 1, 2, ... itself. Summary() gives the report's fields.
#pragma once

#include <optional>
#include <vector>

#include "worlds/geometry.h"

namespace semloc {

struct ConvergenceCriteria {
  double max_weight_threshold = 0.99;  // Max_weight -> 1 (paper, section 4)
  double max_spread_m = 0.5;           // PositionSpread of the heaviest cluster
  double position_tolerance_m = 0.5;
  double yaw_tolerance_rad = 0.35;
};

// One filter update.
struct ConvergenceSample {
  double sim_time_s = 0.0;  // simulated (or log) time of the update
  double max_weight = 0.0;  // the heaviest cluster's weight (Amcl::max_weight)
  double spread_m = 0.0;    // its PositionSpread
  Pose2 estimate;           // the heaviest cluster's mean
  Pose2 truth;              // ground truth at the same time
  int particle_count = 0;
};

struct ConvergenceSummary {
  bool converged = false;
  bool success = false;
  std::optional<int> converged_iteration;       // empty when not converged
  std::optional<double> time_to_convergence_s;  // empty when not converged
  int iterations = 0;                           // filter updates fed
  double sim_time_s = 0.0;                      // last update's time minus the start time
  double final_error_m = 0.0;                   // at the last update
  double final_error_yaw = 0.0;                 // rad, absolute
  std::vector<double> max_weight;               // one per filter update
  std::vector<int> particle_count;              // one per filter update
  std::vector<double> error_m;                  // estimate's position error, one per update
  std::vector<double> error_yaw;                // its heading error (rad, absolute), per update
};

class ConvergenceTracker {
 public:
  explicit ConvergenceTracker(double start_time_s = 0.0, ConvergenceCriteria criteria = {});

  void Add(const ConvergenceSample& sample);
  ConvergenceSummary Summary() const;

  bool converged() const { return converged_iteration_.has_value(); }
  const ConvergenceCriteria& criteria() const { return criteria_; }
  // Whether an estimate is within the tolerances of the truth.
  bool WithinTolerance(const Pose2& estimate, const Pose2& truth) const;

 private:
  ConvergenceCriteria criteria_;
  double start_time_s_;
  int iterations_ = 0;
  double last_time_s_ = 0.0;
  std::optional<int> converged_iteration_;
  std::optional<double> converged_time_s_;
  bool stayed_within_ = true;  // every estimate since convergence within tolerance
  double final_error_m_ = 0.0, final_error_yaw_ = 0.0;
  std::vector<double> max_weight_;
  std::vector<int> particle_count_;
  std::vector<double> error_m_, error_yaw_;
};

// Position and absolute heading error of an estimate.
double PositionError(const Pose2& estimate, const Pose2& truth);
double YawError(const Pose2& estimate, const Pose2& truth);

}  // namespace semloc
