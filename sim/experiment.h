// The paper's evaluation protocol as a batch of trials (section 4, figures 13-14, Table I):
// every method runs every particle count on the same trials, trial i of every method starting
// at the same true pose with the same seed, hence the same control sequence ("the amount of
// robot state control is the same"). Trials run in parallel; a deterministic shard K/N takes
// every N-th task of the canonical order, so a cluster's array job can split a sweep and
// `semloc experiment merge` joins the shards into what one unsharded run writes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "localization/trial_record.h"

namespace semloc {

struct ExperimentPlan {
  std::vector<std::string> methods;
  std::vector<int> particle_counts;
  int trials = 60;  // the paper: 60 per particle count
  uint64_t seed = 0;
  int shard_index = 0;  // 0-based: --shard K/N is index K - 1 of count N
  int shard_count = 1;
};

struct TrialTask {
  std::string method;
  int particles = 0;
  int trial = 0;
};

// Throws InputError (source "command line") for an empty method list, duplicate methods,
// counts that are not positive, trials < 1, or a shard outside 1..N.
void CheckExperimentPlan(const ExperimentPlan& plan);

// The shard's tasks, in canonical order (method, particle count, trial); task j of the full
// list belongs to shard j mod N.
std::vector<TrialTask> PlanTasks(const ExperimentPlan& plan);

// "A:B:STEP" (A, A+STEP, ... up to B inclusive) or "A,B,C". Throws InputError naming
// --particles for anything else, non-positive counts or more than 1000 of them.
std::vector<int> ParseParticleCounts(const std::string& text);
// "K/N" with 1 <= K <= N. Sets plan.shard_index and shard_count.
void ParseShard(const std::string& text, ExperimentPlan& plan);

// The seed of trial i (its simulation noise, wander and filter streams), the same for every
// method and particle count: a SplitMix64 mix of the experiment's seed and i.
uint64_t TrialSeed(uint64_t experiment_seed, int trial);

using TrialRunner = std::function<TrialRecord(const TrialTask&)>;
using ProgressCallback = std::function<void(size_t done, size_t total)>;

// Runs the tasks on `jobs` threads (>= 1); the records come back in the tasks' order whatever
// the scheduling. The runner must be safe to call from several threads at once. The first
// exception a runner throws stops the remaining tasks and is rethrown. When `stop` is given
// and turns true (an interrupt), no further task starts, the running ones finish, and only
// the finished tasks' records come back (still in task order).
std::vector<TrialRecord> RunTrialTasks(const std::vector<TrialTask>& tasks,
                                       const TrialRunner& runner, int jobs,
                                       const ProgressCallback& progress = {},
                                       const std::function<bool()>& stop = {});

}  // namespace semloc
