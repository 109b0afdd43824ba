#include "robot/coverage_tour.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace semloc {

CoverageTour::CoverageTour(const World& world, const OccupancyGrid& config_space,
                           const Pose2& start, const RobotDescription& robot,
                           const CoverageTourParams& params)
    : robot_(robot),
      params_(params),
      planner_(config_space, params.planner),
      follower_(robot, params.follower) {
  PlanTour(world, start);
}

std::vector<Vec2> CoverageTour::RoomViewpoints(const Room& room,
                                               const std::vector<uint8_t>& reachable) const {
  const Aabb bounds = PolygonBounds(room.polygon);
  const Vec2 centroid = PolygonCentroid(room.polygon);
  const CellIndex lo = planner_.WorldToCell(bounds.min), hi = planner_.WorldToCell(bounds.max);
  const double res = planner_.ResolutionM();
  const int step = std::max(1, static_cast<int>(std::lround(params_.viewpoint_spacing_m / res)));

  // Candidate viewpoints: reachable cells inside the room, the one nearest the centroid first,
  // then a lattice of them.
  std::optional<Vec2> nearest;
  double nearest_d2 = 1e300;
  std::vector<Vec2> candidates;
  for (int y = std::max(lo.y, 0); y <= std::min(hi.y, planner_.Height() - 1); ++y) {
    for (int x = std::max(lo.x, 0); x <= std::min(hi.x, planner_.Width() - 1); ++x) {
      if (!reachable[static_cast<size_t>(y) * planner_.Width() + x]) continue;
      const Vec2 c = planner_.CellCentre(x, y);
      if (!PolygonContains(room.polygon, c)) continue;
      const double d2 = (c - centroid).Dot(c - centroid);
      if (d2 < nearest_d2) {
        nearest_d2 = d2;
        nearest = c;
      }
      if (x % step == 0 && y % step == 0) candidates.push_back(c);
    }
  }
  if (!nearest) return {};

  // Room points the camera must see: a lattice over the room, those at least the wall inset
  // from its boundary.
  std::vector<Vec2> targets;
  const double ts = params_.target_spacing_m;
  const double inset = params_.target_wall_inset_m;
  auto inside = [&](const Vec2& q) {
    if (!PolygonContains(room.polygon, q)) return false;
    for (size_t i = 0; i < room.polygon.size(); ++i) {
      const Vec2& a = room.polygon[i];
      const Vec2& b = room.polygon[(i + 1) % room.polygon.size()];
      if (PointSegmentDistance(q, a, b) < inset) return false;
    }
    return true;
  };
  for (double y = bounds.min.y + inset; y <= bounds.max.y - inset + 1e-9; y += ts) {
    for (double x = bounds.min.x + inset; x <= bounds.max.x - inset + 1e-9; x += ts) {
      if (inside({x, y})) targets.push_back({x, y});
    }
  }
  const double r2 = params_.view_range_m * params_.view_range_m;
  std::vector<uint8_t> covered(targets.size(), 0);
  auto cover = [&](const Vec2& v) {
    for (size_t t = 0; t < targets.size(); ++t) {
      if ((targets[t] - v).Dot(targets[t] - v) <= r2) covered[t] = 1;
    }
  };

  // Greedy set cover (Chvatal 1979): the first viewpoint nearest the centroid, then each next
  // the candidate that sees the most points still unseen (ties: nearer the centroid). Range
  // only: furniture occluding the camera is not modelled.
  std::vector<Vec2> viewpoints{*nearest};
  cover(*nearest);
  while (static_cast<int>(viewpoints.size()) < params_.max_viewpoints_per_room) {
    int best_gain = 0;
    double best_d2 = 1e300;
    Vec2 best;
    for (const Vec2& c : candidates) {
      int gain = 0;
      for (size_t t = 0; t < targets.size(); ++t) {
        if (!covered[t] && (targets[t] - c).Dot(targets[t] - c) <= r2) ++gain;
      }
      const double d2 = (c - centroid).Dot(c - centroid);
      if (gain > best_gain || (gain == best_gain && gain > 0 && d2 < best_d2)) {
        best_gain = gain;
        best_d2 = d2;
        best = c;
      }
    }
    if (best_gain == 0) break;
    viewpoints.push_back(best);
    cover(best);
  }
  return viewpoints;
}

void CoverageTour::PlanTour(const World& world, const Pose2& start) {
  const std::optional<CellIndex> seed = planner_.SnapToTraversable(start.Position());
  const std::vector<uint8_t> reachable =
      seed ? planner_.ReachableFrom(*seed) : std::vector<uint8_t>{};

  std::vector<int> room_ids;
  std::vector<std::vector<Vec2>> room_viewpoints;
  for (const Room& room : world.rooms) {
    if (room.type == "corridor") continue;
    std::vector<Vec2> v = reachable.empty() ? std::vector<Vec2>{} : RoomViewpoints(room, reachable);
    if (v.empty()) {
      unreachable_rooms_.push_back(room.id);
      continue;
    }
    room_ids.push_back(room.id);
    room_viewpoints.push_back(std::move(v));
  }

  // Greedy nearest-next over path cost: one Dijkstra from the current position to the nearest
  // viewpoint of any room not yet toured; then that room's other viewpoints the same way.
  Vec2 current = start.Position();
  std::vector<uint8_t> toured(room_ids.size(), 0);
  auto add_stop = [&](int room, const Vec2& vp, AStarPath&& path) {
    planned_length_m_ += path.length_m;
    stops_.push_back({room_ids[room], vp, std::move(path.points)});
    current = vp;
  };
  while (true) {
    std::vector<Vec2> goals;
    std::vector<int> owner;
    for (size_t r = 0; r < room_ids.size(); ++r) {
      if (toured[r]) continue;
      for (const Vec2& v : room_viewpoints[r]) {
        goals.push_back(v);
        owner.push_back(static_cast<int>(r));
      }
    }
    if (goals.empty()) break;
    int k = -1;
    AStarPath path = planner_.PlanToNearest(current, goals, &k);
    if (k < 0) {  // not expected: viewpoints are reachable by construction
      for (size_t r = 0; r < room_ids.size(); ++r) {
        if (!toured[r]) unreachable_rooms_.push_back(room_ids[r]);
      }
      break;
    }
    const int room = owner[k];
    toured[room] = 1;
    std::vector<Vec2> left;
    for (const Vec2& v : room_viewpoints[room]) {
      if (!(v == goals[k])) left.push_back(v);
    }
    add_stop(room, goals[k], std::move(path));
    while (!left.empty()) {
      int j = -1;
      AStarPath leg = planner_.PlanToNearest(current, left, &j);
      if (j < 0) break;
      const Vec2 vp = left[j];
      left.erase(left.begin() + j);
      add_stop(room, vp, std::move(leg));
    }
  }
  std::sort(unreachable_rooms_.begin(), unreachable_rooms_.end());
}

void CoverageTour::StartLeg(std::vector<Vec2> path, double time_s) {
  follower_.SetPath(std::move(path), last_);
  best_remaining_m_ = follower_.RemainingDistanceM();
  last_progress_s_ = time_s;
  phase_ = Phase::kDriving;
}

VelocityCommand CoverageTour::Update(const ControllerInput& in) {
  if (Done()) {
    last_ = {};
    return last_;
  }
  if (phase_ == Phase::kStartLeg) {
    const TourStop& stop = stops_[next_stop_];
    std::vector<Vec2> path = stop.path;
    if (path.empty() || (in.pose.Position() - path.front()).Norm() > params_.replan_distance_m) {
      AStarPath replanned = planner_.Plan(in.pose.Position(), stop.viewpoint);
      if (replanned.Found()) path = std::move(replanned.points);
    }
    replans_ = 0;
    StartLeg(std::move(path), in.time_s);
  }
  if (phase_ == Phase::kDriving) {
    last_ = follower_.Update(in);
    if (!follower_.Done()) {
      if (follower_.RemainingDistanceM() < best_remaining_m_ - 0.1) {
        best_remaining_m_ = follower_.RemainingDistanceM();
        last_progress_s_ = in.time_s;
      } else if (in.time_s - last_progress_s_ > params_.stall_timeout_s) {
        if (++replans_ > params_.max_replans_per_stop) {
          skipped_stops_.push_back(next_stop_);
          ++next_stop_;
          phase_ = Phase::kStartLeg;
        } else {
          AStarPath replanned = planner_.Plan(in.pose.Position(), stops_[next_stop_].viewpoint);
          StartLeg(replanned.Found() ? std::move(replanned.points) : stops_[next_stop_].path,
                   in.time_s);
        }
      }
      return last_;
    }
    phase_ = Phase::kSpinning;
    spun_rad_ = 0.0;
    last_yaw_rad_ = in.pose.yaw_rad;
    return last_;
  }
  // Spinning: one full turn in place, measured from the poses.
  spun_rad_ += NormalizeAngle(in.pose.yaw_rad - last_yaw_rad_);
  last_yaw_rad_ = in.pose.yaw_rad;
  VelocityCommand desired{0.0, params_.spin_w_radps};
  if (spun_rad_ >= params_.spin_angle_rad) {
    desired = {};
    ++next_stop_;
    phase_ = Phase::kStartLeg;
  }
  last_ = LimitVelocityCommand(desired, last_, robot_, in.dt_s);
  return last_;
}

}  // namespace semloc
