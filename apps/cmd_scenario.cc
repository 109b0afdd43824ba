// semloc scenario check SCENARIO.yaml... [--junit OUT.xml] [--jobs J]
// Runs each scenario's expectations (sim/scenario_check.h), prints one line per scenario,
// writes JUnit XML for CI, and exits 3 when an expectation failed.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "apps/cli_common.h"
#include "apps/trial_setup.h"
#include "sim/experiment.h"
#include "sim/scenario.h"
#include "sim/scenario_check.h"
#include "worlds/atomic_file.h"
#include "worlds/input_error.h"
#include "worlds/map_io.h"
#include "worlds/rasterize.h"

namespace semloc::cli {

namespace {

struct ScenarioOutcome {
  std::string name, source;
  ExpectationVerdict verdict;
  double wall_time_s = 0.0;
};

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string JUnitXml(const std::vector<ScenarioOutcome>& outcomes) {
  int failures = 0;
  double total = 0.0;
  for (const ScenarioOutcome& o : outcomes) {
    failures += !o.verdict.passed;
    total += o.wall_time_s;
  }
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n";
  xml += "  <testsuite name=\"semloc scenario check\" tests=\"" + std::to_string(outcomes.size()) +
         "\" failures=\"" + std::to_string(failures) + "\" errors=\"0\" time=\"" +
         FormatNumber(total) + "\">\n";
  for (const ScenarioOutcome& o : outcomes) {
    xml += "    <testcase classname=\"semloc.scenario\" name=\"" + XmlEscape(o.name) +
           "\" file=\"" + XmlEscape(o.source) + "\" time=\"" + FormatNumber(o.wall_time_s) +
           "\">\n";
    for (const std::string& f : o.verdict.failures) {
      xml += "      <failure message=\"" + XmlEscape(f) + "\">" + XmlEscape(f) + "</failure>\n";
    }
    xml += "      <system-out>" + XmlEscape(o.verdict.summary) + "</system-out>\n";
    xml += "    </testcase>\n";
  }
  xml += "  </testsuite>\n</testsuites>\n";
  return xml;
}

ScenarioOutcome CheckScenario(const std::string& path, int jobs) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario s = LoadScenario(path);
  if (!s.expect) throw InputError(path, 0, "expect", "the scenario has no expect: block");
  const std::string base = std::filesystem::path(path).parent_path().string();
  const ScenarioExpectations e = ParseScenarioExpectations(*s.expect, base);
  CheckMethodAvailable(e.method, path, "expect.localize.method");
  if (s.controller.type != ControllerType::kWander) {
    throw InputError(path, 0, "controller",
                     "a localization expectation needs the wander controller (the trial "
                     "protocol), not another one");
  }
  OccupancyGrid grid;
  std::shared_ptr<const LandmarkMap> landmarks;
  if (e.map == "rasterized") {
    if (IsSemanticMethod(e.method)) {
      throw InputError(path, 0, "expect.localize.map",
                       "the semantic methods need a map directory with semantic.yaml "
                       "(semloc map build), not 'rasterized'");
    }
    grid = RasterizeWorld(s.world);
  } else {
    const std::string yaml = (std::filesystem::path(e.map) / "map.yaml").string();
    if (!std::filesystem::exists(yaml)) {
      throw InputError(path, 0, "expect.localize.map", "no map.yaml in " + e.map);
    }
    grid = LoadMapServer(yaml);
    const std::string sem = (std::filesystem::path(e.map) / "semantic.yaml").string();
    if (IsSemanticMethod(e.method)) {
      if (!std::filesystem::exists(sem)) {
        throw InputError(path, 0, "expect.localize.map", "no semantic.yaml in " + e.map);
      }
      landmarks = std::make_shared<const LandmarkMap>(LoadLandmarkMap(sem));
    }
  }
  TrialSetupOptions options;
  options.params = e.params;
  options.map_dir = e.map == "rasterized" ? "" : e.map;
  options.max_sim_time_s = s.duration_s;
  options.look_around = e.look_around;
  const TrialSetup setup(s.world, s.sim, grid, landmarks, options, {e.method});
  std::vector<TrialTask> tasks;
  for (int i = 0; i < e.seeds; ++i) tasks.push_back({e.method, e.particles, i});
  const std::vector<TrialRecord> records = RunTrialTasks(
      tasks,
      [&](const TrialTask& t) {
        const uint64_t seed = TrialSeed(s.seed, t.trial);
        const Pose2 start = s.start ? *s.start : setup.StartPose(t.trial, seed);
        return setup.RunFrom(t.method, t.particles, t.trial, seed, start);
      },
      jobs);
  ScenarioOutcome o;
  o.name = s.name;
  o.source = path;
  o.verdict = EvaluateExpectations(e, records);
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace

void AddScenarioCommands(CLI::App& app) {
  auto* scenario = app.add_subcommand("scenario", "Scenario files");
  scenario->require_subcommand(1);
  auto* check = scenario->add_subcommand(
      "check", "Run scenarios' expectations; exit 3 when one fails (for CI)");
  static std::vector<std::string> files;
  static std::string junit;
  static int jobs = 0;
  check->add_option("scenarios", files, "Scenario YAML files")->required();
  check->add_option("--junit", junit, "Write JUnit XML here");
  check->add_option("--jobs", jobs, "Threads per scenario (0: every core)")->capture_default_str();
  check->callback([] {
    if (jobs < 0) throw InputError("command line", 0, "--jobs", "must be >= 0");
    const int n = jobs > 0 ? jobs : std::max(1u, std::thread::hardware_concurrency());
    std::vector<ScenarioOutcome> outcomes;
    int failed = 0;
    for (const std::string& f : files) {
      outcomes.push_back(CheckScenario(f, n));
      const ScenarioOutcome& o = outcomes.back();
      failed += !o.verdict.passed;
      std::string line = (o.verdict.passed ? "PASS " : "FAIL ") + o.name + ": " + o.verdict.summary;
      for (const std::string& why : o.verdict.failures) line += " | " + why;
      std::cout << line << std::endl;
    }
    if (!junit.empty()) WriteFileAtomically(junit, JUnitXml(outcomes));
    if (failed > 0) {
      throw ExpectationFailed(std::to_string(failed) + " of " + std::to_string(files.size()) +
                              " scenarios failed an expectation");
    }
  });
}

}  // namespace semloc::cli
