// One localization trial of an experiment as the tables store it: which method, particle count
// and trial, where the robot started, and the outcome by the one definition of convergence
// (convergence.h). A row of trials.csv, plus the Max_weight curve of convergence.csv.
#pragma once

#include <cstdint>
#include <string>

#include "localization/convergence.h"
#include "localization/filter_trace.h"
#include "worlds/geometry.h"

namespace semloc {

struct TrialRecord {
  std::string method;
  int particles = 0;  // maximum (initial) particle count
  int trial = 0;      // index within the experiment: trial i starts at the same pose for all
  uint64_t seed = 0;  // the trial's own seed (simulation noise, wander, filter)
  Pose2 start;        // true start
  ConvergenceSummary summary;
  FilterTrace trace;  // what Max_weight was made of, per update (the report's, not the tables')
  double wall_time_s = 0.0;
};

}  // namespace semloc
