#include "localization/experiment_tables.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "localization/success_statistics.h"
#include "worlds/atomic_file.h"
#include "worlds/input_error.h"

namespace semloc {

namespace {

constexpr const char* kTrialsHeader =
    "method,particles,trial,seed,start_x,start_y,start_yaw,converged,success,"
    "converged_iteration,iterations,time_to_convergence_s,sim_time_s,wall_time_s,"
    "final_error_m,final_error_yaw";
constexpr const char* kConvergenceHeader =
    "method,particles,trial,iteration,max_weight,particle_count";

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// Reads the cells of one CSV row by column name, with errors naming file, line and column.
class CsvRow {
 public:
  CsvRow(const std::vector<std::string>& header, std::vector<std::string> cells,
         const std::string& name, int line)
      : header_(header), cells_(std::move(cells)), name_(name), line_(line) {
    if (cells_.size() != header_.size()) {
      throw InputError(name_, line_, "", "expected " + std::to_string(header_.size()) +
                                             " columns, found " + std::to_string(cells_.size()));
    }
  }
  const std::string& Text(size_t column) const { return cells_[column]; }
  double Number(size_t column) const {
    const std::string& t = cells_[column];
    try {
      size_t used = 0;
      const double v = std::stod(t, &used);
      if (used == t.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw InputError(name_, line_, header_[column], "not a finite number: '" + t + "'");
  }
  int Integer(size_t column) const {
    const double v = Number(column);
    if (v != std::floor(v) || std::abs(v) > 2e9) {
      throw InputError(name_, line_, header_[column], "not an integer: '" + cells_[column] + "'");
    }
    return static_cast<int>(v);
  }
  uint64_t Unsigned(size_t column) const {
    const std::string& t = cells_[column];
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 20) {
      throw InputError(name_, line_, header_[column], "not an unsigned integer: '" + t + "'");
    }
    return std::stoull(t);
  }
  bool Bool(size_t column) const {
    if (cells_[column] == "true") return true;
    if (cells_[column] == "false") return false;
    throw InputError(name_, line_, header_[column], "expected true or false: '" + cells_[column] + "'");
  }
  bool Empty(size_t column) const { return cells_[column].empty(); }

 private:
  const std::vector<std::string>& header_;
  std::vector<std::string> cells_;
  const std::string& name_;
  int line_;
};

std::string Optional(const std::optional<double>& v) { return v ? FormatNumber(*v) : ""; }
std::string Optional(const std::optional<int>& v) { return v ? std::to_string(*v) : ""; }
std::string NumberOrEmpty(double v) { return std::isnan(v) ? "" : FormatNumber(v); }

using Key = std::tuple<std::string, int, int>;

}  // namespace

void SortTrialRecords(std::vector<TrialRecord>& records,
                      const std::vector<std::string>& method_order) {
  const auto rank = [&](const std::string& m) {
    const auto it = std::find(method_order.begin(), method_order.end(), m);
    return static_cast<int>(it - method_order.begin());
  };
  std::stable_sort(records.begin(), records.end(), [&](const TrialRecord& a, const TrialRecord& b) {
    return std::make_tuple(rank(a.method), a.method, a.particles, a.trial) <
           std::make_tuple(rank(b.method), b.method, b.particles, b.trial);
  });
}

std::string TrialsCsv(const std::vector<TrialRecord>& records) {
  std::string out = std::string(kTrialsHeader) + "\n";
  for (const TrialRecord& r : records) {
    const ConvergenceSummary& s = r.summary;
    out += r.method + "," + std::to_string(r.particles) + "," + std::to_string(r.trial) + "," +
           std::to_string(r.seed) + "," + FormatNumber(r.start.x) + "," + FormatNumber(r.start.y) +
           "," + FormatNumber(r.start.yaw_rad) + "," + (s.converged ? "true" : "false") + "," +
           (s.success ? "true" : "false") + "," + Optional(s.converged_iteration) + "," +
           std::to_string(s.iterations) + "," + Optional(s.time_to_convergence_s) + "," +
           FormatNumber(s.sim_time_s) + "," + FormatNumber(r.wall_time_s) + "," +
           FormatNumber(s.final_error_m) + "," + FormatNumber(s.final_error_yaw) + "\n";
  }
  return out;
}

std::string ConvergenceCsv(const std::vector<TrialRecord>& records) {
  std::string out = std::string(kConvergenceHeader) + "\n";
  for (const TrialRecord& r : records) {
    const std::string prefix =
        r.method + "," + std::to_string(r.particles) + "," + std::to_string(r.trial) + ",";
    for (size_t i = 0; i < r.summary.max_weight.size(); ++i) {
      const int count = i < r.summary.particle_count.size() ? r.summary.particle_count[i] : 0;
      out += prefix + std::to_string(i + 1) + "," + FormatNumber(r.summary.max_weight[i]) + "," +
             std::to_string(count) + "\n";
    }
  }
  return out;
}

std::vector<TrialRecord> ParseTrialsCsv(const std::string& text, const std::string& name) {
  const std::vector<std::string> lines = Lines(text);
  if (lines.empty() || lines[0] != kTrialsHeader) {
    throw InputError(name, 1, "header", std::string("expected the header '") + kTrialsHeader + "'");
  }
  const std::vector<std::string> header = SplitCsvLine(lines[0]);
  std::vector<TrialRecord> records;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const CsvRow row(header, SplitCsvLine(lines[i]), name, static_cast<int>(i + 1));
    TrialRecord r;
    r.method = row.Text(0);
    if (r.method.empty()) throw InputError(name, static_cast<int>(i + 1), "method", "empty");
    r.particles = row.Integer(1);
    r.trial = row.Integer(2);
    r.seed = row.Unsigned(3);
    r.start = {row.Number(4), row.Number(5), row.Number(6)};
    ConvergenceSummary& s = r.summary;
    s.converged = row.Bool(7);
    s.success = row.Bool(8);
    if (!row.Empty(9)) s.converged_iteration = row.Integer(9);
    s.iterations = row.Integer(10);
    if (!row.Empty(11)) s.time_to_convergence_s = row.Number(11);
    s.sim_time_s = row.Number(12);
    r.wall_time_s = row.Number(13);
    s.final_error_m = row.Number(14);
    s.final_error_yaw = row.Number(15);
    if (s.converged != s.converged_iteration.has_value()) {
      throw InputError(name, static_cast<int>(i + 1), "converged_iteration",
                       "must be given exactly when converged is true");
    }
    records.push_back(std::move(r));
  }
  return records;
}

void AttachConvergenceCsv(const std::string& text, const std::string& name,
                          std::vector<TrialRecord>& records) {
  const std::vector<std::string> lines = Lines(text);
  if (lines.empty() || lines[0] != kConvergenceHeader) {
    throw InputError(name, 1, "header",
                     std::string("expected the header '") + kConvergenceHeader + "'");
  }
  std::map<Key, TrialRecord*> by_key;
  for (TrialRecord& r : records) {
    r.summary.max_weight.clear();
    r.summary.particle_count.clear();
    by_key[{r.method, r.particles, r.trial}] = &r;
  }
  const std::vector<std::string> header = SplitCsvLine(lines[0]);
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const int line = static_cast<int>(i + 1);
    const CsvRow row(header, SplitCsvLine(lines[i]), name, line);
    const auto it = by_key.find({row.Text(0), row.Integer(1), row.Integer(2)});
    if (it == by_key.end()) throw InputError(name, line, "trial", "no such trial in trials.csv");
    ConvergenceSummary& s = it->second->summary;
    if (row.Integer(3) != static_cast<int>(s.max_weight.size()) + 1) {
      throw InputError(name, line, "iteration", "iterations of a trial must run 1, 2, ...");
    }
    s.max_weight.push_back(row.Number(4));
    s.particle_count.push_back(row.Integer(5));
  }
}

std::vector<SummaryRow> Summarize(const std::vector<TrialRecord>& records) {
  std::vector<SummaryRow> rows;
  std::vector<double> iterations, times, walls;
  const auto flush = [&] {
    if (rows.empty()) return;
    SummaryRow& row = rows.back();
    row.success_rate = row.trials > 0 ? static_cast<double>(row.successes) / row.trials : 0.0;
    std::tie(row.success_ci_low, row.success_ci_high) = WilsonInterval(row.successes, row.trials);
    row.median_iterations = Median(iterations);
    row.median_time_to_convergence_s = Median(times);
    row.median_wall_time_s = Median(walls);
    iterations.clear();
    times.clear();
    walls.clear();
  };
  for (const TrialRecord& r : records) {
    if (rows.empty() || rows.back().method != r.method || rows.back().particles != r.particles) {
      flush();
      rows.push_back({});
      rows.back().method = r.method;
      rows.back().particles = r.particles;
    }
    SummaryRow& row = rows.back();
    ++row.trials;
    walls.push_back(r.wall_time_s);
    if (r.summary.success) {
      ++row.successes;
      iterations.push_back(*r.summary.converged_iteration);
      times.push_back(*r.summary.time_to_convergence_s);
    } else if (r.summary.converged) {
      ++row.wrong_convergences;
    }
  }
  flush();
  return rows;
}

std::string SummaryCsv(const std::vector<SummaryRow>& rows) {
  std::string out =
      "method,particles,trials,success_rate,success_ci_low,success_ci_high,median_iterations,"
      "median_time_to_convergence_s,median_wall_time_s,successes,wrong_convergences\n";
  for (const SummaryRow& r : rows) {
    out += r.method + "," + std::to_string(r.particles) + "," + std::to_string(r.trials) + "," +
           FormatNumber(r.success_rate) + "," + FormatNumber(r.success_ci_low) + "," +
           FormatNumber(r.success_ci_high) + "," + NumberOrEmpty(r.median_iterations) + "," +
           NumberOrEmpty(r.median_time_to_convergence_s) + "," +
           NumberOrEmpty(r.median_wall_time_s) + "," + std::to_string(r.successes) + "," +
           std::to_string(r.wrong_convergences) + "\n";
  }
  return out;
}

std::string Table1Markdown(const std::vector<SummaryRow>& rows) {
  std::vector<std::string> methods;
  std::vector<int> counts;
  std::map<std::pair<std::string, int>, const SummaryRow*> cell;
  for (const SummaryRow& r : rows) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) {
      methods.push_back(r.method);
    }
    if (std::find(counts.begin(), counts.end(), r.particles) == counts.end()) {
      counts.push_back(r.particles);
    }
    cell[{r.method, r.particles}] = &r;
  }
  std::sort(counts.begin(), counts.end());
  const auto fixed = [](double v, int digits) {
    if (std::isnan(v)) return std::string("-");
    std::ostringstream ss;
    ss.setf(std::ios::fixed);
    ss.precision(digits);
    ss << v;
    return ss.str();
  };
  std::string out =
      "Convergence per maximum particle count and method (the paper's Table I): success rate "
      "[95 % Wilson interval], and over the successful trials the median filter iterations to "
      "convergence and the median simulated seconds to convergence.\n\n| particles |";
  std::string rule = "| ---: |";
  for (const std::string& m : methods) {
    out += " " + m + " success | " + m + " iterations | " + m + " time (s) |";
    rule += " ---: | ---: | ---: |";
  }
  out += "\n" + rule + "\n";
  for (const int n : counts) {
    out += "| " + std::to_string(n) + " |";
    for (const std::string& m : methods) {
      const auto it = cell.find({m, n});
      if (it == cell.end()) {
        out += " | | |";
        continue;
      }
      const SummaryRow& r = *it->second;
      out += " " + fixed(100.0 * r.success_rate, 0) + " % [" + fixed(100.0 * r.success_ci_low, 0) +
             ", " + fixed(100.0 * r.success_ci_high, 0) + "] of " + std::to_string(r.trials) +
             " | " + fixed(r.median_iterations, 1) + " | " +
             fixed(r.median_time_to_convergence_s, 1) + " |";
    }
    out += "\n";
  }
  return out;
}

}  // namespace semloc
