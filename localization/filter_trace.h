// What a filter run's reported Max_weight is made of, one entry per filter update, beside the
// convergence record (convergence.h): the filter's own Max_weight (the heaviest cluster's
// weight), how many clusters share the rest, Augmented MCL's injection probability
// (max(0, 1 - w_fast / w_slow), Probabilistic Robotics table 8.3 line 12) and the twin
// hypotheses the guard (semantic+, switch f) holds open, and what set the injection off: the
// update's log w_avg, the laser's part of it and the camera's detection count. A trial that
// converges late or never shows here why: a belief split over clusters, a burst of injected
// particles (and whether the laser or a detection no particle explains raised it), or twins
// the updates have not yet told apart.
#pragma once

#include <cstddef>
#include <vector>

namespace semloc {

class Amcl;

struct FilterTrace {
  std::vector<double> filter_max_weight;      // Amcl::max_weight, before the guard's scaling
  std::vector<int> clusters;                  // Amcl::clusters().size()
  std::vector<double> injection_probability;  // Amcl::injection_probability
  std::vector<int> open_twins;                // SemanticLocalizer::open_twins (0 without a guard)
  // The input of w_slow / w_fast: Amcl::log_w_avg, and its laser-only part
  // (Amcl::log_w_avg_laser); NaN where the update weighed nothing.
  std::vector<double> log_w_avg;
  std::vector<double> log_w_avg_laser;
  // Semantic detections in the frame the update weighed (SemanticLocalizer::frame_detections;
  // 0 for a method that takes no frame at every update).
  std::vector<int> detections;

  // Records `filter` after one of its updates, with the guard's open twins and the
  // detections of the update's frame.
  void Add(const Amcl& filter, int open_twins_now, int detections_now = 0);
  size_t size() const { return filter_max_weight.size(); }
};

}  // namespace semloc
