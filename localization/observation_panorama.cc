#include "localization/observation_panorama.h"

#include <algorithm>
#include <cmath>

namespace semloc {

namespace {

// `o` with its points moved by `t` (base frame at one pose -> another frame).
SemanticObservation Moved(const SemanticObservation& o, const Pose2& t) {
  SemanticObservation m = o;
  for (Vec2& p : m.points_base) p = t.Transform(p);
  SetObservationPoints(m, std::move(m.points_base));
  return m;
}

}  // namespace

void ObservationPanorama::Add(const std::vector<SemanticObservation>& frame, const Pose2& odom) {
  ++frames_;
  for (const SemanticObservation& o : frame) {
    SemanticObservation in_odom;
    if (o.points_base.empty()) {
      // Range and bearing only (a detector without points): one point where they put it.
      SemanticObservation point = o;
      point.points_base = {
          {o.range_m * std::cos(o.bearing_rad), o.range_m * std::sin(o.bearing_rad)}};
      in_odom = Moved(point, odom);
    } else {
      in_odom = Moved(o, odom);
    }
    auto same = std::find_if(objects_.begin(), objects_.end(), [&](const SemanticObservation& k) {
      return k.cls == in_odom.cls &&
             (k.centroid_base - in_odom.centroid_base).Norm() <= params_.merge_distance_m;
    });
    if (same == objects_.end()) {
      objects_.push_back(std::move(in_odom));
    } else if (in_odom.points_base.size() > same->points_base.size()) {
      in_odom.confidence = std::max(in_odom.confidence, same->confidence);
      *same = std::move(in_odom);
    } else {
      same->confidence = std::max(same->confidence, in_odom.confidence);
    }
  }
}

std::vector<SemanticObservation> ObservationPanorama::Observations(const Pose2& odom) const {
  const Pose2 to_base = InversePose(odom);
  std::vector<SemanticObservation> out;
  out.reserve(objects_.size());
  for (const SemanticObservation& k : objects_) out.push_back(Moved(k, to_base));
  return out;
}

}  // namespace semloc
