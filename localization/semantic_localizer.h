// Semantic-landmark global localization wired into AMCL: `semantic` (the paper's Algorithm 2
// for the initial belief, then plain AMCL) and `semantic+` (switches a-f of issue 6, and g). It
// consumes semantic observations (one frame's SemanticObservations), never a simulator:
// whoever owns the camera hands it a source that returns the current frame's observations.
//
//   Initialize     Algorithm 2 on the first frame (semantic_initialization.h), with the
//                  proposal's switches a-c.
//   every update   (only when d, e or f is on) the source is asked for the current frame
//                  inside the filter's reweighting, so a frame is taken exactly when the
//                  filter updates:
//                  (d) its semantic log-likelihood, centred on its marginal under the prior,
//                  joins the laser's (Amcl's extra model);
//                  (e) Augmented MCL's injected poses come from its landmark proposal;
//   after update   (g) AfterUpdate: a belief that started uniform gets its landmark part
//                  from the first frame with a pair;
//                  (f) AfterUpdate: twins of the estimate (poses the frame's observations fit
//                  as well as the estimate, with at least two detections pinning each down,
//                  more than twin_separation_m away) are remembered as map transforms from
//                  the estimate. A twin the belief does not hold gets twin_share of the
//                  particles, so a belief that resampling collapsed onto one of several
//                  identical places becomes multimodal again and the next laser and semantic
//                  update, not chance, decides between them; a twin the updates kill three
//                  times in a row has been told apart and is forgotten. While a twin
//                  survives, Max_weight stays below the convergence threshold
//                  (convergence.h, the one definition, unchanged). Seeding replaces the
//                  belief, which restarts Augmented MCL's averages (Amcl::SetParticles).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "localization/amcl_filter.h"
#include "localization/landmark_map.h"
#include "localization/landmark_ring_proposal.h"
#include "localization/semantic_initialization.h"
#include "localization/semantic_observation.h"
#include "localization/semantic_params.h"

namespace semloc {

// Returns the semantic observations of a frame taken now.
using ObservationSource = std::function<std::vector<SemanticObservation>()>;

struct SemanticLocalizerStats {
  int landmark_particles = 0;  // N of the initial belief
  bool fallback_uniform = false;
  int frames = 0;                   // frames used after initialisation
  int twins_seeded = 0;             // (f) twin hypotheses re-seeded
  int late_landmark_iteration = 0;  // (g) the filter update that added the landmark part
};

class SemanticLocalizer {
 public:
  // `params` must pass CheckSemanticParams.
  SemanticLocalizer(std::shared_ptr<const LandmarkMap> landmarks,
                    std::shared_ptr<const AmclMap> map, const SemanticParams& params,
                    uint64_t seed);
  SemanticLocalizer(const SemanticLocalizer&) = delete;
  SemanticLocalizer& operator=(const SemanticLocalizer&) = delete;

  // Algorithm 2: replaces the belief of `filter` (max_particles poses) from `frame`.
  void Initialize(Amcl& filter, const std::vector<SemanticObservation>& frame);
  // Installs the per-update hooks (d, e) on `filter`; `source` is called once per filter
  // update. The localizer must outlive the filter's updates.
  void Attach(Amcl& filter, ObservationSource source);
  // (g) and (f) after each filter update (nothing unless late_landmark_part or
  // ambiguity_guard is on).
  void AfterUpdate(Amcl& filter);

  bool NeedsFramesEveryUpdate() const;
  const SemanticParams& params() const { return params_; }
  const LandmarkRingProposal& proposal() const { return proposal_; }
  const SemanticLocalizerStats& stats() const { return stats_; }

 private:
  void AddLateLandmarkPart(Amcl& filter);
  void GuardTwins(Amcl& filter);
  // Adds the twins of the estimate that the current frame reveals to twins_.
  void FindTwins(const Pose2& estimate);

  // (f) a twin of the estimate: the map transform taking the estimate to it (identical
  // rooms are copies of each other under one rigid transform, which holds as the robot
  // moves), and how many times in a row it was seeded and then killed.
  struct TwinTransform {
    Pose2 transform;
    int strikes = 0;
  };
  std::vector<TwinTransform> twins_;

  std::shared_ptr<const AmclMap> map_;
  SemanticParams params_;
  LandmarkRingProposal proposal_;
  Rng rng_;  // initialisation and twin search
  ObservationSource source_;
  bool landmark_part_missing_ = false;  // (g): the initial belief fell back to uniform
  std::vector<float> semantic_ll_;      // (d) one frame's log-likelihoods (reused)
  SemanticLocalizerStats stats_;
};

}  // namespace semloc
