#include "localization/landmark_buckets.h"

#include <algorithm>
#include <cmath>

namespace semloc {

LandmarkBuckets::LandmarkBuckets(const std::vector<Landmark>& landmarks, double bucket_m)
    : bucket_m_(bucket_m) {
  if (landmarks.empty()) return;
  double max_x = landmarks.front().centroid.x, max_y = landmarks.front().centroid.y;
  min_x_ = max_x;
  min_y_ = max_y;
  for (const Landmark& l : landmarks) {
    min_x_ = std::min(min_x_, l.centroid.x);
    min_y_ = std::min(min_y_, l.centroid.y);
    max_x = std::max(max_x, l.centroid.x);
    max_y = std::max(max_y, l.centroid.y);
  }
  cols_ = static_cast<int>((max_x - min_x_) / bucket_m_) + 1;
  rows_ = static_cast<int>((max_y - min_y_) / bucket_m_) + 1;
  buckets_.resize(static_cast<size_t>(cols_) * static_cast<size_t>(rows_));
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const int cx = static_cast<int>((landmarks[i].centroid.x - min_x_) / bucket_m_);
    const int cy = static_cast<int>((landmarks[i].centroid.y - min_y_) / bucket_m_);
    buckets_[static_cast<size_t>(cy) * static_cast<size_t>(cols_) + static_cast<size_t>(cx)]
        .push_back(static_cast<int>(i));
  }
}

void LandmarkBuckets::Near(const Vec2& p, std::vector<int>* out) const {
  out->clear();
  if (buckets_.empty()) return;
  const int cx = static_cast<int>(std::floor((p.x - min_x_) / bucket_m_));
  const int cy = static_cast<int>(std::floor((p.y - min_y_) / bucket_m_));
  for (int by = std::max(0, cy - 1); by <= std::min(rows_ - 1, cy + 1); ++by) {
    for (int bx = std::max(0, cx - 1); bx <= std::min(cols_ - 1, cx + 1); ++bx) {
      const auto& b =
          buckets_[static_cast<size_t>(by) * static_cast<size_t>(cols_) + static_cast<size_t>(bx)];
      out->insert(out->end(), b.begin(), b.end());
    }
  }
}

}  // namespace semloc
