// Semantic-landmark global localization wired into AMCL: `semantic` (the paper's Algorithm 2
// for the initial belief, then plain AMCL) and `semantic+` (switches a-f of issue 6, g and h). It
// consumes semantic observations (one frame's SemanticObservations), never a simulator:
// whoever owns the camera hands it a source that returns the current frame's observations.
//
//   Initialize     Algorithm 2 on the first frame (semantic_initialization.h), with the
//                  proposal's switches a-c; (h) the same frame then weighs the initial
//                  belief through d's measurement model (Amcl::WeighInitialBelief), so the
//                  uniform part and the rings about look-alike landmarks that the frame does
//                  not fit start light instead of equal.
//   every update   (only when d, e or f is on) the source is asked for the current frame
//                  inside the filter's reweighting, so a frame is taken exactly when the
//                  filter updates:
//                  (d) its semantic log-likelihood, centred on its marginal under the prior,
//                  joins the laser's (Amcl's extra model);
//                  (e) Augmented MCL's injected poses come from its landmark proposal;
//   after update   (g) AfterUpdate: a belief that started uniform gets its landmark part
//                  from the first frame with a pair;
//                  (f) AfterUpdate: honesty under ambiguity. The twins of the estimate x
//                  are the poses T x for the map's landmark symmetries T that hold at x
//                  (landmark_symmetry.h: the landmarks around x and around T x are copies
//                  of each other), more than twin_separation_m away. Each twin is a
//                  hypothesis beside the particle filter, carried rigidly with the
//                  estimate: every update adds to its log odds against the estimate the
//                  difference of the laser's and the semantic frame's log-likelihoods at
//                  the two poses (each refined by a local search, so that an error of T
//                  or of the map is not counted as evidence; the laser only on beams that
//                  end on cells the map knows at both poses: a corner one tour left
//                  unobserved in one room is no evidence). The estimate's posterior among
//                  its twins, 1 / (1 + sum_k exp(log odds_k)), scales Max_weight
//                  (ReportedMaxWeight), so convergence (convergence.h, the one definition)
//                  waits until the updates have told every twin apart
//                  (log odds < -twin_told_apart_log_ratio). A twin that becomes likelier
//                  than the estimate, and than every other twin, by twin_switch_log_ratio
//                  takes the belief: the particles are moved by T and the estimate becomes
//                  a twin (several copies the updates prefer alike keep it where it is).
//                  Rivals: the other particle clusters of at least rival_min_weight when
//                  the guard starts (or appearing later) join the twins, their prior log
//                  odds the clusters' weight ratio and their pose their own refined fit,
//                  so a place the filter was unsure of (the far end of a corridor, a room
//                  turned by 90 degrees) is not forgotten when resampling thins it out.
//                  A twin opened after the guard started (the robot walked out of a room
//                  into a corridor that has copies) starts from the evidence of the last
//                  twin_history_updates updates replayed at its images of the past
//                  estimates, not from even odds.
//                  Grid twins (grid_twins): the same for the occupancy grid's right-angle
//                  symmetries that hold at x (grid_symmetry.h: the walls a lidar sees
//                  within its range are copies both ways, and not of a featureless stretch),
//                  so a bare corridor that is its own image turned by 180 degrees is not
//                  taken for told apart.
//                  Free space (twin_free_space_*): the likelihood field never sees a wall
//                  that one of the two places has where the other's beams went (a corridor
//                  junction that lacks the wall closing the estimate's), so each update also
//                  counts the beams sent through walls at the two refined poses
//                  (free_space_evidence.h); when one pose sends (almost) none and the other
//                  many, the clean one gains a fixed log ratio.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "localization/amcl_filter.h"
#include "localization/grid_symmetry.h"
#include "localization/landmark_map.h"
#include "localization/landmark_ring_proposal.h"
#include "localization/landmark_symmetry.h"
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
  int twins_found = 0;              // (f) twin hypotheses opened
  int twins_told_apart = 0;         // (f) closed by the evidence
  int twin_switches = 0;            // (f) the belief moved to a twin
  int grid_twins = 0;               // (f) of twins_found: from the grid's symmetries
  int late_landmark_iteration = 0;  // (g) the filter update that added the landmark part
};

class SemanticLocalizer {
 public:
  // `params` must pass CheckSemanticParams.
  // `symmetries`: the landmark map's (f), found once per map and shared by every trial on
  // it; when null and ambiguity_guard is on, found here. `grid_symmetries` likewise, for
  // grid_twins.
  SemanticLocalizer(std::shared_ptr<const LandmarkMap> landmarks,
                    std::shared_ptr<const AmclMap> map, const SemanticParams& params, uint64_t seed,
                    std::shared_ptr<const LandmarkSymmetries> symmetries = nullptr,
                    std::shared_ptr<const GridSymmetries> grid_symmetries = nullptr);
  SemanticLocalizer(const SemanticLocalizer&) = delete;
  SemanticLocalizer& operator=(const SemanticLocalizer&) = delete;

  // Algorithm 2: replaces the belief of `filter` (max_particles poses) from `frame`.
  void Initialize(Amcl& filter, const std::vector<SemanticObservation>& frame);
  // Installs the per-update hooks (d, e, i) on `filter`; `source` is called once per filter
  // update. The localizer must outlive the filter's updates. An empty source removes them.
  void Attach(Amcl& filter, ObservationSource source);
  // (g) and (f) after each filter update (nothing unless late_landmark_part or
  // ambiguity_guard is on).
  void AfterUpdate(Amcl& filter);
  // The particle cluster reported as the estimate: the filter's heaviest, or with
  // estimate_hysteresis the one at the place reported at the last update while no other
  // outweighs it by twin_switch_log_ratio.
  const ParticleCluster& ReportedCluster(const Amcl& filter) const;
  // The weight of ReportedCluster times the estimate's posterior among its open twins (f);
  // the filter's own Max_weight when no twin is open and the estimate is the heaviest.
  double ReportedMaxWeight(const Amcl& filter) const;
  // (f) how many twins are open (not yet told apart).
  int open_twins() const { return static_cast<int>(twins_.size()); }
  // Detections in the frame the last filter update weighed (d, e, f); 0 once AfterUpdate ran,
  // and always 0 for a method that takes no frame at every update.
  int frame_detections() const { return frame_detections_; }
  // (f) the twins of `estimate` not yet told apart.
  std::vector<Pose2> TwinPoses(const Pose2& estimate) const;

  bool NeedsFramesEveryUpdate() const;
  const SemanticParams& params() const { return params_; }
  const LandmarkRingProposal& proposal() const { return proposal_; }
  const SemanticLocalizerStats& stats() const { return stats_; }

 private:
  void AddLateLandmarkPart(Amcl& filter);
  void GuardTwins(Amcl& filter);
  // Opens the twins of `estimate` that no open or closed hypothesis covers.
  void OpenTwins(const Pose2& estimate);
  // Opens the rival clusters of `filter` (rival_min_weight) that no hypothesis covers.
  void OpenRivals(const Amcl& filter, const Pose2& estimate);
  // Whether transform t puts the estimate within twin_separation_m of a hypothesis in `list`.
  bool Covered(const std::vector<Pose2>& list, const Pose2& t, const Pose2& estimate) const;
  // One update's evidence: its laser beams and camera frame.
  struct Evidence {
    const ScanBeams* beams = nullptr;
    std::span<const SemanticObservation> frame;
  };
  Evidence CurrentEvidence(const Amcl& filter) const {
    return {&filter.last_beams(), proposal_.observations()};
  }
  // The beams of `e` that end on known map cells at both x and y.
  void CommonBeams(const Evidence& e, const Pose2& x, const Pose2& y);
  // The laser (on those beams, the filter's model `p`) and semantic log-likelihood of `e` at x.
  double LogLikelihoodOnCommonBeams(const AmclParams& p, const Evidence& e, const Pose2& x) const;
  // x moved to the best pose (on the common beams) within about 0.3 m and 0.12 rad of it.
  Pose2 Refine(const AmclParams& p, const Evidence& e, const Pose2& x) const;
  // The log odds that `e` gives twin pose y against estimate x, each refined (y's refined
  // pose into y_fit when given), with the free-space evidence at the refined poses; an
  // impossible y (no free map cell near it) is told apart.
  double EvidenceLogOdds(const AmclParams& p, const Evidence& e, const Pose2& x, const Pose2& y,
                         Pose2* y_fit = nullptr);
  bool NearFreeCell(const Vec2& p) const;
  // The free-space evidence of `e` for y against x (twin_free_space_*), bounded.
  double FreeSpaceLogOdds(const Evidence& e, const Pose2& x, const Pose2& y) const;
  // A twin opened now has missed the updates before: their evidence (kept in history_) for
  // the transform t, with the twin's past poses t applied to the past estimates.
  double ReplayLogOdds(const AmclParams& p, const Pose2& t);
  void RememberUpdate(const Amcl& filter, const Pose2& estimate);

  // (f) a twin: the map transform taking the estimate to it (identical rooms are copies of
  // each other under one rigid transform, which holds as the robot moves; fixed from the
  // landmarks) and its log odds.
  // A rival (a particle cluster the filter held beside the estimate, not a map symmetry)
  // has no exact transform: it follows its own refined fit.
  struct TwinHypothesis {
    Pose2 transform;
    double log_odds = 0.0;
    bool rival = false;
  };
  std::shared_ptr<const LandmarkSymmetries> symmetries_;
  std::shared_ptr<const GridSymmetries> grid_symmetries_;
  std::vector<TwinHypothesis> twins_;
  std::vector<uint32_t> common_beams_;
  mutable std::vector<int> near_landmarks_;  // scratch of the frame likelihood in Refine
  std::vector<Pose2> told_apart_;            // transforms of the closed hypotheses
  // The last twin_history_updates updates of the tracked estimate (cleared when it jumps).
  struct PastUpdate {
    Pose2 estimate;
    ScanBeams beams;
    std::vector<SemanticObservation> frame;  // without the points
  };
  std::deque<PastUpdate> history_;
  bool tracking_ = false;
  Pose2 last_estimate_;
  std::optional<Pose2> reported_estimate_;  // ReportedCluster's mean at the last update

  std::shared_ptr<const AmclMap> map_;
  SemanticParams params_;
  LandmarkRingProposal proposal_;
  Rng rng_;  // initialisation and twin search
  ObservationSource source_;
  bool landmark_part_missing_ = false;  // (g): the initial belief fell back to uniform
  int frame_detections_ = 0;
  std::vector<float> semantic_ll_;  // (d) one frame's log-likelihoods (reused)
  SemanticLocalizerStats stats_;
};

}  // namespace semloc
