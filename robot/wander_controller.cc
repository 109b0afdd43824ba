#include "robot/wander_controller.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace semloc {

WanderController::WanderController(const RobotDescription& robot, const WanderParams& params)
    : robot_(robot),
      params_(params),
      radius_m_(params.robot_radius_m > 0.0 ? params.robot_radius_m : robot.CircumscribedRadius()),
      rng_(params.seed, 0x3a4de5) {}

void WanderController::CollectObstacles(const LaserScan& scan) {
  // The roll-outs reach at most this far from the robot (blocked: unblock_horizons longer);
  // a return matters only within clearance saturation of that.
  const double reach = params_.cruise_v_mps * params_.horizon_s *
                           std::max(1.0, params_.unblock_horizons) +
                       radius_m_ + params_.clearance_saturation_m;
  obstacle_x_.clear();
  obstacle_y_.clear();
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    double r = scan.ranges_m[i];
    if (std::isnan(r)) continue;                         // dropout
    if (r >= scan.range_max_m) continue;                 // no return within range (REP 117: +inf)
    if (!(r >= scan.range_min_m)) r = scan.range_min_m;  // too close to measure (-inf)
    const double a = scan.BeamAngle(i);
    const Vec2 p = scan.sensor_pose.Transform({r * std::cos(a), r * std::sin(a)});
    if (p.Norm() > reach) continue;
    obstacle_x_.push_back(static_cast<float>(p.x));
    obstacle_y_.push_back(static_cast<float>(p.y));
  }
}

double WanderController::ArcClearanceM(double v, double w, double horizon_s) const {
  // Only clearances below clearance_saturation_m change a decision (the objective saturates
  // there and every admissibility threshold lies below it), so returns farther than that
  // from the whole arc are skipped: first the arc's samples, then the returns inside their
  // bounding box grown by the saturation distance. Exact below saturation; the cap above.
  const double cap = params_.clearance_saturation_m + radius_m_;
  const int steps = static_cast<int>(std::ceil(horizon_s / params_.rollout_step_s));
  constexpr int kMaxSamples = 256;
  float sx[kMaxSamples], sy[kMaxSamples];
  const int n = std::min(steps + 1, kMaxSamples);
  Aabb box;
  for (int k = 0; k < n; ++k) {
    const double t = std::min(horizon_s, k * params_.rollout_step_s);
    // The unicycle arc from the origin of the base frame.
    Vec2 s;
    if (std::abs(w) < 1e-9) {
      s = {v * t, 0.0};
    } else {
      s = {v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t))};
    }
    sx[k] = static_cast<float>(s.x);
    sy[k] = static_cast<float>(s.y);
    box.Extend(s);
  }
  const float x0 = static_cast<float>(box.min.x - cap), x1 = static_cast<float>(box.max.x + cap);
  const float y0 = static_cast<float>(box.min.y - cap), y1 = static_cast<float>(box.max.y + cap);
  nearby_x_.clear();
  nearby_y_.clear();
  for (size_t i = 0; i < obstacle_x_.size(); ++i) {
    const float x = obstacle_x_[i], y = obstacle_y_[i];
    if (x >= x0 && x <= x1 && y >= y0 && y <= y1) {
      nearby_x_.push_back(x);
      nearby_y_.push_back(y);
    }
  }
  // Squared distances from each sample to every nearby return, reduced to their minimum:
  // Eigen evaluates the expression in SIMD packets, min reduction included.
  const Eigen::Index m = static_cast<Eigen::Index>(nearby_x_.size());
  const Eigen::Map<const Eigen::ArrayXf> px(nearby_x_.data(), m), py(nearby_y_.data(), m);
  float nearest2 = static_cast<float>(cap * cap);
  if (m > 0) {
    for (int k = 0; k < n; ++k) {
      nearest2 = std::min(nearest2, ((px - sx[k]).square() + (py - sy[k]).square()).minCoeff());
    }
  }
  return std::sqrt(static_cast<double>(nearest2)) - radius_m_;
}

bool WanderController::BestArc(double yaw_rad, double desired_yaw_rad, double horizon_s,
                               double required_m, VelocityCommand* best) const {
  // The dynamic window: sampled arcs, the admissible one of the best objective.
  double best_score = -1e300;
  bool found = false;
  const int nv = std::max(1, params_.v_samples), nw = std::max(2, params_.w_samples);
  for (int iv = 1; iv <= nv; ++iv) {
    const double v = params_.cruise_v_mps * iv / nv;
    for (int iw = 0; iw < nw; ++iw) {
      const double w = -params_.max_w_radps + 2.0 * params_.max_w_radps * iw / (nw - 1);
      const double clearance = ArcClearanceM(v, w, horizon_s);
      if (clearance < required_m) continue;
      const double final_yaw = yaw_rad + w * params_.horizon_s;
      const double heading = 1.0 - std::abs(NormalizeAngle(desired_yaw_rad - final_yaw)) / M_PI;
      const double clear =
          std::min(clearance, params_.clearance_saturation_m) / params_.clearance_saturation_m;
      const double score = params_.heading_weight * heading + params_.clearance_weight * clear +
                           params_.speed_weight * v / params_.cruise_v_mps;
      if (score > best_score) {
        best_score = score;
        *best = {v, w};
        found = true;
      }
    }
  }
  return found;
}

int WanderController::OpenSide(const LaserScan& scan) const {
  double left = 0.0, right = 0.0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r0 = scan.ranges_m[i];
    if (std::isnan(r0)) continue;
    const double r = std::min(std::max(r0, 0.0), params_.far_range_m);  // +inf: far away
    const double a = NormalizeAngle(scan.BeamAngle(i) + scan.sensor_pose.yaw_rad);
    if (a > 0.0) left += r;
    if (a < 0.0) right += r;
  }
  return left >= right ? 1 : -1;
}

VelocityCommand WanderController::Update(const ControllerInput& in) {
  if (!started_) {
    started_ = true;
    desired_yaw_rad_ = in.pose.yaw_rad;
    next_heading_change_s_ =
        in.time_s - params_.heading_change_mean_interval_s * std::log(1.0 - rng_.Uniform());
  }
  if (in.time_s >= next_heading_change_s_) {
    desired_yaw_rad_ =
        NormalizeAngle(in.pose.yaw_rad + rng_.Uniform(-params_.heading_change_max_rad,
                                                      params_.heading_change_max_rad));
    next_heading_change_s_ =
        in.time_s - params_.heading_change_mean_interval_s * std::log(1.0 - rng_.Uniform());
  }
  if (in.scan == nullptr) {
    last_ = LimitVelocityCommand({}, last_, robot_, in.dt_s);
    return last_;
  }
  // The choice of arc changes only when the lidar says something new: between scans the
  // last choice stands (the lidar runs at 5 Hz, the control loop faster).
  if (in.scan->stamp_s == last_scan_stamp_s_ && !blocked_) {
    last_ = LimitVelocityCommand(chosen_, last_, robot_, in.dt_s);
    last_yaw_rad_ = in.pose.yaw_rad;
    return last_;
  }
  if (in.scan->stamp_s != last_scan_stamp_s_) {  // turning in place: the scan may repeat
    last_scan_stamp_s_ = in.scan->stamp_s;
    CollectObstacles(*in.scan);
  }

  // Admissible arcs keep the margin or, where the robot already stands closer than that
  // (started squeezed beside a table, say), never come closer than it is now: it may leave
  // along an aisle or turn away from a wall, but not approach anything.
  const double required_m = std::min(params_.clearance_margin_m, ArcClearanceM(0.0, 0.0, 0.0));
  VelocityCommand desired;
  if (blocked_) {
    // Turning in place: drive on once some arc is clear for a longer horizon (hysteresis);
    // after a full turn without one, for the normal horizon (a narrow aisle's way out may
    // only open between two of the turn's headings for a long horizon).
    blocked_turn_rad_ += std::abs(NormalizeAngle(in.pose.yaw_rad - last_yaw_rad_));
    const double horizon_s = blocked_turn_rad_ < 2.0 * M_PI
                                 ? params_.horizon_s * params_.unblock_horizons
                                 : params_.horizon_s;
    if (BestArc(in.pose.yaw_rad, in.pose.yaw_rad, horizon_s, required_m, &desired)) {
      blocked_ = false;
      desired_yaw_rad_ = in.pose.yaw_rad;  // go where the turn pointed
    } else {
      desired = {0.0, turn_sign_ * params_.turn_in_place_w_radps};
    }
  } else if (!BestArc(in.pose.yaw_rad, desired_yaw_rad_, params_.horizon_s, required_m, &desired)) {
    blocked_ = true;
    blocked_turn_rad_ = 0.0;
    turn_sign_ = OpenSide(*in.scan);
    desired = {0.0, turn_sign_ * params_.turn_in_place_w_radps};
  }
  last_yaw_rad_ = in.pose.yaw_rad;
  chosen_ = desired;
  last_ = LimitVelocityCommand(desired, last_, robot_, in.dt_s);
  return last_;
}

}  // namespace semloc
