#include "localization/filter_trace.h"

#include "localization/amcl_filter.h"

namespace semloc {

void FilterTrace::Add(const Amcl& filter, int open_twins_now, int detections_now) {
  filter_max_weight.push_back(filter.max_weight());
  clusters.push_back(static_cast<int>(filter.clusters().size()));
  injection_probability.push_back(filter.injection_probability());
  open_twins.push_back(open_twins_now);
  log_w_avg.push_back(filter.log_w_avg());
  log_w_avg_laser.push_back(filter.log_w_avg_laser());
  detections.push_back(detections_now);
}

}  // namespace semloc
