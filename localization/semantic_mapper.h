// Fuses semantic observations over many frames into landmarks (the paper's sections 3.3-3.4).
//
// Each observation's floor points go to the map frame with the robot's pose (Eq. 5) and are
// binned into 5 cm cells. An observation joins the candidate of its class whose cells it
// overlaps most (or, failing that, whose centroid lies within the gate); a label that
// contradicts a strongly overlapping candidate of another class is a confusion of the
// detector and votes there instead of founding a new landmark. A candidate's landmark is
// the union of its cells: centroid, and footprint by OpenCV's minimum-area rectangle, or the
// class's standard footprint fitted to the cells (see complete_footprints). Dynamic classes
// never enter; candidates seen in fewer than min_observations frames, or with too little
// evidence (slivers of mask bleed), are pruned, and so are fragments inside a stronger
// landmark of the same class.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

#include "localization/footprint_fit.h"
#include "localization/landmark_map.h"
#include "localization/semantic_observation.h"

namespace semloc {

struct SemanticMapperParams {
  double cell_m = 0.05;             // point binning (the grid map's resolution)
  double association_gate_m = 0.6;  // centroid distance when cells do not overlap
  double min_overlap = 0.2;         // fraction of an observation's cells on a candidate
  // ... and whatever the overlap, never farther (centroid to centroid) than half the class's
  // standard footprint diagonal (FurnitureSize) plus this margin: a candidate that grew
  // over a table and its first chair must not capture the chair across the table (with the
  // Waffle camera the identical-rooms world's two chairs 1.4 m apart merged at overlap 0.2
  // alone). A chair's gate is 0.72 m. Chosen on the 100-room hotel (ground-truth poses,
  // Waffle camera; recall / precision): no gate 0.940 / 0.935, margin 0.2 0.951 / 0.928,
  // 0.3 0.951 / 0.930, 0.4 and 0.5 0.953 / 0.937, 0.6 0.947 / 0.937.
  double association_extent_margin_m = 0.4;
  double confusion_overlap = 0.5;  // cross-class overlap that counts as a label confusion
  // Frames; fewer is pruned as a false positive. Chosen: 3 kept 13 of the 40-room hotel's 30
  // spurious landmarks (ground-truth poses; precision 0.866 against 0.919, recall 0.965 both).
  int min_observations = 5;
  // Evidence: each observation counts min(1, points / evidence_points), and candidates with
  // less than min_evidence are pruned too. A sliver of mask bleed that survives depth
  // clustering (30-80 points on a wall or door jamb, seen from one stop) is the typical
  // spurious landmark; an object in view has hundreds to thousands of points (every 2nd
  // pixel of a 320x240 frame). Chosen on ground-truth-pose maps: 200 and 3 raised precision
  // from 0.936 to 0.955 (hotel, 40 rooms), 0.896 to 0.932 (hotel, 100 rooms) and 0.849 to
  // 0.863 (ward, 20 rooms) at no recall; 5 also pruned the ward's bedside cabinets.
  double evidence_points = 200.0;
  double min_evidence = 3.0;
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
  // ... and a weaker landmark of the same class whose footprint shares at least this fraction
  // of its area with a stronger one's is a fragment of it (furniture never overlaps; the
  // generator validates that). Chosen on the ground-truth-pose hotels: 0.2 dropped 51 of the
  // 100-room hotel's spurious beds (precision 0.861 -> 0.944) for 0.008 of recall.
  double duplicate_overlap = 0.2;
  // Footprint completion: an object seen from one side only (a bed or wardrobe against a
  // wall) shows the faces that turn to the camera, not its footprint. Its class's standard
  // footprint (FurnitureSize) is fitted to the candidate's cells instead: orientation, which
  // side is the long one, and position, extended away from the viewpoints along an axis the
  // evidence does not cover (footprint_fit.h). A fit that explains less than
  // completion.min_coverage of the cells keeps the observed footprint. Defaults there, chosen
  // on the ground-truth-pose paper, hotel, ward, classroom and office worlds.
  bool complete_footprints = true;
  FootprintFitParams completion;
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
    Vec2 view_sum;  // of the unit vectors from the observations' centroids to the robot
    int views = 0;
    int64_t hits = 0;
    int observations = 0;
    double evidence = 0.0;  // observations weighted by their share of evidence_points
    double confidence_sum = 0.0;
    int last_frame = -1;
    Vec2 Centroid() const { return hits ? sum * (1.0 / static_cast<double>(hits)) : Vec2{}; }
    ObjectClass Label() const;
  };

  int64_t Key(const Vec2& p) const;
  Vec2 CellCentre(int64_t key) const;
  // The farthest an observation of cls may lie from the candidate it joins.
  double ExtentGate(ObjectClass cls) const;

  SemanticMapperParams params_;
  std::vector<Candidate> candidates_;
  int64_t frames_ = 0;
};

}  // namespace semloc
