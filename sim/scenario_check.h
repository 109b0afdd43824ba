// Expectations a scenario carries for CI (`semloc scenario check`): the localizer to run and
// what it must achieve over a number of seeds. In the scenario YAML:
//
//   expect:
//     localize: {method: amcl, particles: 4000, map: rasterized, params: amcl.yaml,
//                look_around: false}   # true: a full turn in place first (TrialParams)
//     seeds: 5                    # trials 0..4, each with its own seed and start
//     localized_within_s: 60      # a trial passes only if it succeeds within this time
//     final_error_max_m: 0.3      # ... and ends within this distance of the truth
//     no_wrong_convergence: true  # no trial may converge on a wrong pose at all
//     min_success_rate: 0.8       # fraction of trials that must pass (default 1)
//
// `map` is a MAPDIR (relative to the scenario file) or `rasterized` (the world's exact grid at
// 0.05 m). The trial is the protocol of sim/localization_trial.h: the robot wanders from the
// scenario's start (or a start drawn from each trial's seed), for at most duration_s.
// Success and convergence follow the one definition (localization/convergence.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "localization/trial_record.h"
#include "worlds/yaml_reader.h"

namespace semloc {

struct ScenarioExpectations {
  std::string method = "amcl";
  int particles = 0;               // 0: the parameters' max_particles
  std::string map = "rasterized";  // or a MAPDIR, resolved against the scenario's folder
  std::string params;              // AMCL parameter YAML, resolved likewise; empty: defaults
  bool look_around = false;        // each trial begins with a full turn in place
  int seeds = 1;
  std::optional<double> localized_within_s;
  std::optional<double> final_error_max_m;
  bool no_wrong_convergence = false;
  double min_success_rate = 1.0;
};

// Throws InputError naming the file, line and field.
ScenarioExpectations ParseScenarioExpectations(const YamlField& expect,
                                               const std::string& base_dir);

struct ExpectationVerdict {
  bool passed = false;
  int trials = 0, passing_trials = 0, wrong_convergences = 0;
  std::vector<std::string> failures;  // one sentence per failed expectation
  std::string summary;                // one line: what happened, in numbers
};

// Whether one trial meets the per-trial expectations (localized in time, final error).
bool TrialMeetsExpectations(const ScenarioExpectations& e, const TrialRecord& r);
ExpectationVerdict EvaluateExpectations(const ScenarioExpectations& e,
                                        const std::vector<TrialRecord>& records);

}  // namespace semloc
