// What a filter run's reported Max_weight is made of, one entry per filter update, beside the
// convergence record (convergence.h): the filter's own Max_weight (the heaviest cluster's
// weight), how many clusters share the rest, Augmented MCL's injection probability
// (max(0, 1 - w_fast / w_slow), Probabilistic Robotics table 8.3 line 12) and the twin
// hypotheses the guard (semantic+, switch f) holds open. A trial that converges late or never
// shows here why: a belief split over clusters, a burst of injected particles, or twins the
// updates have not yet told apart.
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

  // Records `filter` after one of its updates, with the guard's open twins.
  void Add(const Amcl& filter, int open_twins_now);
  size_t size() const { return filter_max_weight.size(); }
};

}  // namespace semloc
