#include "sim/experiment.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "worlds/input_error.h"

namespace semloc {

namespace {

int ParsePositiveInt(const std::string& text, const std::string& field) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    if (used == text.size() && v > 0 && v <= 100000000) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw InputError("command line", 0, field, "expected a positive integer, got '" + text + "'");
}

}  // namespace

void CheckExperimentPlan(const ExperimentPlan& plan) {
  if (plan.methods.empty()) throw InputError("command line", 0, "--methods", "no method given");
  std::set<std::string> seen;
  for (const std::string& m : plan.methods) {
    if (!seen.insert(m).second) {
      throw InputError("command line", 0, "--methods", "method '" + m + "' given twice");
    }
  }
  if (plan.particle_counts.empty()) {
    throw InputError("command line", 0, "--particles", "no particle count given");
  }
  for (const int n : plan.particle_counts) {
    if (n < 1) throw InputError("command line", 0, "--particles", "counts must be positive");
  }
  if (plan.trials < 1) throw InputError("command line", 0, "--trials", "must be >= 1");
  if (plan.shard_count < 1 || plan.shard_index < 0 || plan.shard_index >= plan.shard_count) {
    throw InputError("command line", 0, "--shard", "expected K/N with 1 <= K <= N");
  }
}

std::vector<TrialTask> PlanTasks(const ExperimentPlan& plan) {
  CheckExperimentPlan(plan);
  std::vector<TrialTask> tasks;
  size_t j = 0;
  for (const std::string& m : plan.methods) {
    for (const int n : plan.particle_counts) {
      for (int t = 0; t < plan.trials; ++t, ++j) {
        if (static_cast<int>(j % plan.shard_count) == plan.shard_index) tasks.push_back({m, n, t});
      }
    }
  }
  return tasks;
}

std::vector<int> ParseParticleCounts(const std::string& text) {
  std::vector<int> counts;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string p;
    while (std::getline(ss, p, ':')) parts.push_back(p);
    if (parts.size() != 3) {
      throw InputError("command line", 0, "--particles", "expected A:B:STEP, got '" + text + "'");
    }
    const int a = ParsePositiveInt(parts[0], "--particles");
    const int b = ParsePositiveInt(parts[1], "--particles");
    const int step = ParsePositiveInt(parts[2], "--particles");
    if (b < a) throw InputError("command line", 0, "--particles", "A:B:STEP needs A <= B");
    if ((b - a) / step >= 1000) {
      throw InputError("command line", 0, "--particles", "more than 1000 particle counts");
    }
    for (int n = a; n <= b; n += step) counts.push_back(n);
  } else {
    std::stringstream ss(text);
    std::string p;
    while (std::getline(ss, p, ',')) counts.push_back(ParsePositiveInt(p, "--particles"));
    if (counts.empty()) throw InputError("command line", 0, "--particles", "no count given");
    if (counts.size() > 1000) {
      throw InputError("command line", 0, "--particles", "more than 1000 particle counts");
    }
  }
  std::set<int> unique(counts.begin(), counts.end());
  if (unique.size() != counts.size()) {
    throw InputError("command line", 0, "--particles", "a count is given twice: '" + text + "'");
  }
  return counts;
}

void ParseShard(const std::string& text, ExperimentPlan& plan) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) {
    throw InputError("command line", 0, "--shard", "expected K/N, got '" + text + "'");
  }
  const int k = ParsePositiveInt(text.substr(0, slash), "--shard");
  const int n = ParsePositiveInt(text.substr(slash + 1), "--shard");
  if (k > n) throw InputError("command line", 0, "--shard", "K/N needs K <= N, got '" + text + "'");
  plan.shard_index = k - 1;
  plan.shard_count = n;
}

uint64_t TrialSeed(uint64_t experiment_seed, int trial) {
  // SplitMix64's finaliser (Steele, Lea & Flood 2014) of seed and trial.
  uint64_t z = experiment_seed + 0x9e3779b97f4a7c15ull * (static_cast<uint64_t>(trial) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::vector<TrialRecord> RunTrialTasks(const std::vector<TrialTask>& tasks,
                                       const TrialRunner& runner, int jobs,
                                       const ProgressCallback& progress,
                                       const std::function<bool()>& stop) {
  std::vector<TrialRecord> records(tasks.size());
  std::vector<uint8_t> finished(tasks.size(), 0);
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    while (!failed && !(stop && stop())) {
      const size_t i = next++;
      if (i >= tasks.size()) return;
      try {
        records[i] = runner(tasks[i]);
        finished[i] = 1;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      const size_t d = ++done;
      if (progress) progress(d, tasks.size());
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(tasks.size())));
  std::vector<std::thread> threads;
  for (int t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  std::vector<TrialRecord> done_records;
  done_records.reserve(tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (finished[i]) done_records.push_back(std::move(records[i]));
  }
  return done_records;
}

}  // namespace semloc
