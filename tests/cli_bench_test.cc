// `semloc bench amcl` (CONTRACT.md): one JSON object on stdout with the contract's keys and the
// reference implementation's figures measured in the same run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace semloc {
namespace {

using testing::RunCli;

void ExpectPositiveByCount(const nlohmann::json& j, const std::string& key) {
  ASSERT_TRUE(j.contains(key)) << key;
  for (const char* n : {"2000", "10000", "30000"}) {
    ASSERT_TRUE(j[key].contains(n)) << key << "." << n;
    EXPECT_GT(j[key][n].get<double>(), 0.0) << key << "." << n;
  }
}

TEST(CliBench, AmclPrintsOneJsonObjectWithTheContractKeysAndTheReference) {
  const auto r = RunCli("bench amcl --quick");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // throws on anything but one object
  ASSERT_TRUE(j.is_object());
  EXPECT_GT(j["particle_beam_evals_per_s"].get<double>(), 0.0);
  EXPECT_EQ(j["beams"].get<int>(), 60);
  EXPECT_EQ(j["threads"].get<int>(), 1);
  ExpectPositiveByCount(j, "iteration_ms");
  ExpectPositiveByCount(j, "resample_ms");
  // Iterations cost more with more particles (global localization: no locality to help).
  EXPECT_LT(j["iteration_ms"]["2000"].get<double>(), j["iteration_ms"]["30000"].get<double>());

  ASSERT_TRUE(j.contains("reference"));
  const nlohmann::json& ref = j["reference"];
  EXPECT_GT(ref["particle_beam_evals_per_s"].get<double>(), 0.0);
  ExpectPositiveByCount(ref, "iteration_ms");
  ExpectPositiveByCount(ref, "resample_ms");
  const nlohmann::json& speedup = ref["speedup"];
  EXPECT_NEAR(
      speedup["particle_beam_evals_per_s"].get<double>(),
      j["particle_beam_evals_per_s"].get<double>() / ref["particle_beam_evals_per_s"].get<double>(),
      1e-6 * speedup["particle_beam_evals_per_s"].get<double>());
  ExpectPositiveByCount(speedup, "iteration_ms");
  ExpectPositiveByCount(speedup, "resample_ms");
}

TEST(CliBench, AmclOptionsAndBadUsage) {
  const auto r = RunCli("bench amcl --quick --no-reference --beams 30 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("reference"));
  EXPECT_EQ(j["beams"].get<int>(), 30);
  EXPECT_EQ(j["threads"].get<int>(), 2);
  ExpectPositiveByCount(j, "iteration_ms");

  for (const std::string bad : {"--threads 0", "--beams 1", "--repetitions 0", "--beams x"}) {
    const auto b = RunCli("bench amcl --quick --no-reference " + bad);
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_TRUE(b.out.empty()) << bad << ": " << b.out;
  }
  const auto h = RunCli("bench amcl --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--no-reference"), std::string::npos) << h.out;
}

}  // namespace
}  // namespace semloc
