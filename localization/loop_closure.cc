#include "localization/loop_closure.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "worlds/input_error.h"

namespace semloc {

void CheckLoopClosureParams(const LoopClosureParams& p, const std::string& source) {
  CheckScanMatcherParams(p.matcher, source);
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (!(std::isfinite(p.search_radius_m) && p.search_radius_m > 0.0)) {
    fail("search_radius_m", "must be a finite distance > 0");
  }
  if (!(std::isfinite(p.min_separation_s) && p.min_separation_s >= 0.0)) {
    fail("min_separation_s", "must be a finite time >= 0");
  }
  if (p.submap_half_nodes < 1) fail("submap_half_nodes", "must be at least 1");
  if (p.node_stride < 1) fail("node_stride", "must be at least 1");
  if (!(p.min_score >= 0.0 && p.min_score <= 1.0)) fail("min_score", "must lie in [0, 1]");
  if (!(std::isfinite(p.sigma_translation_m) && p.sigma_translation_m > 0.0)) {
    fail("sigma_translation_m", "must be a finite distance > 0");
  }
  if (!(std::isfinite(p.sigma_rotation_rad) && p.sigma_rotation_rad > 0.0)) {
    fail("sigma_rotation_rad", "must be a finite angle > 0");
  }
}

LoopClosureDetector::LoopClosureDetector(const LoopClosureParams& params,
                                         const OccupancyMapperParams& mapper)
    : params_(params), mapper_params_(mapper), matcher_(params.matcher) {
  mapper_params_.growth_margin_m = 0.5;  // a submap is small; no need to amortise growth
}

bool LoopClosureDetector::TryClose(const std::vector<Pose2>& poses,
                                   const std::vector<double>& stamps,
                                   const std::vector<LaserScan>& scans, int j, int anchor,
                                   LoopClosure* closure) {
  const int n = static_cast<int>(poses.size());
  const double newest_s = stamps[static_cast<size_t>(j)] - params_.min_separation_s;
  OccupancyMapper submap(mapper_params_);
  int used = 0;
  for (int k = std::max(0, anchor - params_.submap_half_nodes);
       k <= std::min(n - 1, anchor + params_.submap_half_nodes); ++k) {
    if (stamps[static_cast<size_t>(k)] > newest_s) continue;
    submap.Integrate(scans[static_cast<size_t>(k)], poses[static_cast<size_t>(k)]);
    ++used;
  }
  if (used == 0) return false;
  const Pose2& guess = poses[static_cast<size_t>(j)];
  const LaserScan& scan = scans[static_cast<size_t>(j)];
  const double half = matcher_.WindowHalfSizeM(scan);
  Aabb bounds;
  bounds.Extend(Vec2{guess.x - half, guess.y - half});
  bounds.Extend(Vec2{guess.x + half, guess.y + half});
  submap.ExtractWindow(bounds, params_.matcher.occupied_thresh, &window_);
  matcher_.SetMap(window_);
  const ScanMatchResult m = matcher_.Match(scan, guess);
  if (m.beams == 0 || m.score < params_.min_score) return false;
  closure->from = anchor;
  closure->to = j;
  closure->relative = RelativePose(poses[static_cast<size_t>(anchor)], m.pose);
  closure->score = m.score;
  return true;
}

std::vector<LoopClosure> LoopClosureDetector::Find(const std::vector<Pose2>& poses,
                                                   const std::vector<double>& stamps,
                                                   const std::vector<LaserScan>& scans) {
  std::vector<LoopClosure> closures;
  const int n = static_cast<int>(poses.size());
  const double r2 = params_.search_radius_m * params_.search_radius_m;
  const int h = params_.submap_half_nodes;
  for (int j = 0; j < n; j += params_.node_stride) {
    const double newest_s = stamps[static_cast<size_t>(j)] - params_.min_separation_s;
    int best = -1;
    double best_d2 = r2;
    for (int i = 0; i < j && stamps[static_cast<size_t>(i)] <= newest_s; ++i) {
      const double dx = poses[static_cast<size_t>(i)].x - poses[static_cast<size_t>(j)].x;
      const double dy = poses[static_cast<size_t>(i)].y - poses[static_cast<size_t>(j)].y;
      const double d2 = dx * dx + dy * dy;
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    if (best < 0) continue;
    // The anchor: the candidate rounded to a multiple of h, and never newer than allowed.
    int anchor = std::min(j - 1, ((best + h / 2) / h) * h);
    while (anchor > 0 && stamps[static_cast<size_t>(anchor)] > newest_s) --anchor;
    LoopClosure c;
    if (TryClose(poses, stamps, scans, j, anchor, &c)) closures.push_back(c);
  }
  return closures;
}

}  // namespace semloc
