// The tables of `semloc experiment` (CONTRACT.md): trials.csv (one row per trial, the report's
// scalar fields), convergence.csv (Max_weight and particle count per filter update, for the
// paper's figure 14), summary.csv (per method and particle count, success with its 95 % Wilson
// interval and medians) and table1.md (the paper's Table I: convergence per particle count and
// method). Rows are kept in one canonical order, so a merged set of shards writes the same
// bytes as one unsharded run (wall times aside, which no two runs share).
#pragma once

#include <string>
#include <vector>

#include "localization/trial_record.h"

namespace semloc {

// Canonical order: by method in `method_order` (others after, by name), then particle count,
// then trial index.
void SortTrialRecords(std::vector<TrialRecord>& records,
                      const std::vector<std::string>& method_order);

std::string TrialsCsv(const std::vector<TrialRecord>& records);
std::string ConvergenceCsv(const std::vector<TrialRecord>& records);
// Parse what TrialsCsv / ConvergenceCsv wrote; the Max_weight curves of convergence.csv are
// attached to the records of trials.csv. Throw InputError naming `name`, the line and the
// column for anything malformed.
std::vector<TrialRecord> ParseTrialsCsv(const std::string& text, const std::string& name);
void AttachConvergenceCsv(const std::string& text, const std::string& name,
                          std::vector<TrialRecord>& records);

struct SummaryRow {
  std::string method;
  int particles = 0;
  int trials = 0;
  int successes = 0;
  int wrong_convergences = 0;  // converged, but not within tolerance (not a success)
  double success_rate = 0.0;
  double success_ci_low = 0.0, success_ci_high = 0.0;  // 95 % Wilson score interval
  // Over the successful trials; NaN when there is none.
  double median_iterations = 0.0;             // of converged_iteration
  double median_time_to_convergence_s = 0.0;  // simulated
  double median_wall_time_s = 0.0;            // over all trials
};

// One row per (method, particles), in the records' canonical order.
std::vector<SummaryRow> Summarize(const std::vector<TrialRecord>& records);
std::string SummaryCsv(const std::vector<SummaryRow>& rows);
// Markdown: one row per particle count, per method the success rate and the median
// convergence iterations and simulated seconds of its successful trials.
std::string Table1Markdown(const std::vector<SummaryRow>& rows);

}  // namespace semloc
