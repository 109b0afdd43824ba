// Parameters of semantic-landmark global localization: the paper's Algorithm 2 (`semantic`)
// and the switches a-f of `semantic+` (issue 6) plus g (late landmark part) and h (initial
// weights). Read and checked once, at the edge (ParseSemanticParams / CheckSemanticParams);
// the samplers and models trust them.
//
// YAML: an optional `semantic:` block in the same file as the AMCL parameters (`semloc
// localize --params P.yaml`); the AMCL reader skips that key. Keys are the field names
// below; `measurement:` is a nested block with the names of SemanticMeasurementParams.
//
//   semantic:
//     epsilon: 0.6667
//     ring_sigma_m: 0.25
//     heading_from_bearing: true
//     measurement: { range_sigma_m: 0.35 }
#pragma once

#include <string>

namespace semloc {

class YamlField;

// (d) The semantic measurement model (semantic_measurement_model.h).
struct SemanticMeasurementParams {
  // Range and bearing noise of one detection against what the model expects of its map
  // landmark (ExpectedRange, and the bearing of VisibleCentroid: the part of the footprint
  // inside the view), as the filter should weigh it.
  // One frame's noise is smaller. Measured in session 7: 600 free poses of the paper world,
  // the d435_320x240 camera, the default segmentation model, and the landmarks of the world's
  // scan-matched semantic map (322 detections matched to the nearest landmark of their
  // class). A Gaussian plus uniform outliers fitted by EM gives 0.18 m (94 % inliers) and
  // 0.039 rad (91 % inliers).
  // Those values as sigmas made the filter overconfident: 57 / 56 / 55 / 53 / 55 of 60 with
  // 2 / 0 / 0 / 1 / 0 wrong on the paper sweep (TurtleBot3 baseline), and 52 / 53 / 51 / 51 /
  // 53 with 6 / 3 / 4 / 5 / 3 wrong under nav2's defaults. These values give 55-56 with 0-4
  // and 53-55 with 1-4 wrong (README, Experiments; notes/semantic_results.md, session 7).
  // Consecutive frames see an object from nearly the same place, so their errors (a partial
  // view, the map's own centroid error of ~0.08 m) repeat instead of averaging out. The
  // wider sigmas, set in session 3 from the error against the footprint centroid (range
  // -0.46 / +0.04 m, bearing -0.18 / +0.06 rad, 16-84 %), discount that.
  double range_sigma_m = 0.35;
  double bearing_sigma_rad = 0.15;
  // The observed range is short of the centroid distance by about this fraction of the
  // landmark's smaller footprint side (its near half is what the camera sees): expected range
  // = |landmark - x| - range_offset_fraction * min(length, width).
  double range_offset_fraction = 0.25;
  // With the view known (a particle's pose), the observed range lies between the distance to
  // the nearest point of the landmark's visible part (Visible) and the distance to that
  // part's centroid, this fraction of the way. Measured in session 21 on 600 random free
  // poses each of the paper world and of a generated hotel (d435_320x240, perfect
  // segmentation, true footprints; a scratch test, numbers in notes/semantic_results.md):
  // residuals (observed - expected) median +0.03 / -0.01 m, 16-84 % -0.08..+0.17 /
  // -0.16..+0.10 m, against +0.02 / -0.05 m and -0.12..+0.14 / -0.24..+0.07 m for the
  // centroid less range_offset_fraction of the smaller side, whose errors on objects seen
  // along their length (a sofa seen from one end) reach -0.3 m median and beyond -0.7 m for
  // 10-20 % of those views (0-3 % here).
  double visible_depth_fraction = 0.5;
  // Mixture weight of a clutter detection (false positive or confused label), uniform over
  // the camera's range and field of view (Probabilistic Robotics 6.6: a z_rand for features).
  // 0.1: the segmentation model's 5 % confusions plus its false positives.
  double clutter_weight = 0.1;
  // Miss term: a map landmark inside the predicted field of view, within miss_range_m and
  // with a free line of sight on the grid, that no detection of its class explains multiplies
  // the likelihood by (1 - detection_prob). 0.6: the simulated network's detection rate for
  // mid-size furniture at 1-3 m (segmentation_model.h). The bound keeps far and small
  // objects, which are often missed, out of the term.
  double detection_prob = 0.6;
  double miss_range_m = 3.0;
  // The camera's horizontal half field of view and maximum range: the D435 colour stream at
  // 4:3 (both presets of rgbd_camera.h, fx = 615 px at 640 px wide) sees atan(320 / 615) =
  // 0.48 rad either side (its 69 deg is the 16:9 stream's); used to 4 m.
  double fov_half_rad = 0.48;
  double max_range_m = 4.0;
  // The camera's minimum depth (rgbd_camera.h: 0.3 m, about the D435's at 640 x 480): a
  // landmark is seen by its part beyond it.
  double min_range_m = 0.3;
  // Each detection's log-likelihood ratio against clutter is capped at this value (log 20):
  // one detection can favour a pose by a factor 20 at most, so a few confident detections do
  // not collapse the belief before the laser has had its say (in the spirit of f;
  // the cap holds whether or not ambiguity_guard is on).
  double max_log_ratio = 3.0;
};

struct SemanticParams {
  // --- Algorithm 2 (section 3.5) -------------------------------------------------------
  // Line 1: N = epsilon M landmark particles, M - N uniform. The paper's experiment: M =
  // 6000, 2000 uniform and 4000 semantic, epsilon = 2/3.
  double epsilon = 2.0 / 3.0;
  // Eq. 12: the ring's radial dispersion delta ~ N(0, sigma), truncated to (-3 sigma, 3
  // sigma). The paper gives no value; 0.25 m is the spread of the observed range about the
  // landmark distance that the simulated camera shows (range_sigma_m's reasons, less the
  // systematic part).
  double ring_sigma_m = 0.25;
  // Lines 7-10 as written: the ring's radius is the observed range r (Eq. 10), x is uniform
  // in [x_l - r, x_l + r] and y = y_l +- sqrt(r^2 - (x - x_l)^2), which crowds the ring's left
  // and right ends. false (semantic+): a uniform angle, and the radius corrected for the
  // visible-surface offset of the observed range (measurement.range_offset_fraction).
  bool paper_ring = true;

  // --- semantic+ (issue 6, item 3) -----------------------------------------------------
  // (a) heading from the bearing: yaw = atan2(landmark - p) - bearing + N(0, heading_sigma).
  bool heading_from_bearing = false;
  double heading_sigma_rad = 0.1;
  // (b) ring agreement: each kept sample is drawn from agreement_candidates ring samples in
  // proportion to how well the other observations fit it (sampling importance resampling).
  bool ring_agreement = false;
  int agreement_candidates = 64;
  // (c) reject samples closer than clearance_m to an obstacle (or off the free space) and
  // samples whose line of sight to the landmark crosses an occupied cell.
  bool reject_blocked = false;
  double clearance_m = 0.1;
  int max_rejections = 20;  // tries per sample before the landmark pair is given up
  // (d) the semantic measurement model in every filter update.
  bool measurement_model = false;
  SemanticMeasurementParams measurement;
  // (e) Augmented MCL's injected poses from the semantic proposal of the latest frame.
  // Recovery needs recovery_alpha_slow / fast > 0; when both are 0 the ROS wiki's 0.001 and
  // 0.1 are used.
  bool semantic_recovery = false;
  // With e: Augmented MCL's w_avg relative to the scan's perfect fit (Amcl::
  // SetRecoveryRelativeFit), so that a robot walking from a room into a corridor, where fewer
  // beams return and every pose scores lower, is not taken for kidnapped. Measured on the
  // 100-room hotel (10,000 particles, errands, 60 trials): 51 of 60, 1 wrong, median 250
  // updates, against 50, 0 wrong, 281.5 with the absolute w_avg of ROS amcl
  // (notes/semantic_results.md, session 12).
  bool recovery_relative_fit = false;
  // (g) late landmark part: when the first frame made no pair (Algorithm 2 fell back to
  // uniform, as for most starts facing a wall), the first later frame with a pair replaces
  // epsilon of the particles by draws of its proposal, as Algorithm 2 would have at the start.
  bool late_landmark_part = false;
  // (h) initial weights: the frame Algorithm 2 started from (after a look-around, the whole
  // panorama) also weighs the initial belief through the measurement model of d, before the
  // first filter update, as a Bayes filter would weigh any measurement. Without it that frame
  // only places particles, and the uniform part and the rings about look-alike landmarks
  // keep equal weights until later frames and the laser thin them out. Only with
  // measurement_model.
  bool initial_weights = false;
  // (f) honesty under ambiguity: the twins of the estimate (its images under the landmark
  // map's symmetries, landmark_symmetry.h) are kept as hypotheses beside the filter, and
  // Max_weight stays below 0.99 until the updates tell them apart (semantic_localizer.h).
  bool ambiguity_guard = false;
  // The guard's twins from the occupancy grid too (grid_symmetry.h): places where what a
  // 3.5 m lidar sees is a copy of what it sees at the estimate, such as a bare corridor and its
  // image in a building whose far side is the near side turned by 180 degrees. Landmark
  // symmetries cannot see those: nothing of the camera's is there. Only with ambiguity_guard.
  bool grid_twins = false;
  // The estimate's hysteresis: the estimate reported (and its Max_weight and spread) stays
  // with the particle cluster at the place reported at the last update (within
  // twin_separation_m) until another cluster outweighs it by twin_switch_log_ratio, the
  // margin by which a twin takes the belief. A burst of injected poses, or a rival mode that
  // swells for an update, does not move the estimate across the building and back; a belief
  // that really moves elsewhere leaves the old cluster to thin out, and the estimate follows
  // within a few updates. Convergence is not changed by it: a cluster of 0.99 outweighs any
  // other by more than log 20. Nothing inside the filter uses it.
  bool estimate_hysteresis = false;
  // A twin is told apart when the updates have made it this much less likely than the
  // estimate (log odds; 6.9: 1000 to 1, so that three twins left at that level hold the
  // estimate's posterior above 0.99), and takes the belief when it is this much likelier
  // (log 20: it explains the updates twenty times better).
  // twin_separation_m: how far from the estimate a twin must be (beyond one cluster).
  double twin_told_apart_log_ratio = 6.9;
  double twin_switch_log_ratio = 3.0;
  double twin_separation_m = 1.5;
  // Rival modes: once a cluster dominates, every other particle cluster holding at least
  // rival_min_weight of the weight, and farther than twin_separation_m from the estimate,
  // is kept as a hypothesis too (with the clusters' weight ratio as its prior log odds), so
  // the place the filter was unsure about is not forgotten when resampling thins it out: the
  // same evidence must tell it apart before convergence is reported. 0.01: a cluster of
  // about 1 % of the particles, as many as a 10,000-particle belief keeps around a spot the
  // laser cannot rule out (KLD's 500-particle floor keeps none that small). 0 turns it off.
  double rival_min_weight = 0.01;
  // A twin opened late (the robot left a room whose layout is unique for a corridor that
  // has copies) is scored on this many past updates too, replayed at the twin's images of
  // the past estimates: the room it came from speaks against the copies. 0: twins start at
  // even odds. The history is what the filter itself has already weighed since it began
  // tracking (it is cleared when the estimate jumps), so the longer, the closer the twin's
  // odds are to the Bayes filter's; the bound is memory and the replay's cost. 400 updates:
  // 100 m of travel at update_min_d 0.25 m, more than a tour of a generated hotel wing
  // takes to leave a room of its own for a corridor that has copies. Measured on the
  // 100-room hotel (10,000 particles, errands, 60 trials, seed 1): 54 of 60, 2 wrong, median
  // 216.5 updates at 150 and at 400 (the same trials), against 51, 1 wrong, 250 at the
  // earlier 30 (7 m), which forgot the room before the corridor's copies were met
  // (notes/semantic_results.md, session 15).
  int twin_history_updates = 400;
  // The guard's free-space evidence (free_space_evidence.h): the likelihood field that the
  // filter and the rest of the guard use scores only where beams end, so it never sees a
  // wall that one place has and the other lacks where the beams went. At each update, a
  // beam counts against a pose when its ray (and its rays turned by
  // +-twin_free_space_spread_rad) meets a wall of the map more than twin_free_space_margin_m
  // short of where the reading ended (for a beam without a return, short of the lidar's
  // range). When one of the two poses sends at most twin_free_space_consistent_fraction of
  // the beams through walls and the other at least twin_free_space_violating_fraction, the
  // update adds twin_free_space_log_ratio to the clean one's side; otherwise nothing (both
  // are off, or neither is). 0 turns it off (session 21's guard). The defaults: 2.0, so that
  // two such updates outweigh the switch margin (log 20) and four tell a twin apart; a
  // margin of four cells, the wall's surface and the likelihood field's sigma_hit (0.2 m);
  // a spread of 0.05 rad, 0.15 m (three cells) at 3 m; the fractions from the traces of
  // session 22 (notes/semantic_results.md): early cluster means 0.4-0.5 m off send 2-6 % of
  // 180 beams through walls, a corridor's closing wall in view 10-20 %.
  double twin_free_space_log_ratio = 2.0;
  double twin_free_space_margin_m = 0.2;
  double twin_free_space_spread_rad = 0.05;
  double twin_free_space_consistent_fraction = 0.02;
  double twin_free_space_violating_fraction = 0.1;
  // (i) The free-space test inside the filter (free_space_evidence.h,
  // AddFreeSpaceLogLikelihoods): at every update, free_space_beams of the scan's beams
  // (returned and without a return, evenly spaced in angle) are checked at each particle, and
  // each one whose ray goes through a wall of the map (the margin and turned rays of the
  // guard's test above) lowers the particle's log-likelihood by free_space_log_penalty. The
  // likelihood field alone lets the particles settle on a copy of a corridor whose map closes
  // where the truth's beams went on; the guard only compares copies it has opened. On in
  // semantic+ since session 23: 290 of 300 on the 100-room hotel against 284 without, 593 of
  // 600 on the paper world against 592 (notes/semantic_results.md). Defaults: 12 beams, 1/15
  // of the TurtleBot3 file's 180; a penalty of 0.1 per beam, the scale of the laser model it is added to: in
  // ROS amcl's likelihood-field weight log(1 + sum pz^3) one of 180 beams carries at most
  // pz^3 / (1 + sum pz^3), about 0.27 / 40 = 0.007 for a scan that fits, and each checked beam
  // stands for 15 of them. (1.0 per beam, the scale of the product form's log pz, outweighed
  // the whole scan and collapsed the belief onto copies within 10-20 updates.)
  bool free_space_model = false;
  int free_space_beams = 12;
  double free_space_log_penalty = 0.1;
  // The turned rays of the filter's test start this far to either side of the sensor
  // (free_space_evidence.h): a table leg 0.2 m from the robot, held a cell larger in the map,
  // blocks the beams beside it 0.25 rad wide with turned rays alone (a trace of paper-world
  // seed 3, trial 22, notes/semantic_results.md, session 23). 0.1 m: two map cells.
  double free_space_lateral_m = 0.1;
};

// Algorithm 2 as the paper runs it (all switches off).
SemanticParams PaperSemanticParams();
// semantic+: every switch a-h on, uniform ring angles.
SemanticParams SemanticPlusParams();

// Reads a `semantic:` block over `defaults`; unknown keys, wrong types and out-of-range
// values throw InputError naming file:line: field.
SemanticParams ParseSemanticParams(const YamlField& block, SemanticParams defaults);
// Range checks for parameters built in code; throws InputError naming `source`.
void CheckSemanticParams(const SemanticParams& p, const std::string& source);

}  // namespace semloc
