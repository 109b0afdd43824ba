// Fuses semantic observations over many frames into landmarks (the paper's sections 3.3-3.4).
//
// Each observation's floor points go to the map frame with the robot's pose (Eq. 5) and are
// binned into 5 cm cells. An observation joins the candidate of its class whose cells it
// overlaps most (or, failing that, whose centroid lies within the gate); a label that
// contradicts a strongly overlapping candidate of another class is a confusion of the
// detector and votes there instead of founding a new landmark. A candidate's landmark is
// the union of its cells: centroid, and footprint by OpenCV's minimum-area rectangle. Dynamic
// classes never enter; candidates seen in fewer than min_observations frames are pruned.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

#include "localization/landmark_map.h"
#include "localization/semantic_observation.h"

namespace semloc {

struct SemanticMapperParams {
  double cell_m = 0.05;              // point binning (the grid map's resolution)
  double association_gate_m = 0.6;   // centroid distance when cells do not overlap
  double min_overlap = 0.2;          // fraction of an observation's cells on a candidate
  double confusion_overlap = 0.5;    // cross-class overlap that counts as a label confusion
  int min_observations = 3;          // frames; fewer is pruned as a false positive
  double min_mean_confidence = 0.5;  // Mask R-CNN's usual score threshold
  int min_cell_hits = 2;             // cells hit fewer times are dropped from footprints
  // ... and so are cells hit less than this fraction of the candidate's most-hit cell: mask
  // bleed and depth noise scatter differently in every frame, the object stays put.
  double min_cell_hit_fraction = 0.25;
  // Two landmarks closer than this are one object seen under two labels (a detector's
  // class confusion that happened often enough to survive pruning) when the weaker has at
  // most duplicate_ratio of the stronger's observations: the weaker is dropped.
  double duplicate_distance_m = 0.3;
  double duplicate_ratio = 0.5;
};

class SemanticMapper {
 public:
  explicit SemanticMapper(const SemanticMapperParams& params = {}) : params_(params) {}

  // Adds the observations of one frame taken at robot_pose (map frame).
  void Integrate(const std::vector<SemanticObservation>& observations, const Pose2& robot_pose);
  // The landmarks that survive pruning.
  LandmarkMap Build() const;
  size_t CandidateCount() const { return candidates_.size(); }
  int64_t Frames() const { return frames_; }

 private:
  struct Candidate {
    std::array<double, kObjectClassCount> votes{};  // confidence-weighted label votes
    std::unordered_map<int64_t, int> cells;         // cell key -> hits
    Vec2 sum;                                       // of hit cell centres (with multiplicity)
    int64_t hits = 0;
    int observations = 0;
    double confidence_sum = 0.0;
    int last_frame = -1;
    Vec2 Centroid() const { return hits ? sum * (1.0 / static_cast<double>(hits)) : Vec2{}; }
    ObjectClass Label() const;
  };

  int64_t Key(const Vec2& p) const;
  Vec2 CellCentre(int64_t key) const;

  SemanticMapperParams params_;
  std::vector<Candidate> candidates_;
  int64_t frames_ = 0;
};

}  // namespace semloc
