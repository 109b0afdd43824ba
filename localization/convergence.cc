#include "localization/convergence.h"

#include <cmath>

namespace semloc {

double PositionError(const Pose2& estimate, const Pose2& truth) {
  return std::hypot(estimate.x - truth.x, estimate.y - truth.y);
}

double YawError(const Pose2& estimate, const Pose2& truth) {
  return std::abs(NormalizeAngle(estimate.yaw_rad - truth.yaw_rad));
}

ConvergenceTracker::ConvergenceTracker(double start_time_s, ConvergenceCriteria criteria)
    : criteria_(criteria), start_time_s_(start_time_s), last_time_s_(start_time_s) {}

bool ConvergenceTracker::WithinTolerance(const Pose2& estimate, const Pose2& truth) const {
  return PositionError(estimate, truth) <= criteria_.position_tolerance_m &&
         YawError(estimate, truth) <= criteria_.yaw_tolerance_rad;
}

void ConvergenceTracker::Add(const ConvergenceSample& s) {
  ++iterations_;
  last_time_s_ = s.sim_time_s;
  max_weight_.push_back(s.max_weight);
  particle_count_.push_back(s.particle_count);
  final_error_m_ = PositionError(s.estimate, s.truth);
  final_error_yaw_ = YawError(s.estimate, s.truth);
  error_m_.push_back(final_error_m_);
  error_yaw_.push_back(final_error_yaw_);
  if (!converged_iteration_ && s.max_weight >= criteria_.max_weight_threshold &&
      s.spread_m <= criteria_.max_spread_m) {
    converged_iteration_ = iterations_;
    converged_time_s_ = s.sim_time_s - start_time_s_;
  }
  if (converged_iteration_ && !WithinTolerance(s.estimate, s.truth)) stayed_within_ = false;
}

ConvergenceSummary ConvergenceTracker::Summary() const {
  ConvergenceSummary r;
  r.converged = converged_iteration_.has_value();
  r.success = r.converged && stayed_within_;
  r.converged_iteration = converged_iteration_;
  r.time_to_convergence_s = converged_time_s_;
  r.iterations = iterations_;
  r.sim_time_s = last_time_s_ - start_time_s_;
  r.final_error_m = final_error_m_;
  r.final_error_yaw = final_error_yaw_;
  r.max_weight = max_weight_;
  r.particle_count = particle_count_;
  r.error_m = error_m_;
  r.error_yaw = error_yaw_;
  return r;
}

}  // namespace semloc
