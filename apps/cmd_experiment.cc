// semloc experiment --world W --map MAPDIR --methods amcl,semantic,semantic+
//                   --particles A:B:STEP|A,B,C --trials T [--jobs J] [--shard K/N] [--seed S]
//                   [--motion wander|errands] [--look-around] -o DIR
// semloc experiment merge DIR... -o DIR
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "apps/cli_common.h"
#include "apps/output_dir.h"
#include "apps/plot_experiment_script.h"
#include "apps/trial_setup.h"
#include "localization/experiment_tables.h"
#include "sim/experiment.h"
#include "sim/rgbd_camera.h"
#include "worlds/atomic_file.h"
#include "worlds/input_error.h"
#include "worlds/world_io.h"

namespace semloc::cli {

namespace {

std::string g_command_line;

// SIGINT / SIGTERM during an experiment: finish the running trials, start no more, and write
// the tables of the finished ones (complete rows, no broken file), then exit with failure.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void OnInterrupt(int) { g_interrupted = 1; }

struct ExperimentOptions {
  std::string world, map_dir, methods = "amcl,semantic", particles = "2000:34000:2000", shard,
                              params, out;
  int trials = 60;
  int jobs = 0;  // 0: every core
  uint64_t seed = 0;
  int max_iterations = 200;
  double max_sim_time_s = 300.0;
  std::string motion = "wander";
  std::string camera_preset = "d435_320x240";
  bool look_around = false;
  bool plots = true;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The plan and its provenance, so that merge can check its shards belong together.
nlohmann::ordered_json PlanJson(const ExperimentPlan& plan, const ExperimentOptions& o) {
  nlohmann::ordered_json j;
  j["schema_version"] = 1;
  j["command"] = CommandLine();
  j["world"] = o.world;
  j["map"] = o.map_dir;
  j["params"] = o.params;
  j["methods"] = plan.methods;
  j["particles"] = plan.particle_counts;
  j["trials"] = plan.trials;
  j["seed"] = plan.seed;
  j["max_iterations"] = o.max_iterations;
  j["max_sim_time_s"] = o.max_sim_time_s;
  j["motion"] = o.motion;
  j["look_around"] = o.look_around;
  j["camera_preset"] = o.camera_preset;
  j["shard"] = std::to_string(plan.shard_index + 1) + "/" + std::to_string(plan.shard_count);
  return j;
}

// Runs the embedded plotting script on the tables in `dir` (python3 with matplotlib).
void RunPlots(const std::filesystem::path& dir, const std::string& command, uint64_t seed) {
  const std::filesystem::path script = dir / ".plot_experiment.py";
  WriteFileAtomically(script.string(), kPlotExperimentPy);
  const std::string python =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string seed_text = std::to_string(seed);
  std::vector<std::string> args = {python,  script.string(), dir.string(), "--command",
                                   command, "--seed",        seed_text};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start python3 for the plots");
  if (pid == 0) {
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "semloc: cannot run %s\n", argv[0]);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::filesystem::remove(script);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error(
        "the plots failed (python3 with matplotlib is needed: bash scripts/install-deps.sh); "
        "--no-plots writes the tables only");
  }
}

void WriteTables(const std::filesystem::path& dir, std::vector<TrialRecord> records,
                 const std::vector<std::string>& methods) {
  SortTrialRecords(records, methods);
  const std::vector<SummaryRow> summary = Summarize(records);
  WriteFileAtomically((dir / "trials.csv").string(), TrialsCsv(records));
  WriteFileAtomically((dir / "convergence.csv").string(), ConvergenceCsv(records));
  WriteFileAtomically((dir / "summary.csv").string(), SummaryCsv(summary));
  WriteFileAtomically((dir / "table1.md").string(), Table1Markdown(summary));
}

void PrintSummary(const std::filesystem::path& dir) { std::cerr << ReadText(dir / "table1.md"); }

void RunExperiment(const ExperimentOptions& o) {
  ExperimentPlan plan;
  plan.methods = SplitList(o.methods);
  plan.particle_counts = ParseParticleCounts(o.particles);
  plan.trials = o.trials;
  plan.seed = o.seed;
  if (!o.shard.empty()) ParseShard(o.shard, plan);
  CheckExperimentPlan(plan);
  if (o.jobs < 0) throw InputError("command line", 0, "--jobs", "must be >= 0 (0: every core)");
  if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "must be >= 1");
  if (!(o.max_sim_time_s > 0)) throw InputError("command line", 0, "--max-sim-time", "must be > 0");

  TrialSetupOptions setup;
  setup.world = o.world;
  setup.map_dir = o.map_dir;
  setup.params = o.params;
  setup.max_iterations = o.max_iterations;
  setup.max_sim_time_s = o.max_sim_time_s;
  setup.motion = ParseTrialMotion(o.motion, "--motion");
  setup.look_around = o.look_around;
  setup.camera_preset = o.camera_preset;
  const TrialSetup trials(setup, plan.methods);

  const std::vector<TrialTask> tasks = PlanTasks(plan);
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  const auto staging = StagingDir(o.out);
  bool interrupted = false;
  size_t finished = 0;
  try {
    ProgressBar bar("experiment");
    g_interrupted = 0;
    std::signal(SIGINT, OnInterrupt);
    std::signal(SIGTERM, OnInterrupt);
    const std::vector<TrialRecord> records = RunTrialTasks(
        tasks,
        [&](const TrialTask& t) {
          return trials.Run(t.method, t.particles, t.trial, TrialSeed(plan.seed, t.trial));
        },
        jobs, [&](size_t done, size_t total) { bar.Update(done, total); },
        [] { return g_interrupted != 0; });
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    interrupted = g_interrupted != 0;
    finished = records.size();
    WriteTables(staging, records, plan.methods);
    nlohmann::ordered_json j = PlanJson(plan, o);
    j["completed_trials"] = finished;
    j["planned_trials"] = tasks.size();
    WriteFileAtomically((staging / "experiment.json").string(), j.dump(2) + "\n");
    if (o.plots && !interrupted && !records.empty()) RunPlots(staging, CommandLine(), plan.seed);
    Publish(staging, o.out);
  } catch (...) {
    std::filesystem::remove_all(staging);
    throw;
  }
  if (interrupted) {
    throw std::runtime_error("interrupted: " + o.out + " holds the " + std::to_string(finished) +
                             " of " + std::to_string(tasks.size()) +
                             " trials that finished (tables only, no plots)");
  }
  PrintSummary(o.out);
  std::cerr << "wrote " << o.out << ": " << tasks.size() << " trials on " << jobs << " threads\n";
}

void MergeExperiments(const std::vector<std::string>& dirs, const std::string& out, bool plots) {
  if (dirs.empty()) throw InputError("command line", 0, "DIR", "no shard directory given");
  std::vector<TrialRecord> all;
  nlohmann::json first;
  std::set<int> shards;
  int shard_count = 0;
  for (const std::string& d : dirs) {
    const std::filesystem::path dir(d);
    const std::string plan_path = (dir / "experiment.json").string();
    nlohmann::json plan;
    try {
      plan = nlohmann::json::parse(ReadText(plan_path));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(plan_path, 0, "", std::string("not valid JSON: ") + e.what());
    }
    if (!plan.is_object() || !plan.contains("shard") || !plan["shard"].is_string()) {
      throw InputError(plan_path, 0, "shard", "missing: not a semloc experiment directory");
    }
    nlohmann::json same = plan;
    if (plan.value("completed_trials", 0) != plan.value("planned_trials", 0)) {
      throw InputError(plan_path, 0, "completed_trials",
                       "the shard was interrupted: run it again before merging");
    }
    same.erase("shard");
    same.erase("command");
    same.erase("completed_trials");
    same.erase("planned_trials");
    if (first.is_null()) {
      first = same;
    } else if (same != first) {
      throw InputError(plan_path, 0, "",
                       "belongs to another experiment than " + dirs.front() +
                           " (world, map, methods, particles, trials, seed, "
                           "caps, motion, look-around or camera differ)");
    }
    ExperimentPlan p;
    ParseShard(plan["shard"].get<std::string>(), p);
    if (shard_count != 0 && p.shard_count != shard_count) {
      throw InputError(plan_path, 0, "shard", "shards of different splits (K/N with another N)");
    }
    shard_count = p.shard_count;
    if (!shards.insert(p.shard_index).second) {
      throw InputError(plan_path, 0, "shard",
                       "shard " + plan["shard"].get<std::string>() + " given twice");
    }
    const std::filesystem::path trials_path = dir / "trials.csv";
    std::vector<TrialRecord> records = ParseTrialsCsv(ReadText(trials_path), trials_path.string());
    const std::filesystem::path conv_path = dir / "convergence.csv";
    AttachConvergenceCsv(ReadText(conv_path), conv_path.string(), records);
    all.insert(all.end(), records.begin(), records.end());
  }
  if (static_cast<int>(shards.size()) != shard_count) {
    throw InputError("command line", 0, "DIR",
                     "incomplete: " + std::to_string(shards.size()) + " of " +
                         std::to_string(shard_count) + " shards given");
  }
  const std::vector<std::string> methods = first["methods"].get<std::vector<std::string>>();
  const auto staging = StagingDir(out);
  try {
    WriteTables(staging, all, methods);
    nlohmann::ordered_json plan = nlohmann::ordered_json::parse(
        ReadText(std::filesystem::path(dirs.front()) / "experiment.json"));
    plan["shard"] = "1/1";
    plan["merged_from"] = dirs;
    WriteFileAtomically((staging / "experiment.json").string(), plan.dump(2) + "\n");
    if (plots) {
      RunPlots(staging, plan["command"].get<std::string>() + " (merged: " + CommandLine() + ")",
               plan["seed"].get<uint64_t>());
    }
    Publish(staging, out);
  } catch (...) {
    std::filesystem::remove_all(staging);
    throw;
  }
  PrintSummary(out);
  std::cerr << "merged " << dirs.size() << " shards, " << all.size() << " trials into " << out
            << "\n";
}

}  // namespace

void SetCommandLine(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i == 0) a = std::filesystem::path(a).filename().string();
    const bool plain = !a.empty() && a.find_first_of(" \t\"'\\$`*?;&|<>()") == std::string::npos;
    if (!g_command_line.empty()) g_command_line += ' ';
    g_command_line += plain ? a : "'" + a + "'";
  }
}

const std::string& CommandLine() { return g_command_line; }

void AddExperimentCommands(CLI::App& app) {
  auto* exp = app.add_subcommand("experiment",
                                 "Run the paper's evaluation: methods x particle "
                                 "counts x trials, tables, plots and a report");
  static ExperimentOptions o;
  exp->add_option("--world", o.world, "World YAML");
  exp->add_option("--map", o.map_dir, "Map directory (map.yaml, semantic.yaml)");
  exp->add_option("--methods", o.methods, "Comma-separated: amcl, semantic, semantic+")
      ->capture_default_str();
  exp->add_option("--particles", o.particles, "Maximum particle counts: A:B:STEP or A,B,C")
      ->capture_default_str();
  exp->add_option("--trials", o.trials, "Trials per method and particle count")
      ->capture_default_str();
  exp->add_option("--jobs", o.jobs, "Threads (0: every core)")->capture_default_str();
  exp->add_option("--shard", o.shard, "K/N: run the K-th of N deterministic slices");
  exp->add_option("--seed", o.seed, "Seed (trial i's start and noise follow from it)")
      ->capture_default_str();
  exp->add_option("--params", o.params, "Parameter YAML (AMCL's ROS/nav2 names)");
  exp->add_option("--max-iterations", o.max_iterations, "Cap on filter updates per trial")
      ->capture_default_str();
  exp->add_option("--max-sim-time", o.max_sim_time_s, "Cap on simulated seconds per trial")
      ->capture_default_str();
  exp->add_option("--motion", o.motion,
                  "The robot's motion in every trial: wander (the paper's protocol) or errands "
                  "(A* paths to random goals across the building)")
      ->capture_default_str();
  exp->add_flag("--look-around", o.look_around,
                "Every trial begins with a full turn in place before the filter starts (the same "
                "for every method); the semantic methods start from all its camera frames");
  exp->add_option("--camera-preset", o.camera_preset,
                  "Semantic methods: RGB-D camera preset (" + CameraPresetList() + ")")
      ->capture_default_str();
  exp->add_flag("!--no-plots", o.plots, "Write the tables only (no python3 needed)");
  exp->add_option("-o,--out", o.out, "Output directory");

  auto* merge = exp->add_subcommand("merge", "Join the shard directories of one experiment");
  static std::vector<std::string> merge_dirs;
  static std::string merge_out;
  static bool merge_plots = true;
  merge->add_option("dirs", merge_dirs, "Shard directories")->required();
  merge->add_option("-o,--out", merge_out, "Output directory")->required();
  merge->add_flag("!--no-plots", merge_plots, "Write the tables only");
  merge->callback([] { MergeExperiments(merge_dirs, merge_out, merge_plots); });

  exp->callback([exp] {
    if (exp->got_subcommand("merge")) return;
    if (o.world.empty()) throw InputError("command line", 0, "--world", "required");
    if (o.map_dir.empty()) throw InputError("command line", 0, "--map", "required");
    if (o.out.empty()) throw InputError("command line", 0, "-o", "required");
    RunExperiment(o);
  });
}

}  // namespace semloc::cli
