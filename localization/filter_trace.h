// What a filter run's reported Max_weight is made of, one entry per filter update, beside the
// convergence record (convergence.h): the filter's own Max_weight (the heaviest cluster's
// weight), how many clusters share the rest, Augmented MCL's injection probability
// (max(0, 1 - w_fast / w_slow), Probabilistic Robotics table 8.3 line 12) and the twin
// hypotheses the guard (semantic+, switch f) holds open. A trial that converges late or never
// shows here why: a belief split over clusters, a burst of injected particles, or twins the
// updates have not yet told apart.
#pragma once

#include <vector>

namespace semloc {

struct FilterTraceSample {
  double filter_max_weight = 0.0;      // Amcl::max_weight, before the guard's scaling
  int clusters = 0;                    // Amcl::clusters().size()
  double injection_probability = 0.0;  // Amcl::injection_probability
  int open_twins = 0;                  // SemanticLocalizer::open_twins (0 without a guard)
};

struct FilterTrace {
  std::vector<double> filter_max_weight;
  std::vector<int> clusters;
  std::vector<double> injection_probability;
  std::vector<int> open_twins;

  void Add(const FilterTraceSample& s) {
    filter_max_weight.push_back(s.filter_max_weight);
    clusters.push_back(s.clusters);
    injection_probability.push_back(s.injection_probability);
    open_twins.push_back(s.open_twins);
  }
  size_t size() const { return filter_max_weight.size(); }
};

}  // namespace semloc
