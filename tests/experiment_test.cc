// The experiment harness: Wilson intervals, tables and their round trip, shards and merge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "localization/experiment_tables.h"
#include "localization/success_statistics.h"
#include "sim/experiment.h"
#include "tests/test_util.h"
#include "worlds/input_error.h"
#include "worlds/random.h"

namespace semloc {
namespace {

using testing::RunCli;
using testing::TempDir;

TEST(SuccessStatistics, WilsonIntervalMatchesTheFormula) {
  // 0 of 10: [0, z^2 / (n + z^2)] = [0, 0.2775]; 10 of 10 mirrors it.
  auto [lo0, hi0] = WilsonInterval(0, 10);
  EXPECT_NEAR(lo0, 0.0, 1e-12);
  EXPECT_NEAR(hi0, 0.27754, 1e-4);
  auto [lo10, hi10] = WilsonInterval(10, 10);
  EXPECT_NEAR(lo10, 1.0 - 0.27754, 1e-4);
  EXPECT_NEAR(hi10, 1.0, 1e-12);
  // 54 of 60 (the paper's 90 %): centre (p + z^2/2n) / (1 + z^2/n).
  auto [lo, hi] = WilsonInterval(54, 60);
  EXPECT_NEAR(lo, 0.79853, 1e-4);
  EXPECT_NEAR(hi, 0.95335, 1e-4);
  auto [le, he] = WilsonInterval(0, 0);
  EXPECT_EQ(le, 0.0);
  EXPECT_EQ(he, 1.0);
}

TEST(SuccessStatistics, WilsonIntervalCoversTheTrueRate) {
  // Coverage over many simulated binomial experiments is close to the nominal 95 %.
  Rng rng(3, 1);
  for (const double p : {0.1, 0.5, 0.9}) {
    int covered = 0;
    const int experiments = 4000, n = 60;
    for (int e = 0; e < experiments; ++e) {
      int k = 0;
      for (int i = 0; i < n; ++i) k += rng.Uniform() < p;
      const auto [lo, hi] = WilsonInterval(k, n);
      covered += lo <= p && p <= hi;
    }
    EXPECT_NEAR(static_cast<double>(covered) / experiments, 0.95, 0.025) << p;
  }
}

TEST(SuccessStatistics, Median) {
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_EQ(Median({3.0}), 3.0);
  EXPECT_EQ(Median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

TrialRecord Record(const std::string& method, int particles, int trial, bool success,
                   bool converged) {
  TrialRecord r;
  r.method = method;
  r.particles = particles;
  r.trial = trial;
  r.seed = TrialSeed(7, trial);
  r.start = {1.5 + trial, 2.25, -0.5};
  r.summary.converged = converged;
  r.summary.success = success;
  if (converged) {
    r.summary.converged_iteration = 10 + trial;
    r.summary.time_to_convergence_s = 12.5 + trial;
  }
  r.summary.iterations = 20 + trial;
  r.summary.sim_time_s = 30.0;
  r.summary.final_error_m = success ? 0.05 : 3.0;
  r.summary.final_error_yaw = 0.01;
  for (int i = 0; i < r.summary.iterations; ++i) {
    r.summary.max_weight.push_back(std::min(1.0, 0.05 * i));
    r.summary.particle_count.push_back(particles - 10 * i);
  }
  r.wall_time_s = 0.25;
  return r;
}

TEST(ExperimentTables, CsvRoundTripAndSummary) {
  std::vector<TrialRecord> records;
  for (int t = 0; t < 4; ++t) {
    records.push_back(Record("semantic", 2000, t, t < 3, true));
    records.push_back(Record("amcl", 2000, t, t == 0, t < 2));
  }
  SortTrialRecords(records, {"amcl", "semantic"});
  EXPECT_EQ(records.front().method, "amcl");
  const std::string trials = TrialsCsv(records), conv = ConvergenceCsv(records);
  std::vector<TrialRecord> back = ParseTrialsCsv(trials, "trials.csv");
  AttachConvergenceCsv(conv, "convergence.csv", back);
  EXPECT_EQ(TrialsCsv(back), trials);
  EXPECT_EQ(ConvergenceCsv(back), conv);

  const std::vector<SummaryRow> rows = Summarize(records);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].method, "amcl");
  EXPECT_EQ(rows[0].trials, 4);
  EXPECT_EQ(rows[0].successes, 1);
  EXPECT_EQ(rows[0].wrong_convergences, 1);  // trial 1 converged, not a success
  EXPECT_DOUBLE_EQ(rows[0].success_rate, 0.25);
  EXPECT_DOUBLE_EQ(rows[0].median_iterations, 10.0);
  EXPECT_DOUBLE_EQ(rows[1].success_rate, 0.75);
  EXPECT_DOUBLE_EQ(rows[1].median_iterations, 11.0);  // trials 0, 1, 2: 10, 11, 12
  const std::string table = Table1Markdown(rows);
  EXPECT_NE(table.find("| 2000 | 25 % [5, 70] of 4 | 10.0 |"), std::string::npos) << table;
}

TEST(ExperimentTables, MalformedCsvNamesFileLineAndColumn) {
  const std::string good = TrialsCsv({Record("amcl", 2000, 0, true, true)});
  std::string bad = good;
  bad.replace(bad.find(",2000,"), 6, ",lots,");
  try {
    ParseTrialsCsv(bad, "shard/trials.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("shard/trials.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("particles"), std::string::npos) << what;
    EXPECT_NE(what.find(":2"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseTrialsCsv("method,particles\n", "t.csv"), InputError);
  EXPECT_THROW(ParseTrialsCsv(good.substr(0, good.size() - 8), "t.csv"), InputError);
}

TEST(Experiment, ShardsPartitionTheTasks) {
  ExperimentPlan plan;
  plan.methods = {"amcl", "semantic"};
  plan.particle_counts = ParseParticleCounts("2000:10000:2000");
  EXPECT_EQ(plan.particle_counts, (std::vector<int>{2000, 4000, 6000, 8000, 10000}));
  plan.trials = 7;
  const size_t total = PlanTasks(plan).size();
  EXPECT_EQ(total, 2u * 5u * 7u);
  std::set<std::tuple<std::string, int, int>> seen;
  for (int k = 1; k <= 3; ++k) {
    ParseShard(std::to_string(k) + "/3", plan);
    for (const TrialTask& t : PlanTasks(plan)) {
      EXPECT_TRUE(seen.insert({t.method, t.particles, t.trial}).second);
    }
  }
  EXPECT_EQ(seen.size(), total);
  EXPECT_THROW(ParseShard("4/3", plan), InputError);
  EXPECT_THROW(ParseShard("0/3", plan), InputError);
  EXPECT_THROW(ParseParticleCounts("2000:1000:100"), InputError);
  EXPECT_THROW(ParseParticleCounts("2000,x"), InputError);
  EXPECT_THROW(ParseParticleCounts("2000,2000"), InputError);
  EXPECT_EQ(ParseParticleCounts("6000"), std::vector<int>{6000});
}

TEST(Experiment, ParallelRunsKeepTheTaskOrderAndRethrow) {
  std::vector<TrialTask> tasks;
  for (int t = 0; t < 50; ++t) tasks.push_back({"amcl", 1000, t});
  const auto runner = [](const TrialTask& t) {
    return Record(t.method, t.particles, t.trial, true, true);
  };
  const auto one = RunTrialTasks(tasks, runner, 1);
  const auto four = RunTrialTasks(tasks, runner, 4);
  EXPECT_EQ(TrialsCsv(one), TrialsCsv(four));
  EXPECT_THROW(RunTrialTasks(
                   tasks,
                   [](const TrialTask& t) -> TrialRecord {
                     if (t.trial == 17) throw std::runtime_error("boom");
                     return Record(t.method, t.particles, t.trial, true, true);
                   },
                   3),
               std::runtime_error);
  EXPECT_NE(TrialSeed(1, 0), TrialSeed(1, 1));
  EXPECT_NE(TrialSeed(1, 0), TrialSeed(2, 0));
}

// Drops the wall_time_s column (no two runs share it).
std::string WithoutWallTime(const std::string& csv) {
  std::stringstream in(csv), out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (line.back() == ',') cells.emplace_back();
    for (size_t i = 0; i < cells.size(); ++i) {
      if (i == 13) continue;
      out << cells[i] << (i + 1 < cells.size() ? "," : "\n");
    }
  }
  return out.str();
}

TEST(CliExperiment, MergedShardsEqualOneRun) {
  TempDir d("exp");
  ASSERT_EQ(RunCli("world generate --template paper --seed 1 -o " + d.File("w.yaml")).exit_code, 0);
  ASSERT_EQ(RunCli("world rasterize " + d.File("w.yaml") + " -o " + d.File("map")).exit_code, 0);
  const std::string base = "experiment --world " + d.File("w.yaml") + " --map " + d.File("map") +
                           " --methods amcl --particles 500,1000 --trials 2 --seed 4 "
                           "--max-iterations 15 --no-plots ";
  const auto whole = RunCli(base + "--jobs 2 -o " + d.File("whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  for (const std::string k : {"1", "2", "3"}) {
    const auto s = RunCli(base + "--jobs 1 --shard " + k + "/3 -o " + d.File("s" + k));
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  const auto m = RunCli("experiment merge " + d.File("s1") + " " + d.File("s3") + " " +
                        d.File("s2") + " --no-plots -o " + d.File("merged"));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const std::string a = testing::ReadFile(d.File("whole/trials.csv"));
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 5);  // header + 2 counts x 2 trials
  EXPECT_EQ(WithoutWallTime(a), WithoutWallTime(testing::ReadFile(d.File("merged/trials.csv"))));
  EXPECT_EQ(testing::ReadFile(d.File("whole/convergence.csv")),
            testing::ReadFile(d.File("merged/convergence.csv")));
  for (const char* f : {"summary.csv", "table1.md", "experiment.json"}) {
    EXPECT_TRUE(std::filesystem::exists(d.File(std::string("merged/") + f))) << f;
  }
  // An incomplete or mixed set of shards is refused, and nothing is written.
  const auto inc = RunCli("experiment merge " + d.File("s1") + " " + d.File("s2") +
                          " --no-plots -o " + d.File("bad"));
  EXPECT_EQ(inc.exit_code, 2);
  EXPECT_NE(inc.err.find("incomplete"), std::string::npos) << inc.err;
  const auto dup = RunCli("experiment merge " + d.File("s1") + " " + d.File("s1") + " " +
                          d.File("s2") + " --no-plots -o " + d.File("bad"));
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(d.File("bad")));
  // Bad arguments: exit 2 with the option named.
  const auto bad = RunCli(base + "--shard 5/3 -o " + d.File("bad"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--shard"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(d.File("bad")));
  const auto motion = RunCli(base + "--motion fly -o " + d.File("bad"));
  EXPECT_EQ(motion.exit_code, 2);
  EXPECT_NE(motion.err.find("--motion"), std::string::npos) << motion.err;
  EXPECT_FALSE(std::filesystem::exists(d.File("bad")));
  // Shards 1 and 3 of the plain run around a shard 2 of another experiment: merge refuses them
  // (exit 2, no output).
  const auto ExpectMergeRefused = [&](const std::string& other_shard) {
    const auto r = RunCli("experiment merge " + d.File("s1") + " " + d.File(other_shard) + " " +
                          d.File("s3") + " --no-plots -o " + d.File("bad"));
    EXPECT_EQ(r.exit_code, 2) << other_shard;
    EXPECT_NE(r.err.find("another experiment"), std::string::npos) << other_shard << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(d.File("bad"))) << other_shard;
  };
  // A shard run with another motion belongs to another experiment.
  const auto errands = RunCli(base + "--jobs 1 --shard 2/3 --motion errands -o " + d.File("e2"));
  ASSERT_EQ(errands.exit_code, 0) << errands.err;
  ExpectMergeRefused("e2");
  // So does one whose trials began with a look-around; experiment.json records it.
  const auto turned = RunCli(base + "--jobs 1 --shard 2/3 --look-around -o " + d.File("l2"));
  ASSERT_EQ(turned.exit_code, 0) << turned.err;
  EXPECT_NE(testing::ReadFile(d.File("l2/experiment.json")).find("\"look_around\": true"),
            std::string::npos);
  ExpectMergeRefused("l2");
  // And one taken with another camera; an unknown preset is bad input.
  const auto waffle = RunCli(
      base + "--jobs 1 --shard 2/3 --camera-preset waffle_gazebo_320x180 -o " + d.File("c2"));
  ASSERT_EQ(waffle.exit_code, 0) << waffle.err;
  EXPECT_NE(testing::ReadFile(d.File("c2/experiment.json"))
                .find("\"camera_preset\": \"waffle_gazebo_320x180\""),
            std::string::npos);
  ExpectMergeRefused("c2");
  const auto kinect = RunCli(base + "--camera-preset kinect -o " + d.File("bad"));
  EXPECT_EQ(kinect.exit_code, 2);
  EXPECT_NE(kinect.err.find("--camera-preset"), std::string::npos) << kinect.err;
  EXPECT_FALSE(std::filesystem::exists(d.File("bad")));
}

TEST(CliExperiment, WritesPlotsAndAnOfflineReport) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "no python3";
  TempDir d("expplot");
  ASSERT_EQ(RunCli("world generate --template paper --seed 1 -o " + d.File("w.yaml")).exit_code, 0);
  ASSERT_EQ(RunCli("world rasterize " + d.File("w.yaml") + " -o " + d.File("map")).exit_code, 0);
  const auto r = RunCli("experiment --world " + d.File("w.yaml") + " --map " + d.File("map") +
                        " --methods amcl --particles 500,1000 --trials 2 --max-iterations 10 "
                        "--seed 3 -o " +
                        d.File("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"success_vs_particles.png", "convergence.png"}) {
    EXPECT_EQ(testing::ReadFile(d.File(std::string("out/") + f)).substr(1, 3), "PNG") << f;
  }
  const std::string html = testing::ReadFile(d.File("out/report.html"));
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("--seed 3"), std::string::npos);    // the command that produced it
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // nothing fetched: opens offline
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

TEST(CliExperiment, InterruptLeavesCompleteRowsAndNoBrokenFiles) {
  TempDir d("expint");
  ASSERT_EQ(RunCli("world generate --template paper --seed 1 -o " + d.File("w.yaml")).exit_code, 0);
  ASSERT_EQ(RunCli("world rasterize " + d.File("w.yaml") + " -o " + d.File("map")).exit_code, 0);
  // SIGINT after 4 s into a sweep that takes far longer.
  const auto r =
      RunCli("experiment --world " + d.File("w.yaml") + " --map " + d.File("map") +
             " --methods amcl --particles 2000 --trials 200 --jobs 2 --seed 5 -o " + d.File("out") +
             " 2>" + d.File("err.txt") + " & pid=$!; sleep 4; kill -INT $pid; wait $pid");
  const std::string err = testing::ReadFile(d.File("err.txt"));
  EXPECT_EQ(r.exit_code, 1) << err;
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  const std::vector<TrialRecord> rows =
      ParseTrialsCsv(testing::ReadFile(d.File("out/trials.csv")), "trials.csv");
  EXPECT_LT(rows.size(), 200u);
  const std::string plan = testing::ReadFile(d.File("out/experiment.json"));
  EXPECT_NE(plan.find("\"completed_trials\": " + std::to_string(rows.size())), std::string::npos)
      << plan;
  for (const auto& e : std::filesystem::directory_iterator(d.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  // An interrupted shard cannot be merged as if it were complete.
  const auto m = RunCli("experiment merge " + d.File("out") + " --no-plots -o " + d.File("m"));
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("interrupted"), std::string::npos) << m.err;
}

}  // namespace
}  // namespace semloc
