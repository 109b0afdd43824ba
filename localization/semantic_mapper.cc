#include "localization/semantic_mapper.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_set>

#include "worlds/furniture.h"

namespace semloc {

namespace {
constexpr int64_t kCellOffset = 1 << 20;  // cell indices in [-2^20, 2^20): +-52 km at 5 cm

// Classes whose standard shape (worlds/furniture.cc) is solid from the floor to above the
// camera: the camera sees their near faces only.
bool SolidToTheFloor(ObjectClass cls) {
  return cls == ObjectClass::kBed || cls == ObjectClass::kCabinet ||
         cls == ObjectClass::kWardrobe || cls == ObjectClass::kSofa || cls == ObjectClass::kTv;
}

// Open on every side (four legs and a top): the camera sees through it from wherever it
// stands, so every cell its observations hit often enough is the object's. A chair has a
// back and a desk side panels: a camera on one side sees their near parts only.
bool SeenThrough(ObjectClass cls) { return cls == ObjectClass::kTable; }

// The area shared by two landmarks' footprint rectangles.
double FootprintOverlap(const Landmark& a, const Landmark& b) {
  auto rect = [](const Landmark& l) {
    return cv::RotatedRect(
        cv::Point2f(static_cast<float>(l.centroid.x), static_cast<float>(l.centroid.y)),
        cv::Size2f(static_cast<float>(l.length_m), static_cast<float>(l.width_m)),
        static_cast<float>(l.yaw_rad * 180.0 / M_PI));
  };
  std::vector<cv::Point2f> region;
  if (cv::rotatedRectangleIntersection(rect(a), rect(b), region) == cv::INTERSECT_NONE ||
      region.size() < 3) {
    return 0.0;
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(region, hull);
  return cv::contourArea(hull);
}
}  // namespace

int64_t SemanticMapper::Key(const Vec2& p) const {
  const int64_t x = static_cast<int64_t>(std::floor(p.x / params_.cell_m)) + kCellOffset;
  const int64_t y = static_cast<int64_t>(std::floor(p.y / params_.cell_m)) + kCellOffset;
  return (x << 21) | y;
}

Vec2 SemanticMapper::CellCentre(int64_t key) const {
  const int64_t x = (key >> 21) - kCellOffset;
  const int64_t y = (key & ((int64_t{1} << 21) - 1)) - kCellOffset;
  return {(static_cast<double>(x) + 0.5) * params_.cell_m,
          (static_cast<double>(y) + 0.5) * params_.cell_m};
}

double SemanticMapper::ExtentGate(ObjectClass cls) const {
  const Vec2 size = FurnitureSize(cls);
  return 0.5 * size.Norm() + params_.association_extent_margin_m;
}

ObjectClass SemanticMapper::Candidate::Label() const {
  return static_cast<ObjectClass>(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

void SemanticMapper::Integrate(const std::vector<SemanticObservation>& observations,
                               const Pose2& robot_pose) {
  const int frame = static_cast<int>(frames_++);
  for (const SemanticObservation& o : observations) {
    if (ObjectClassIsDynamic(o.cls) || o.points_base.empty()) continue;
    // Eq. 5: base frame -> map frame; binned into cells.
    std::unordered_set<int64_t> cells;
    Vec2 centroid;
    for (const Vec2& p : o.points_base) {
      const Vec2 m = robot_pose.Transform(p);
      cells.insert(Key(m));
      centroid = centroid + m;
    }
    centroid = centroid * (1.0 / static_cast<double>(o.points_base.size()));
    // The candidate this observation overlaps most: same class first, then any class.
    int best_same = -1, best_other = -1;
    const double own_extent_m = ExtentGate(o.cls);
    double overlap_same = 0, overlap_other = 0, nearest_same = params_.association_gate_m;
    int nearest_same_index = -1;
    for (size_t ci = 0; ci < candidates_.size(); ++ci) {
      const Candidate& c = candidates_[ci];
      const Vec2 cc = c.Centroid();
      const double d = (cc - centroid).Norm();
      // One object's observations and candidate lie within its class's extent of each other.
      if (d > std::max(own_extent_m, ExtentGate(c.Label()))) continue;
      int shared = 0;
      for (int64_t k : cells) shared += c.cells.count(k) ? 1 : 0;
      const double overlap = static_cast<double>(shared) / static_cast<double>(cells.size());
      const bool same = c.Label() == o.cls;
      if (same && overlap > overlap_same) {
        overlap_same = overlap;
        best_same = static_cast<int>(ci);
      }
      if (!same && overlap > overlap_other) {
        overlap_other = overlap;
        best_other = static_cast<int>(ci);
      }
      if (same && d < nearest_same) {
        nearest_same = d;
        nearest_same_index = static_cast<int>(ci);
      }
    }
    int target = -1;
    if (best_same >= 0 && overlap_same >= params_.min_overlap) {
      target = best_same;
    } else if (best_other >= 0 && overlap_other >= params_.confusion_overlap) {
      target = best_other;
    } else if (nearest_same_index >= 0) {
      target = nearest_same_index;
    } else {
      candidates_.emplace_back();
      target = static_cast<int>(candidates_.size()) - 1;
    }
    Candidate& c = candidates_[target];
    c.votes[static_cast<int>(o.cls)] += o.confidence;
    if (c.last_frame != frame) {
      ++c.observations;
      c.last_frame = frame;
    }
    c.evidence += std::min(
        1.0, static_cast<double>(o.points_base.size()) / std::max(1.0, params_.evidence_points));
    c.confidence_sum += o.confidence;
    const Vec2 to_robot = robot_pose.Position() - centroid;
    if (to_robot.Norm() > 1e-9) {
      c.view_sum = c.view_sum + to_robot * (1.0 / to_robot.Norm());
      ++c.views;
    }
    for (int64_t k : cells) {
      ++c.cells[k];
      c.sum = c.sum + CellCentre(k);
      ++c.hits;
    }
  }
}

LandmarkMap SemanticMapper::Build() const {
  std::vector<Landmark> kept;
  for (const Candidate& c : candidates_) {
    if (c.observations < params_.min_observations) continue;
    if (c.evidence < params_.min_evidence) continue;
    const double confidence = c.confidence_sum / static_cast<double>(c.observations);
    if (confidence < params_.min_mean_confidence) continue;
    // Footprint from the cells hit often enough (single hits are noise and mask bleed).
    std::vector<std::pair<int64_t, int>> cells(c.cells.begin(), c.cells.end());
    std::sort(cells.begin(), cells.end());  // a fixed order: same input, same bytes
    int most = 0;
    for (const auto& kv : cells) most = std::max(most, kv.second);
    const int threshold = std::max(
        params_.min_cell_hits, static_cast<int>(std::ceil(params_.min_cell_hit_fraction * most)));
    std::vector<cv::Point2f> pts;
    Vec2 sum;
    int64_t n = 0;
    for (const auto& [key, hits] : cells) {
      if (hits < threshold) continue;
      const Vec2 p = CellCentre(key);
      pts.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
      sum = sum + p * hits;
      n += hits;
    }
    if (pts.size() < 3) continue;
    Landmark l;
    l.id = -1;
    l.cls = c.Label();
    l.centroid = sum * (1.0 / static_cast<double>(n));
    const cv::RotatedRect r = cv::minAreaRect(pts);
    double len = r.size.width + params_.cell_m, wid = r.size.height + params_.cell_m;
    double yaw = r.angle * M_PI / 180.0;
    if (wid > len) {
      std::swap(len, wid);
      yaw += M_PI / 2;
    }
    if (params_.complete_footprints && c.views > 0) {
      std::vector<WeightedCell> weighted;
      for (const auto& [key, hits] : cells) {
        if (hits >= threshold) weighted.push_back({CellCentre(key), static_cast<double>(hits)});
      }
      FootprintFitParams fp = params_.completion;
      fp.cell_m = params_.cell_m;
      // Only a solid object hides its far part behind the faces the camera sees; under an open
      // one (legs and a top) the camera sees the top's underside across the footprint, and
      // evidence shorter than the footprint is centred on.
      const Vec2 view =
          SolidToTheFloor(l.cls) ? c.view_sum * (1.0 / static_cast<double>(c.views)) : Vec2{};
      const FootprintFit fit =
          FitStandardFootprint(weighted, FurnitureSize(l.cls), view, fp, SeenThrough(l.cls));
      if (fit.ok) {
        l.centroid = fit.centre;
        yaw = fit.yaw_rad;
        len = fit.length_m;
        wid = fit.width_m;
      }
    }
    l.yaw_rad = NormalizeAngle(std::remainder(yaw, M_PI));
    l.length_m = len;
    l.width_m = wid;
    l.observations = c.observations;
    l.confidence = std::min(1.0, confidence);
    kept.push_back(l);
  }
  // Suppress duplicates, strongest first (stable: ties keep the candidates' order).
  std::vector<size_t> order(kept.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return kept[a].observations > kept[b].observations; });
  std::vector<bool> dropped(kept.size(), false);
  for (size_t oi = 0; oi < order.size(); ++oi) {
    const Landmark& strong = kept[order[oi]];
    if (dropped[order[oi]]) continue;
    for (size_t oj = oi + 1; oj < order.size(); ++oj) {
      const Landmark& weak = kept[order[oj]];
      if ((weak.centroid - strong.centroid).Norm() < params_.duplicate_distance_m &&
          weak.observations <= params_.duplicate_ratio * strong.observations) {
        dropped[order[oj]] = true;
      }
      // Furniture never overlaps: a weaker footprint lying largely inside a stronger one is
      // a fragment of the same object (a face seen from elsewhere founded its own candidate
      // and was completed to the standard footprint too) or the same object twice.
      if (weak.cls == strong.cls && FootprintOverlap(weak, strong) >=
                                        params_.duplicate_overlap * weak.length_m * weak.width_m) {
        dropped[order[oj]] = true;
      }
      // The same object under the same label twice (seen from two sides, each view founding
      // a candidate before the other's cells overlapped it): the weaker's centre lies within
      // the stronger's footprint.
      if (weak.cls == strong.cls) {
        const Vec2 d = weak.centroid - strong.centroid;
        const double c = std::cos(strong.yaw_rad), s = std::sin(strong.yaw_rad);
        if (std::abs(c * d.x + s * d.y) <= 0.5 * strong.length_m &&
            std::abs(-s * d.x + c * d.y) <= 0.5 * strong.width_m) {
          dropped[order[oj]] = true;
        }
      }
    }
  }
  LandmarkMap map;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (!dropped[i]) map.Add(kept[i]);
  }
  return map;
}

}  // namespace semloc
