// semloc scenario check: expectations over trials, JUnit XML, exit status 3.
#include <gtest/gtest.h>

#include "sim/scenario_check.h"
#include "tests/test_util.h"
#include "worlds/input_error.h"
#include "worlds/yaml_reader.h"

namespace semloc {
namespace {

using testing::RunCli;
using testing::TempDir;

TrialRecord Outcome(bool converged, bool success, double time_s, double error_m) {
  TrialRecord r;
  r.method = "amcl";
  r.summary.converged = converged;
  r.summary.success = success;
  if (converged) {
    r.summary.converged_iteration = 10;
    r.summary.time_to_convergence_s = time_s;
  }
  r.summary.final_error_m = error_m;
  return r;
}

TEST(ScenarioCheck, ExpectationsOverTrials) {
  const ScenarioExpectations e = ParseScenarioExpectations(
      YamlField::LoadString("localize: {method: amcl}\nseeds: 4\nlocalized_within_s: 30\n"
                            "final_error_max_m: 0.3\nno_wrong_convergence: true\n"
                            "min_success_rate: 0.5\n",
                            "s.yaml"),
      "/tmp");
  EXPECT_EQ(e.seeds, 4);
  EXPECT_EQ(e.map, "rasterized");
  EXPECT_FALSE(e.look_around);
  const TrialRecord fast = Outcome(true, true, 12.0, 0.1);
  const TrialRecord slow = Outcome(true, true, 45.0, 0.1);
  const TrialRecord off = Outcome(true, true, 12.0, 0.4);
  const TrialRecord wrong = Outcome(true, false, 8.0, 6.0);
  EXPECT_TRUE(TrialMeetsExpectations(e, fast));
  EXPECT_FALSE(TrialMeetsExpectations(e, slow));
  EXPECT_FALSE(TrialMeetsExpectations(e, off));
  EXPECT_FALSE(TrialMeetsExpectations(e, wrong));

  EXPECT_TRUE(EvaluateExpectations(e, {fast, fast, slow, off}).passed);  // 2 of 4 = 50 %
  const ExpectationVerdict few = EvaluateExpectations(e, {fast, slow, off, off});
  EXPECT_FALSE(few.passed);
  ASSERT_EQ(few.failures.size(), 1u);
  EXPECT_NE(few.failures[0].find("1 of 4"), std::string::npos) << few.failures[0];
  const ExpectationVerdict w = EvaluateExpectations(e, {fast, fast, fast, wrong});
  EXPECT_FALSE(w.passed);  // 75 % pass, but one wrong convergence is one too many
  EXPECT_EQ(w.wrong_convergences, 1);
}

TEST(ScenarioCheck, BadExpectationsNameTheField) {
  const auto parse = [](const std::string& text) {
    return ParseScenarioExpectations(YamlField::LoadString(text, "s.yaml"), "/tmp");
  };
  EXPECT_THROW(parse("seeds: 3\nfinal_error_max_m: 1\n"), InputError);  // no localize block
  EXPECT_THROW(parse("localize: {method: amcl}\n"), InputError);        // nothing expected
  EXPECT_TRUE(
      parse("localize: {method: amcl, look_around: true}\nfinal_error_max_m: 1\n").look_around);
  EXPECT_THROW(parse("localize: {method: amcl, look_around: 2}\nfinal_error_max_m: 1\n"),
               InputError);
  EXPECT_THROW(parse("localize: {method: amcl}\nseeds: 0\nfinal_error_max_m: 1\n"), InputError);
  try {
    parse("localize: {method: amcl}\nlocalised_within_s: 3\n");
    FAIL() << "a misspelt key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("localised_within_s"), std::string::npos) << e.what();
  }
}

std::string Scenario(const std::string& expect) {
  return "schema_version: 1\nname: tiny\ngenerate: {template: paper, seed: 1}\n"
         "start: [3.0, 3.0, 0.5]\ncontroller: {type: wander}\nduration_s: 30\nseed: 2\n"
         "expect:\n" +
         expect;
}

TEST(CliScenarioCheck, PassFailJUnitAndExitStatus) {
  TempDir d("scen");
  // The final estimate of any filter lies within 50 m in a 12 m x 14 m building: passes.
  testing::WriteFile(d.File("pass.yaml"),
                     Scenario("  localize: {method: amcl, particles: 1000}\n  seeds: 2\n"
                              "  final_error_max_m: 50\n"));
  // No filter converges within a millisecond of simulated time: fails.
  testing::WriteFile(d.File("fail.yaml"),
                     Scenario("  localize: {method: amcl, particles: 1000}\n  seeds: 2\n"
                              "  localized_within_s: 0.001\n"));
  const auto ok = RunCli("scenario check " + d.File("pass.yaml"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.out.rfind("PASS tiny:", 0), 0u) << ok.out;
  const auto bad = RunCli("scenario check " + d.File("pass.yaml") + " " + d.File("fail.yaml") +
                          " --junit " + d.File("junit.xml"));
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_NE(bad.out.find("FAIL tiny:"), std::string::npos) << bad.out;
  const std::string xml = testing::ReadFile(d.File("junit.xml"));
  EXPECT_NE(xml.find("tests=\"2\" failures=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<failure message=\"0 of 2 trials localized within"), std::string::npos)
      << xml;
  // Bad input is exit 2 and names the file and field.
  testing::WriteFile(d.File("typo.yaml"),
                     Scenario("  localize: {method: amcl}\n  final_eror_max_m: 1\n"));
  const auto typo = RunCli("scenario check " + d.File("typo.yaml"));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("typo.yaml"), std::string::npos) << typo.err;
  EXPECT_NE(typo.err.find("final_eror_max_m"), std::string::npos) << typo.err;
  testing::WriteFile(d.File("none.yaml"), "schema_version: 1\ngenerate: {template: paper}\n");
  EXPECT_EQ(RunCli("scenario check " + d.File("none.yaml")).exit_code, 2);
}

TEST(CliScenarioCheck, ShippedExamplesPass) {
  const std::string dir = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/";
  const auto r =
      RunCli("scenario check " + dir + "paper_amcl_check.yaml " + dir + "office_amcl_check.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

}  // namespace
}  // namespace semloc
