// The rigid self-similarities of a landmark map: transforms T (a rotation and a translation of
// the map frame) that carry the landmarks around one place onto landmarks of the same classes
// around another, as between two identically furnished rooms of a hotel. They are the twins
// of issue 6 (f): where T holds at the robot's estimate x, the pose T x is a place the
// camera's observations cannot tell from x, and only the lidar and the robot's motion can.
//
// Found once per map, from the landmarks alone (the grid is too noisy a witness, see
// notes/semantic_results.md): every pair of same-class landmarks (a, b) and every second pair
// (a2, b2) of same-class neighbours at equal distance |a2 - a| = |b2 - b| propose the T that
// maps a to b and the direction a -> a2 onto b -> b2. A proposal is kept when it maps at
// least min_matched of the landmarks within verify_radius_m of a, and min_matched_fraction
// of them, onto same-class landmarks within match_tolerance_m, and is then refitted to all
// matched pairs (2-D Procrustes: the rotation from the cross-covariance of the centred
// pairs, Umeyama 1991 without scale). Proposals that agree with a kept one are dropped.
//
// T holds at a point p (HoldsAt) when the same test passes for the landmarks within
// verify_radius_m of p, and for those around T p under the inverse: the neighbourhood is a
// copy both ways, so a room with one extra object has no twin.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "localization/landmark_buckets.h"
#include "localization/landmark_map.h"
#include "worlds/geometry.h"

namespace semloc {

struct LandmarkSymmetryParams {
  // Twice the median landmark centroid error of a scan-matched map (0.07-0.19 m, README).
  double match_tolerance_m = 0.4;
  // Second landmarks of a proposal: far enough to fix the rotation to ~0.1 rad, near enough
  // to lie in the same room.
  double min_pair_distance_m = 1.0;
  double max_pair_distance_m = 4.0;
  // The neighbourhood that must be a copy: the TurtleBot3 lidar's 3.5 m range.
  double verify_radius_m = 3.5;
  int min_matched = 2;
  double min_matched_fraction = 0.7;
  // Two transforms are the same when they rotate alike and move a point alike.
  double duplicate_m = 0.3;
  double duplicate_rad = 0.1;
};

class LandmarkSymmetries {
 public:
  LandmarkSymmetries(const LandmarkMap& landmarks, const LandmarkSymmetryParams& params = {});

  // Each T as a pose: T.Compose(x) is the twin of x.
  const std::vector<Pose2>& transforms() const { return transforms_; }
  // Whether transform t (any rigid transform, not only one of transforms()) maps the
  // landmarks around p onto same-class landmarks around t p, and back.
  bool HoldsAt(const Pose2& t, const Vec2& p) const;
  // When t holds at p: t refitted to the landmark pairs around p (one transform found
  // elsewhere in the building, e.g. the shift between two rooms in a row, fits best where it
  // was found); otherwise nothing.
  std::optional<Pose2> FitAt(const Pose2& t, const Vec2& p) const;

 private:
  // Landmarks within verify_radius_m of p that t maps within match_tolerance_m of a landmark
  // of their class, and how many there are in all; matched pairs into *pairs when not null.
  void CountMatched(const Pose2& t, const Vec2& p, int* matched, int* total,
                    std::vector<std::pair<Vec2, Vec2>>* pairs) const;
  bool Accepts(int matched, int total) const;
  bool Known(const Pose2& t, const Vec2& anchor) const;

  LandmarkSymmetryParams params_;
  std::vector<Landmark> all_;
  std::vector<Pose2> transforms_;
  LandmarkBuckets buckets_;  // of max(verify_radius_m, match_tolerance_m)
};

}  // namespace semloc
