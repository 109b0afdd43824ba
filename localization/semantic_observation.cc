#include "localization/semantic_observation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

namespace semloc {

std::vector<size_t> DominantCluster(const std::vector<double>& values, double gap_m,
                                    double gap_fraction) {
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return values[a] < values[b]; });
  size_t best_begin = 0, best_len = 0, begin = 0;
  for (size_t i = 1; i <= order.size(); ++i) {
    const bool split = i == order.size() || values[order[i]] - values[order[i - 1]] >
                                                gap_m + gap_fraction * values[order[i - 1]];
    if (split) {
      if (i - begin > best_len) {
        best_len = i - begin;
        best_begin = begin;
      }
      begin = i;
    }
  }
  return {order.begin() + static_cast<long>(best_begin),
          order.begin() + static_cast<long>(best_begin + best_len)};
}

void SetObservationPoints(SemanticObservation& o, std::vector<Vec2> points_base) {
  o.points_base = std::move(points_base);
  if (o.points_base.empty()) return;
  Vec2 sum;
  double r_sum = 0;
  for (const Vec2& p : o.points_base) {
    sum = sum + p;
    r_sum += p.Norm();
  }
  const double n = static_cast<double>(o.points_base.size());
  o.centroid_base = sum * (1.0 / n);
  o.range_m = r_sum / n;                                             // Eq. 10
  o.bearing_rad = std::atan2(o.centroid_base.y, o.centroid_base.x);  // Eq. 9
}

std::vector<SemanticObservation> ExtractSemanticObservations(const RgbdFrame& f,
                                                             const SemanticObservationParams& p) {
  std::vector<SemanticObservation> out;
  const CameraIntrinsics& k = f.intrinsics;
  if (f.depth_mm.size() != static_cast<size_t>(k.width) * k.height ||
      f.instance_ids.size() != f.depth_mm.size()) {
    return out;
  }
  // Which detection each instance id belongs to.
  std::vector<int> detection_of;
  for (size_t i = 0; i < f.detections.size(); ++i) {
    const Detection& d = f.detections[i];
    if (d.confidence < p.min_confidence || ObjectClassIsDynamic(d.cls)) continue;
    if (detection_of.size() <= d.instance_id) detection_of.resize(d.instance_id + 1, -1);
    detection_of[d.instance_id] = static_cast<int>(i);
  }
  if (detection_of.empty()) return out;

  // Pixels of kept instances, grouped per detection (one pass over the image).
  std::vector<std::vector<cv::Point2f>> pixels(f.detections.size());
  const int stride = std::max(1, p.pixel_stride);
  for (int v = 0; v < k.height; v += stride) {
    for (int u = 0; u < k.width; u += stride) {
      const size_t i = static_cast<size_t>(v) * k.width + u;
      const uint16_t id = f.instance_ids[i];
      if (id == 0 || id >= detection_of.size() || detection_of[id] < 0 || f.depth_mm[i] == 0) {
        continue;
      }
      pixels[detection_of[id]].emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
  }
  const cv::Mat depth(k.height, k.width, CV_16UC1, const_cast<uint16_t*>(f.depth_mm.data()));
  const cv::Matx33f K(static_cast<float>(k.fx), 0.f, static_cast<float>(k.cx), 0.f,
                      static_cast<float>(k.fy), static_cast<float>(k.cy), 0.f, 0.f, 1.f);
  const double c = std::cos(f.mount.yaw_rad), s = std::sin(f.mount.yaw_rad);
  for (size_t di = 0; di < f.detections.size(); ++di) {
    if (pixels[di].size() < static_cast<size_t>(p.min_points)) continue;
    // Eq. 4: X = (u - cx) Z / fx, Y = (v - cy) Z / fy, Z = d / 1000 in the optical frame.
    cv::Mat points3d;
    cv::rgbd::depthTo3dSparse(depth, K, pixels[di], points3d);
    const auto* P = points3d.ptr<cv::Vec3f>();
    // Eq. 5 with the camera mount: optical z forward -> base x along the mount's yaw,
    // optical x right -> base -y, optical y down -> -z.
    std::vector<Vec2> base;
    std::vector<double> range;
    base.reserve(pixels[di].size());
    range.reserve(pixels[di].size());
    for (int i = 0; i < points3d.rows * points3d.cols; ++i) {
      const cv::Vec3f q = P[i];
      if (!(q[2] > 0)) continue;
      const double height = f.height_m - q[1];
      if (height > p.max_point_height_m || height < p.min_point_height_m) continue;
      const double fwd = q[2], left = -q[0];
      base.push_back({f.mount.x + c * fwd - s * left, f.mount.y + s * fwd + c * left});
      range.push_back(q[2]);  // depth along the optical axis: what bleed spreads along
    }
    const std::vector<size_t> keep =
        DominantCluster(range, p.cluster_gap_m, p.cluster_gap_fraction);
    if (keep.size() < static_cast<size_t>(p.min_points)) continue;
    SemanticObservation o;
    const Detection& d = f.detections[di];
    o.cls = d.cls;
    o.confidence = d.confidence;
    o.truth_object_index = d.truth_object_index;
    std::vector<Vec2> points;
    points.reserve(keep.size());
    for (size_t i : keep) points.push_back(base[i]);
    SetObservationPoints(o, std::move(points));
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace semloc
