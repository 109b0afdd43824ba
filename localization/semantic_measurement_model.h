// The semantic measurement model (issue 6, switch d): the likelihood of one frame's semantic
// observations (Eq. 8: range r, bearing theta, label) at a particle, against the map's
// landmark containers, in the manner of Probabilistic Robotics' feature-based models (6.6:
// range-bearing noise, unknown correspondence resolved by maximum likelihood, 6.6.3) with
// the two terms a real detector needs:
//
//   detection j   p(z_j | x) = (1 - c) max_L N(r_j - r^(L, x); sigma_r) N(theta_j - theta^(L,
//                 x); sigma_theta) + c / (r_max 2 fov_half)
//                 over the landmarks L of z_j's class, with theta^ = atan2(L - x) - yaw (Eq. 9),
//                 L the footprint's centroid or, for a footprint cut by the edge of the view
//                 or by the depth range, the centroid of its visible part (VisibleCentroid),
//                 and r^ half-way from the visible part's nearest point to L (the camera's
//                 points lie on the surfaces that face it); c is the clutter weight
//                 (false positives and confused labels), uniform over the field of view;
//   miss          each landmark that should be seen from x (in the field of view, within
//                 miss_range_m, line of sight free on the grid) and that no detection of its
//                 class explains: a factor 1 - p_detect.
//
// Log-likelihoods are returned relative to a frame of pure clutter (so a frame without
// detections adds only miss terms), and each detection's ratio is capped at max_log_ratio:
// the model sharpens the belief without collapsing it on a few detections (issue 6, f).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/landmark_buckets.h"
#include "localization/landmark_map.h"
#include "localization/particle_set.h"
#include "localization/semantic_observation.h"
#include "localization/semantic_params.h"

namespace semloc {

class SemanticMeasurementModel {
 public:
  SemanticMeasurementModel(std::shared_ptr<const LandmarkMap> landmarks,
                           std::shared_ptr<const AmclMap> map,
                           const SemanticMeasurementParams& params);

  // log p(z_j | x) - log p_clutter(z_j) for one detection, >= 0, capped at max_log_ratio
  // when `capped`. Without use_bearing only the range counts (a pose whose heading is unknown).
  double DetectionLogRatio(const SemanticObservation& z, const Pose2& x, bool use_bearing,
                           bool capped = true) const;
  // The largest value of a capped DetectionLogRatio (an exact match with bearing).
  double MaxDetectionLogRatio() const;
  // Detections whose log-likelihood ratio at x (range and bearing) is at least min_log_ratio:
  // how many landmarks pin the pose down.
  int SupportingDetections(std::span<const SemanticObservation> frame, const Pose2& x,
                           double min_log_ratio) const;
  // The sum over the frame's detections and the miss terms at x. The second form reuses
  // *near_buffer for the landmarks near x (no allocation in a caller's loop over poses).
  double FrameLogLikelihood(std::span<const SemanticObservation> frame, const Pose2& x) const;
  double FrameLogLikelihood(std::span<const SemanticObservation> frame, const Pose2& x,
                            std::vector<int>* near_buffer) const;
  // Adds FrameLogLikelihood of every particle to log_likelihood[i].
  void AddLogLikelihoods(std::span<const SemanticObservation> frame, const ParticleSet& particles,
                         std::span<float> log_likelihood) const;

  // Whether the straight line from `from` to the landmark, up to its near side, crosses no
  // occupied cell of the grid.
  bool LineOfSightFree(const Vec2& from, const Landmark& l) const;
  // The range the camera would report for landmark l seen from a point at distance d from
  // its centroid, when the view is not known (the rings of the landmark proposal, a pose
  // without heading): d less range_offset_fraction of the footprint's smaller side.
  double ExpectedRange(const Landmark& l, double d) const;
  // Where the camera at pose x sees landmark l, in x's base frame: its footprint centroid, or,
  // when the footprint straddles an edge of the field of view, the centroid of the part
  // inside (the visible points' bearing then follows the visible part, not the whole object:
  // a bed seen close up at the image's edge), or by the camera's maximum depth
  // (max_range_m, along its axis: a sofa whose far end lies beyond it is seen by its near
  // end). Occlusion by other objects is not modelled. cos_yaw, sin_yaw: of x.yaw_rad. For an
  // observation seen at another heading (SemanticObservation::view_yaw_rad), x's yaw is the
  // camera's axis then: the detection and frame likelihoods pass x turned by view_yaw_rad.
  Vec2 VisibleCentroid(const Landmark& l, const Pose2& x, double cos_yaw, double sin_yaw) const;
  // The visible part's centroid (VisibleCentroid) and its distance from the camera (the
  // nearest point of that part; 0 when the camera stands over it). The part is also cut
  // by the camera's minimum depth (min_range_m), nearer than which it returns no points.
  struct VisiblePart {
    Vec2 centroid;
    double nearest_m = 0.0;
  };
  VisiblePart Visible(const Landmark& l, const Pose2& x, double cos_yaw, double sin_yaw) const;
  // The range the camera reports for the visible part v of a landmark: between its nearest
  // point and its centroid (visible_depth_fraction of the way).
  double ExpectedRange(const VisiblePart& v) const;

  const SemanticMeasurementParams& params() const { return params_; }
  const LandmarkMap& landmarks() const { return *landmarks_; }

 private:
  std::shared_ptr<const LandmarkMap> landmarks_;
  std::shared_ptr<const AmclMap> map_;
  SemanticMeasurementParams params_;
  std::vector<Landmark> all_;         // every landmark, by class then id
  LandmarkBuckets buckets_;           // of max(max_range_m, miss_range_m)
  double log_clutter_density_ = 0.0;  // log (c / (r_max 2 fov_half))
  double log_gauss_norm_ = 0.0;       // log (1 / (2 pi sigma_r sigma_theta))
};

}  // namespace semloc
