// A uniform grid of buckets over landmark centroids, for "the landmarks near a point" without
// a pass over the whole map: the candidates of a query are those in the 3 x 3 buckets around
// it, so every landmark within bucket_m of the point is among them.
#pragma once

#include <vector>

#include "localization/landmark_map.h"
#include "worlds/geometry.h"

namespace semloc {

class LandmarkBuckets {
 public:
  LandmarkBuckets() = default;
  // Indices refer to `landmarks`; bucket_m > 0.
  LandmarkBuckets(const std::vector<Landmark>& landmarks, double bucket_m);

  // Indices of the landmarks in the 3 x 3 buckets around p, into *out (cleared first).
  void Near(const Vec2& p, std::vector<int>* out) const;

 private:
  double bucket_m_ = 1.0;
  double min_x_ = 0.0, min_y_ = 0.0;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> buckets_;
};

}  // namespace semloc
