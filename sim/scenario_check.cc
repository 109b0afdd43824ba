#include "sim/scenario_check.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "localization/success_statistics.h"

namespace semloc {

namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Resolve(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (std::filesystem::path(base_dir) / p).string();
}

}  // namespace

ScenarioExpectations ParseScenarioExpectations(const YamlField& expect,
                                               const std::string& base_dir) {
  if (!expect.IsMap()) expect.Fail("expected a mapping of expectations");
  expect.CheckKeys({"localize", "seeds", "localized_within_s", "final_error_max_m",
                    "no_wrong_convergence", "min_success_rate"});
  ScenarioExpectations e;
  const YamlField loc = expect["localize"];
  if (!loc.IsMap()) loc.Fail("expected {method, particles, map, params, look_around}");
  loc.CheckKeys({"method", "particles", "map", "params", "look_around"});
  e.look_around = loc.GetBool("look_around", false);
  e.method = loc.GetString("method", e.method);
  e.particles = static_cast<int>(loc.GetInt("particles", 0));
  if (e.particles < 0 || e.particles > 1000000) loc["particles"].Fail("must be in 1..1000000");
  e.map = loc.GetString("map", e.map);
  if (e.map != "rasterized") e.map = Resolve(e.map, base_dir);
  if (loc.Has("params")) e.params = Resolve(loc["params"].AsString(), base_dir);
  const int64_t seeds = expect.GetInt("seeds", 1);
  if (seeds < 1 || seeds > 10000) expect["seeds"].Fail("must be in 1..10000");
  e.seeds = static_cast<int>(seeds);
  if (expect.Has("localized_within_s")) {
    e.localized_within_s = expect["localized_within_s"].AsDouble();
    if (!(*e.localized_within_s > 0)) expect["localized_within_s"].Fail("must be positive");
  }
  if (expect.Has("final_error_max_m")) {
    e.final_error_max_m = expect["final_error_max_m"].AsDouble();
    if (!(*e.final_error_max_m > 0)) expect["final_error_max_m"].Fail("must be positive");
  }
  e.no_wrong_convergence = expect.GetBool("no_wrong_convergence", false);
  e.min_success_rate = expect.GetDouble("min_success_rate", 1.0);
  if (!(e.min_success_rate >= 0.0 && e.min_success_rate <= 1.0)) {
    expect["min_success_rate"].Fail("must be in [0, 1]");
  }
  if (!e.localized_within_s && !e.final_error_max_m && !e.no_wrong_convergence) {
    expect.Fail(
        "no expectation given (localized_within_s, final_error_max_m or "
        "no_wrong_convergence)");
  }
  return e;
}

bool TrialMeetsExpectations(const ScenarioExpectations& e, const TrialRecord& r) {
  const ConvergenceSummary& s = r.summary;
  if (e.localized_within_s && !(s.success && s.time_to_convergence_s &&
                                *s.time_to_convergence_s <= *e.localized_within_s)) {
    return false;
  }
  if (e.final_error_max_m && !(s.final_error_m <= *e.final_error_max_m)) return false;
  return true;
}

ExpectationVerdict EvaluateExpectations(const ScenarioExpectations& e,
                                        const std::vector<TrialRecord>& records) {
  ExpectationVerdict v;
  v.trials = static_cast<int>(records.size());
  std::vector<double> times, errors;
  int successes = 0;
  for (const TrialRecord& r : records) {
    v.passing_trials += TrialMeetsExpectations(e, r);
    v.wrong_convergences += r.summary.converged && !r.summary.success;
    successes += r.summary.success;
    if (r.summary.success) times.push_back(*r.summary.time_to_convergence_s);
    errors.push_back(r.summary.final_error_m);
  }
  const double rate = v.trials > 0 ? static_cast<double>(v.passing_trials) / v.trials : 0.0;
  std::string per_trial;
  if (e.localized_within_s)
    per_trial += "localized within " + Fixed(*e.localized_within_s, 1) + " s";
  if (e.final_error_max_m) {
    per_trial += std::string(per_trial.empty() ? "" : " and ") +
                 "final error <= " + Fixed(*e.final_error_max_m, 2) + " m";
  }
  if (!per_trial.empty() && rate + 1e-12 < e.min_success_rate) {
    v.failures.push_back(std::to_string(v.passing_trials) + " of " + std::to_string(v.trials) +
                         " trials " + per_trial + ", expected at least " +
                         Fixed(100.0 * e.min_success_rate, 0) + " %");
  }
  if (e.no_wrong_convergence && v.wrong_convergences > 0) {
    v.failures.push_back(std::to_string(v.wrong_convergences) + " of " + std::to_string(v.trials) +
                         " trials converged on a wrong pose");
  }
  v.passed = v.failures.empty();
  v.summary =
      e.method + " " + std::to_string(successes) + "/" + std::to_string(v.trials) + " localized";
  if (!times.empty()) v.summary += " (median " + Fixed(Median(times), 1) + " s)";
  if (!errors.empty()) v.summary += ", median final error " + Fixed(Median(errors), 2) + " m";
  v.summary += ", " + std::to_string(v.wrong_convergences) + " wrong convergences";
  if (!per_trial.empty()) {
    v.summary +=
        "; " + std::to_string(v.passing_trials) + "/" + std::to_string(v.trials) + " " + per_trial;
  }
  return v;
}

}  // namespace semloc
