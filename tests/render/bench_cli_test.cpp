// `batchnav bench sensor` end to end: one JSON line per mode with the documented fields, and exit code 2
// with a clear message for bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/run_command.h"

namespace bn {
namespace {

using RunResult = testing::CommandResult;

RunResult RunBench(const std::string& args, bool with_stderr) {
  return testing::RunCommand(std::string(BN_BATCHNAV_EXE) + " bench " + args +
                             (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

TEST(BenchSensorCli, PrintsOneJsonLinePerMode) {
  const RunResult r = RunBench("sensor --threads 1 --seconds 0.05 --repeats 1 --width 30 --height 17 --slots 2", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<std::string> modes;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    modes.push_back(j.at("mode").get<std::string>());
    EXPECT_EQ(j.at("width"), 30);
    EXPECT_EQ(j.at("height"), 17);
    EXPECT_EQ(j.at("threads"), 1);
    EXPECT_GT(j.at("images_per_s").get<double>(), 0.0);
    EXPECT_NEAR(j.at("mrays_per_s").get<double>(), j.at("images_per_s").get<double>() * 30 * 17 * 1e-6, 1e-9);
    EXPECT_GT(j.at("triangles").get<int>(), 1000);
  }
  EXPECT_EQ(modes, (std::vector<std::string>{"single", "packet"}));
}

TEST(BenchSensorCli, UnknownModeExitsWith2) {
  const RunResult r = RunBench("warp-drive", true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown mode 'warp-drive'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sensor"), std::string::npos) << r.out;
}

TEST(BenchSensorCli, BadResolutionExitsWith2NamingTheField) {
  const RunResult r = RunBench("sensor --width 0 --seconds 0.01", true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("camera.width"), std::string::npos) << r.out;
}

TEST(BenchSensorCli, NonPositiveSecondsExitsWith2) {
  const RunResult r = RunBench("sensor --seconds 0", true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--seconds"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bn
