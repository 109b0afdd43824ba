#include "localization/landmark_metrics.h"

#include <algorithm>
#include <array>
#include <tuple>

namespace semloc {

namespace {
Vec2 FootprintCentre(const WorldObject& o) {
  const Polygon fp = ObjectFootprint(o);
  return (fp[0] + fp[2]) * 0.5;
}
}  // namespace

LandmarkMetrics EvaluateLandmarks(const LandmarkMap& map, const World& world,
                                  double match_radius_m) {
  LandmarkMetrics m;
  const std::vector<Landmark> lms = map.All();
  m.count = static_cast<int>(lms.size());
  std::vector<size_t> statics;
  for (size_t i = 0; i < world.objects.size(); ++i) {
    if (!world.objects[i].dynamic) statics.push_back(i);
  }
  m.static_objects = static_cast<int>(statics.size());
  std::vector<Vec2> centres(world.objects.size());
  for (size_t i = 0; i < world.objects.size(); ++i) centres[i] = FootprintCentre(world.objects[i]);

  std::vector<std::tuple<double, size_t, size_t>> pairs;  // distance, landmark, object
  int same_class_nearest = 0;
  for (size_t li = 0; li < lms.size(); ++li) {
    const Landmark& l = lms[li];
    double nearest = 1e300;
    bool nearest_same = false, near_static = false, near_dynamic = false;
    for (size_t oi = 0; oi < world.objects.size(); ++oi) {
      const WorldObject& o = world.objects[oi];
      const double d = (centres[oi] - l.centroid).Norm();
      if (o.dynamic) {
        // A person anywhere along its walk.
        for (const Vec2& w : o.waypoints)
          near_dynamic = near_dynamic || (w - l.centroid).Norm() < 1.0;
        near_dynamic = near_dynamic || d < match_radius_m;
        continue;
      }
      near_static = near_static || d < match_radius_m;
      if (d < nearest) {
        nearest = d;
        nearest_same = o.cls == l.cls;
      }
      if (o.cls == l.cls && d < match_radius_m) pairs.emplace_back(d, li, oi);
    }
    same_class_nearest += nearest_same;
    if (ObjectClassIsDynamic(l.cls) || (near_dynamic && !near_static)) ++m.dynamic_in_map;
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> lm_used(lms.size(), false), obj_used(world.objects.size(), false);
  std::vector<double> errors;
  std::array<std::vector<double>, kObjectClassCount> class_errors;
  for (const auto& [d, li, oi] : pairs) {
    if (lm_used[li] || obj_used[oi]) continue;
    lm_used[li] = obj_used[oi] = true;
    errors.push_back(d);
    class_errors[static_cast<int>(lms[li].cls)].push_back(d);
  }
  std::array<int, kObjectClassCount> class_objects{}, class_landmarks{};
  for (size_t oi : statics) ++class_objects[static_cast<int>(world.objects[oi].cls)];
  for (const Landmark& l : lms) ++class_landmarks[static_cast<int>(l.cls)];
  for (int c = 0; c < kObjectClassCount; ++c) {
    if (class_objects[c] == 0 && class_landmarks[c] == 0) continue;
    ClassLandmarkMetrics cm;
    cm.cls = static_cast<ObjectClass>(c);
    cm.static_objects = class_objects[c];
    cm.count = class_landmarks[c];
    std::vector<double>& e = class_errors[c];
    cm.matched = static_cast<int>(e.size());
    cm.recall = cm.static_objects ? static_cast<double>(cm.matched) / cm.static_objects : 1.0;
    cm.precision = cm.count ? static_cast<double>(cm.matched) / cm.count : 1.0;
    if (!e.empty()) {
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      cm.median_centroid_error_m = e[e.size() / 2];
    }
    m.per_class.push_back(cm);
  }
  m.matched = static_cast<int>(errors.size());
  m.recall = statics.empty() ? 1.0 : static_cast<double>(m.matched) / statics.size();
  m.precision = lms.empty() ? 1.0 : static_cast<double>(m.matched) / lms.size();
  m.class_accuracy = lms.empty() ? 1.0 : static_cast<double>(same_class_nearest) / lms.size();
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    m.median_centroid_error_m = errors[errors.size() / 2];
  }
  return m;
}

}  // namespace semloc
