// `semloc localize --log LOG --map MAPDIR --method amcl --start-scan K` on the real Intel log
// (skipped when ../shared/data/carmen is absent).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace semloc {
namespace {

using testing::RunCli;
using testing::TempDir;

std::string IntelLog() {
  return std::string(SEMLOC_SOURCE_DIR) + "/../shared/data/carmen/intel-corrected.log.gz";
}

TEST(CliLogReplay, StartScanBeginsTheReplayThereAndBadOnesExitTwo) {
  if (!std::filesystem::exists(IntelLog())) GTEST_SKIP() << IntelLog() << " is absent";
  TempDir d("cli_replay");
  const auto m =
      RunCli("map build --log " + IntelLog() + " --poses ground-truth -o " + d.File("map"));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const std::string base = "localize --log " + IntelLog() + " --map " + d.File("map") +
                           " --method amcl --particles 2000 --seed 1 --max-iterations 40 ";

  const auto r = RunCli(base + "--start-scan 540 --report " + d.File("r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadFile(d.File("r.json")));
  EXPECT_EQ(j["start_scan"].get<int>(), 540);
  EXPECT_EQ(j["iterations"].get<int>(), 40);
  EXPECT_EQ(j["max_weight"].size(), 40u);
  EXPECT_LE(j["scans_replayed"].get<int>(), 910 - 540);
  EXPECT_GT(j["distance_m"].get<double>(), 10.0);
  // The report's start is the corrected pose of scan 540, not of scan 0.
  const auto r0 = RunCli(base + "--start-scan 0 --report " + d.File("r0.json"));
  ASSERT_EQ(r0.exit_code, 0) << r0.err;
  const nlohmann::json j0 = nlohmann::json::parse(testing::ReadFile(d.File("r0.json")));
  EXPECT_NE(j0["start"], j["start"]);

  for (const std::string bad : {"--start-scan 910", "--start-scan -1", "--start-scan x"}) {
    const auto b = RunCli(base + bad + " --report " + d.File("bad.json"));
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.err;
    EXPECT_FALSE(std::filesystem::exists(d.File("bad.json"))) << bad;
  }
  const auto b = RunCli(base + "--start-scan 910 --report " + d.File("bad.json"));
  EXPECT_NE(b.err.find("--start-scan"), std::string::npos) << b.err;
  // A log holds its own motion: a look-around cannot be added to it.
  const auto turn = RunCli(base + "--look-around --report " + d.File("bad.json"));
  EXPECT_EQ(turn.exit_code, 2) << turn.err;
  EXPECT_NE(turn.err.find("--look-around"), std::string::npos) << turn.err;
  EXPECT_FALSE(std::filesystem::exists(d.File("bad.json")));
}

}  // namespace
}  // namespace semloc
