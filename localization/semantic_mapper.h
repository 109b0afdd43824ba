// Fuses semantic observations over many frames into landmarks (the paper's sections 3.3-3.4).
//
// Each observation's floor points go to the map frame with the robot's pose (Eq. 5) and are
// binned into 5 cm cells. An observation joins the candidate of its class whose cells it
// overlaps most (or, failing that, whose centroid lies within the gate); a label that
// contradicts a strongly overlapping candidate of another class is a confusion of the
// detector and votes there instead of founding a new landmark. A candidate's landmark is
// the union of its cells: centroid, and footprint by OpenCV's minimum-area rectangle. Dynamic
// classes never enter; candidates seen in fewer than min_observations frames are pruned. An
// object seen from one side only gets its class's standard footprint on the far side (see
// complete_footprints).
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
  // Frames; fewer is pruned as a false positive. Chosen: 3 kept 13 of the 40-room hotel's 30
  // spurious landmarks (ground-truth poses; precision 0.866 against 0.919, recall 0.965 both).
  int min_observations = 5;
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
  // Footprint completion: an object seen from one side only (a bed or wardrobe against a
  // wall, whose near face gathers most of the points) keeps a footprint shorter than its
  // class's standard size (FurnitureSize) along the view, its centroid towards the viewer.
  // Along each axis of the footprint rectangle where the mean unit vector from the object to
  // the robot has at least completion_min_view of its length, a footprint shorter than the
  // standard extent is extended to it on the far side and the centroid moves with it.
  bool complete_footprints = true;
  double completion_min_view = 0.5;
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
    Vec2 view_sum;    // of the unit vectors from the observations' centroids to the robot
    int views = 0;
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
