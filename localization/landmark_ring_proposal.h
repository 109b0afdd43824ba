// The landmark proposal p(x_t | C_t^i, label_j, m) (the paper's Eq. 11): given one frame's
// semantic observations (Eq. 8: range r, bearing theta, label), the robot lies on a ring of
// radius r around some map landmark of the same label. A pair is one observation with one
// same-label landmark; a pose of a pair is drawn on its ring at radius r + delta, delta ~
// N(0, sigma) truncated to (-3 sigma, 3 sigma) (Eq. 12), heading uniform (Algorithm 2, lines
// 6-12). The semantic+ switches refine a draw:
//   (a) heading from the bearing: the landmark must appear at bearing theta, so yaw =
//       atan2(y_l - y, x_l - x) - theta (Eq. 9 solved for the heading), plus noise;
//   (b) agreement: agreement_candidates draws, half on the pair's ring and half where it
//       meets the ring of another observation's pair (ring intersection), one kept in
//       proportion to the likelihood of the frame's other observations there (sampling
//       importance resampling, uncapped likelihood ratios);
//   (c) a draw off the free space, within clearance_m of an obstacle, or with the landmark's
//       line of sight crossing an occupied cell is drawn again (max_rejections tries).
// Observations of dynamic classes and of labels the map does not hold make no pair.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "localization/amcl_map.h"
#include "localization/landmark_map.h"
#include "localization/semantic_measurement_model.h"
#include "localization/semantic_observation.h"
#include "localization/semantic_params.h"
#include "worlds/random.h"

namespace semloc {

class LandmarkRingProposal {
 public:
  LandmarkRingProposal(std::shared_ptr<const LandmarkMap> landmarks,
                       std::shared_ptr<const AmclMap> map, const SemanticParams& params);

  // The frame the proposal samples from; replaces the previous one.
  void SetObservations(std::span<const SemanticObservation> frame);
  const std::vector<SemanticObservation>& observations() const { return frame_; }

  // (observation, landmark) pairs; none means the frame says nothing about the pose.
  size_t PairCount() const { return pairs_.size(); }
  bool empty() const { return pairs_.empty(); }

  // One pose of pair `pair` (Algorithm 2, lines 6-13), or nothing when (c) rejected every try.
  std::optional<Pose2> SamplePair(size_t pair, Rng& rng) const;
  // One pose of a uniformly chosen pair (for Augmented MCL's injection, switch e); a uniform
  // free pose when there is no pair or every try was rejected.
  Pose2 Sample(Rng& rng) const;

  const SemanticMeasurementModel& model() const { return model_; }

 private:
  struct Pair {
    int observation;    // index into frame_
    Landmark landmark;  // of the observation's label
  };
  // One ring draw of the pair, before (b) and (c).
  Pose2 RingDraw(const Pair& pair, Rng& rng) const;
  bool Acceptable(const Pose2& pose, const Landmark& l) const;
  // A ring radius of observation z about landmark l: r (+ the visible-surface offset unless
  // paper_ring) + delta (Eq. 12).
  double RingRadius(const SemanticObservation& z, const Landmark& l, Rng& rng) const;
  // (b) a point where the pair's ring meets the ring of another observation's pair.
  std::optional<Pose2> IntersectionDraw(const Pair& pair, Rng& rng) const;
  // Sum over the frame's other observations of their log-likelihood ratio at pose (b).
  double AgreementLogWeight(const Pose2& pose, int except) const;

  std::shared_ptr<const LandmarkMap> landmarks_;
  std::shared_ptr<const AmclMap> map_;
  SemanticParams params_;
  SemanticMeasurementModel model_;
  std::vector<SemanticObservation> frame_;
  std::vector<Pair> pairs_;
};

}  // namespace semloc
