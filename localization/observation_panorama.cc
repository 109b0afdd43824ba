#include "localization/observation_panorama.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>

namespace semloc {

namespace {

// A detection without a confidence still counts as one view.
constexpr float kMinVote = 1e-3f;

// `o` with its points moved by `t` (base frame at one pose -> another frame).
SemanticObservation Moved(const SemanticObservation& o, const Pose2& t) {
  SemanticObservation m = o;
  for (Vec2& p : m.points_base) p = t.Transform(p);
  SetObservationPoints(m, std::move(m.points_base));
  m.view_yaw_rad = NormalizeAngle(o.view_yaw_rad + t.yaw_rad);
  return m;
}

// The label most of an object's views gave (by confidence; ties: the first class).
ObjectClass Label(const std::array<float, kObjectClassCount>& votes) {
  return static_cast<ObjectClass>(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

// The cells of a square grid (side cell_m) that hold points, sorted, each once.
std::vector<int64_t> Cells(const std::vector<Vec2>& points, double cell_m) {
  std::vector<int64_t> cells;
  cells.reserve(points.size());
  for (const Vec2& p : points) {
    const int64_t i = static_cast<int64_t>(std::floor(p.x / cell_m));
    const int64_t j = static_cast<int64_t>(std::floor(p.y / cell_m));
    cells.push_back(i * (int64_t{1} << 32) + j);
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

// The cells two sets share, as a fraction of the smaller set.
double SharedFraction(const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  if (a.empty() || b.empty()) return 0.0;
  size_t shared = 0;
  for (auto i = a.begin(), j = b.begin(); i != a.end() && j != b.end();) {
    if (*i < *j) {
      ++i;
    } else if (*j < *i) {
      ++j;
    } else {
      ++shared;
      ++i;
      ++j;
    }
  }
  return static_cast<double>(shared) / static_cast<double>(std::min(a.size(), b.size()));
}

}  // namespace

void ObservationPanorama::Add(const std::vector<SemanticObservation>& frame, const Pose2& odom) {
  ++frames_;
  // The frame's detections in the odometry frame, with the cells their points fall in.
  std::vector<SemanticObservation> seen(frame.size());
  std::vector<std::vector<int64_t>> cells(frame.size());
  for (size_t i = 0; i < frame.size(); ++i) {
    const SemanticObservation& o = frame[i];
    if (o.points_base.empty()) {
      // Range and bearing only (a detector without points): one point where they put it.
      SemanticObservation point = o;
      point.points_base = {
          {o.range_m * std::cos(o.bearing_rad), o.range_m * std::sin(o.bearing_rad)}};
      seen[i] = Moved(point, odom);
    } else {
      seen[i] = Moved(o, odom);
    }
    cells[i] = Cells(seen[i].points_base, params_.cell_m);
  }
  // Candidate pairs (detection, object of an earlier frame): the same surface (a class's
  // views sharing at least min_shared_fraction of the smaller one's cells), or centroids
  // within merge_distance_m whatever the class (a confused label is the same object under
  // another name). One frame's detections are distinct objects (the segmentation told them
  // apart), so each object takes at most one; the best pairs are matched first, shared
  // surface before nearness.
  struct Pair {
    double score;  // 1 + shared fraction for a shared surface; 1 - distance / merge_distance
    size_t detection, object;
  };
  std::vector<Pair> pairs;
  const size_t known = objects_.size();
  for (size_t i = 0; i < seen.size(); ++i) {
    for (size_t k = 0; k < known; ++k) {
      const Object& object = objects_[k];
      const double shared =
          Label(object.votes) == seen[i].cls ? SharedFraction(cells[i], object.cells) : 0.0;
      const double d = (object.view.centroid_base - seen[i].centroid_base).Norm();
      if (shared >= params_.min_shared_fraction) {
        pairs.push_back({1.0 + shared, i, k});
      } else if (d <= params_.merge_distance_m) {
        pairs.push_back({1.0 - d / params_.merge_distance_m, i, k});
      }
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.score > b.score; });
  std::vector<size_t> match(seen.size(), known);
  std::vector<bool> taken(known, false);
  for (const Pair& p : pairs) {
    if (match[p.detection] != known || taken[p.object]) continue;
    match[p.detection] = p.object;
    taken[p.object] = true;
  }
  for (size_t i = 0; i < seen.size(); ++i) {
    const float vote = std::max(frame[i].confidence, kMinVote);
    if (match[i] == known) {
      Object object;
      object.votes[static_cast<size_t>(seen[i].cls)] = vote;
      object.view = std::move(seen[i]);
      object.cells = std::move(cells[i]);
      objects_.push_back(std::move(object));
      continue;
    }
    Object& k = objects_[match[i]];
    std::vector<int64_t> joined;
    std::set_union(k.cells.begin(), k.cells.end(), cells[i].begin(), cells[i].end(),
                   std::back_inserter(joined));
    k.cells = std::move(joined);
    k.votes[static_cast<size_t>(seen[i].cls)] += vote;
    const float confidence = std::max(k.view.confidence, seen[i].confidence);
    if (seen[i].points_base.size() > k.view.points_base.size()) k.view = std::move(seen[i]);
    k.view.confidence = confidence;
  }
}

std::vector<SemanticObservation> ObservationPanorama::Observations(const Pose2& odom) const {
  const Pose2 to_base = InversePose(odom);
  std::vector<SemanticObservation> out;
  out.reserve(objects_.size());
  for (const Object& k : objects_) {
    out.push_back(Moved(k.view, to_base));
    out.back().cls = Label(k.votes);
  }
  return out;
}

}  // namespace semloc
