// Places a class's standard footprint (a rectangle of known size) on the cells a landmark's
// observations hit: the completion step of the semantic mapper for objects seen from one side.
//
// The camera sees the faces of an object that turn towards it: a wardrobe against a wall
// shows a line of cells (its front), a bed a line or an L (its foot and one long side), a desk
// the underside of its top. The rectangle of the standard size that covers the most hit weight
// explains such evidence whatever part of the object was seen:
//   1. orientation: the angle in [0, pi/2) at which the cells' projections onto the two axes
//      are sharpest (the sum of squared bin weights; faces are lines of cells, so they collapse
//      into few bins when an axis runs along them), or OpenCV's minimum-area rectangle's when
//      that fits clearly better (evidence that fills an area, a table's underside);
//   2. position and which axis takes the long side: the maximum of the covered weight over
//      every placement on a cell_m lattice (a summed-area table of the rotated cells), for both
//      assignments of the standard sides to the axes;
//   3. a plateau of equally good placements (evidence shorter than the footprint along an axis)
//      is resolved towards the unobserved side: the footprint extends away from the viewpoints
//      (away from the camera rays, which end on the object's near faces). When the mean view
//      direction is too weak to tell (seen from around), the plateau's middle is taken.
// see_through: an object open on every side (legs and a top: a table). The camera sees
// through it from wherever it stands, so every kept cell is the object's, however rarely hit (a
// table's far legs behind its chairs): the placement must cover all the cells, and the
// footprint is centred on their full extent rather than on weighted quantiles.
// A fit that covers less than min_coverage of the weight does not explain the evidence (not a
// standard object, or two objects): the caller keeps the observed footprint then.
#pragma once

#include <vector>

#include "worlds/geometry.h"

namespace semloc {

struct WeightedCell {
  Vec2 centre;
  double weight = 0.0;
};

// Defaults: measured on ground-truth-pose maps of the paper world and 40- and 100-room hotels
// (semloc map build --poses ground-truth), checked on a ward, a classroom and an office.
struct FootprintFitParams {
  double cell_m = 0.05;  // the semantic mapper's cell
  // |mean unit view vector| below this: the viewpoints surround the object, no side is hidden
  // (0.5: the mapper's earlier completion threshold).
  double min_view = 0.5;
  // Placements covering at least this fraction of the best one's weight form the plateau
  // (3 %: about one row of a 2 m face's cells).
  double plateau_fraction = 0.97;
  // The two assignments of the standard sides to the axes tie when their best coverages
  // differ by less than this fraction; the observed spans decide then (depth noise and the
  // backrest of a sofa seen from the front spread its cells deeper than its 0.9 m).
  double assignment_tie = 0.03;
  // Fits covering less of the weight are rejected (the cells hold more than one object).
  double min_coverage = 0.6;
  double angle_step_rad = 0.5 * M_PI / 180.0;  // finer than a cell over a 2 m face
  // The minimum-area rectangle's orientation replaces the sharpest one when its fit covers
  // this much more of the weight.
  double orientation_switch = 0.05;
  // Placements are scored with the footprint grown by this on every side: a face looks a
  // little longer than it is (mask dilation of 1-3 px and depth noise at its ends).
  double margin_m = 0.1;
  // The edges of the evidence along an axis: these weighted quantiles of the cells.
  double edge_quantile = 0.03;
  // The evidence covers a whole side when the span between these weighted quantiles is as
  // long as the side (less margin_m): a face smeared by depth noise (sigma 0.01 z^2, 9 cm at
  // 3 m) stays thinner than that.
  double span_quantile = 0.1;
  // A face: the band of rows across an axis, nearest the viewer, each holding at least this
  // fraction of the heaviest row's weight; its weighted mean is the surface.
  double face_row_fraction = 0.5;
  // Only an axis the viewpoints look along this squarely is completed from its near face
  // (0.9, about 25 degrees; 0.6-0.8 moved landmarks of objects seen obliquely, a tv beside a
  // bed, half a metre off: recall 0.910-0.945 against 0.950 on the 40-room hotel).
  double face_min_view = 0.9;
};

struct FootprintFit {
  bool ok = false;
  Vec2 centre;
  double yaw_rad = 0.0;  // direction of the long side
  double length_m = 0.0;
  double width_m = 0.0;
  double coverage = 0.0;  // fraction of the weight inside the footprint
};

// standard: the class's footprint size (any order); view: the mean of the unit vectors from
// the object to the robot over the observations (zero: not used).
FootprintFit FitStandardFootprint(const std::vector<WeightedCell>& cells, const Vec2& standard,
                                  const Vec2& view, const FootprintFitParams& p,
                                  bool see_through = false);

// The orientation in [0, pi/2) at which the weighted points' projections are sharpest.
double SharpestOrientation(const std::vector<WeightedCell>& cells, double bin_m, double step_rad);

}  // namespace semloc
