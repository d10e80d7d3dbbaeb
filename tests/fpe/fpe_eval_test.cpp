// FPE end to end through the evaluator on a generated 2-house dataset: it completes, lands between the
// random and oracle bounds, reports a privileged controller by default (and not with the own-map controller),
// and gives the same episodes whatever the thread count and batch size.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "src/data/episode_io.h"
#include "tests/common/error_cases.h"
#include "tests/fpe/fpe_fixture.h"

namespace bn {
namespace {

using fpe_testing::ComparableLines;
using fpe_testing::ReadLines;
using fpe_testing::RunSmall;
using fpe_testing::TmpDir;

// The default FPE config at 640 x 480, 2 threads, 8 slots (shared by two tests).
const EvalResult& DefaultRun() {
  static const EvalResult result = [] {
    auto r = RunSmall("fpe", TmpDir("fpe-t2-b8"), 2, 8);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : EvalResult{};
  }();
  return result;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FpeEval, CompletesBetweenRandomAndOracle) {
  const EvalResult& fpe = DefaultRun();
  ASSERT_EQ(fpe.summary.episodes, 20);
  EXPECT_EQ(fpe.summary.errors, 0);
  EXPECT_GT(fpe.summary.success_rate, 0.0);
  EXPECT_TRUE(fpe.privileged_controller);
  EXPECT_NE(ReadFile(fpe.summary_path).find("\"privileged_controller\": true"), std::string::npos);

  auto oracle = RunSmall("oracle", TmpDir("oracle"), 2, 8);
  auto random = RunSmall("random", TmpDir("random"), 2, 8);
  ASSERT_TRUE(oracle.ok() && random.ok());
  EXPECT_GE(oracle->summary.success_rate, fpe.summary.success_rate);
  EXPECT_GE(fpe.summary.success_rate, random->summary.success_rate);
  EXPECT_GT(fpe.summary.success_rate, random->summary.success_rate);  // strictly: FPE explores, random wanders

  // Per episode: every episode that outlived the initial scan planned, counts are consistent, and a success
  // or a timeout after detection means the goal was registered.
  int64_t plans = 0, empty = 0;
  for (const std::string& line : ReadLines(fpe.episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok()) << line;
    if (row->steps > 12) {
      EXPECT_GE(row->plans, 1) << line;
    }
    EXPECT_LE(row->empty_avm_plans, row->plans) << line;
    EXPECT_EQ(row->api_calls, 0);
    if (row->success > 0) {
      EXPECT_NE(row->failure_cause, "never_saw_target");
    }
    plans += row->plans;
    empty += row->empty_avm_plans;
  }
  EXPECT_GT(plans, 20);
  EXPECT_GT(empty, 0);  // approach plans record an empty action map
  EXPECT_LT(empty, plans);
  EXPECT_NEAR(fpe.summary.empty_avm_rate, static_cast<double>(empty) / static_cast<double>(plans), 1e-9);
}

TEST(FpeEval, SameEpisodesForAnyThreadsAndBatch) {
  const EvalResult& t2b8 = DefaultRun();
  auto t1b1 = RunSmall("fpe", TmpDir("fpe-t1-b1"), 1, 1);
  ASSERT_TRUE(t1b1.ok()) << t1b1.status().ToString();
  const auto a = ComparableLines(t1b1->episodes_path), b = ComparableLines(t2b8.episodes_path);
  EXPECT_EQ(a.size(), 20u);
  EXPECT_EQ(a, b);
}

TEST(FpeEval, MapControllerIsNotPrivilegedAndDeterministic) {
  const std::vector<std::string> set = {"policy.controller=map", "camera.width=320", "camera.height=240"};
  auto a = RunSmall("fpe", TmpDir("map-t2-b5"), 2, 5, set);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_FALSE(a->privileged_controller);
  EXPECT_NE(ReadFile(a->summary_path).find("\"privileged_controller\": false"), std::string::npos);
  EXPECT_EQ(a->summary.errors, 0);
  EXPECT_GT(a->summary.success_rate, 0.0);
  auto b = RunSmall("fpe", TmpDir("map-t1-b1"), 1, 1, set);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(ComparableLines(a->episodes_path), ComparableLines(b->episodes_path));
}

TEST(FpeEval, PaperSwitchesRun) {
  auto r = RunSmall("fpe", TmpDir("paper"), 2, 4,
                    {"policy.frontier=paper", "policy.normalization=paper", "policy.fusion=paper", "camera.width=320",
                     "camera.height=240"},
                    6);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->summary.episodes, 6);
  EXPECT_EQ(r->summary.errors, 0);
  for (const std::string& line : ReadLines(r->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok()) << line;
    if (row->steps > 12) {
      EXPECT_GE(row->plans, 1) << line;
    }
  }
  // The resolved config in summary.json records the switches.
  const std::string summary = ReadFile(r->summary_path);
  EXPECT_NE(summary.find("\"frontier\": \"paper\""), std::string::npos);
  EXPECT_NE(summary.find("\"fusion\": \"paper\""), std::string::npos);
}

TEST(FpeEval, TrackingOnlyGoalObjectsChangesNothing) {
  // configs/fpe.yaml remembers goal-class objects only (speed); the full memory must give the same episodes.
  const std::vector<std::string> small = {"camera.width=320", "camera.height=240"};
  std::vector<std::string> all = small;
  all.push_back("map.track_target_only=false");
  auto a = RunSmall("fpe", TmpDir("track-goals"), 2, 4, small, 8);
  auto b = RunSmall("fpe", TmpDir("track-all"), 2, 4, all, 8);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(ComparableLines(a->episodes_path).size(), 8u);
  EXPECT_EQ(ComparableLines(a->episodes_path), ComparableLines(b->episodes_path));
}

// ---- config keys (one test per bad input) ----

TEST(FpeConfig, DefaultConfigLoadsWithTheCodeDefaults) {
  auto c = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/fpe.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->get<std::string>("policy.name"), "fpe");
  EXPECT_EQ(c->get<std::string>("policy.frontier"), "code");
  EXPECT_EQ(c->get<std::string>("policy.controller"), "gt_follower");
  EXPECT_DOUBLE_EQ(c->get<double>("policy.r_fpe_m"), 0.2);
  EXPECT_EQ(c->get<int>("policy.scan_turns"), 12);
  EXPECT_DOUBLE_EQ(c->get<double>("map.resolution_m"), 0.05);
  EXPECT_DOUBLE_EQ(c->get<double>("map.grid_resolution_m"), 0.2);
  SimConfig sim;
  auto policy = MakePolicyFromConfig(*c, sim, 3);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ((*policy)->name(), "fpe");
  EXPECT_TRUE((*policy)->privileged());
}

// --set overrides of configs/fpe.yaml that must not load, and what the error names.
const testing::ErrorCase kBadFpeOverrides[] = {
    {"UnknownFrontierRuleNamesTheKey", "policy.frontier=contour", {"policy.frontier", "--set policy.frontier=contour"}},
    {"NonPositiveRadiusNamesTheKey", "policy.r_fpe_m=0", {"policy.r_fpe_m"}},
    {"GridFinerThanTheMapIsRejected", "map.grid_resolution_m=0.02", {"map.grid_resolution_m", "map.resolution_m"}},
    {"UnknownControllerNamesTheKey", "policy.controller=pid", {"policy.controller"}},
};

class FpeConfigBad : public ::testing::TestWithParam<testing::ErrorCase> {};

TEST_P(FpeConfigBad, IsRejected) {
  testing::ExpectErrorHas(LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/fpe.yaml", {GetParam().input}),
                          GetParam().message_has);
}

INSTANTIATE_TEST_SUITE_P(FpeConfig, FpeConfigBad, ::testing::ValuesIn(kBadFpeOverrides),
                         testing::CaseName<testing::ErrorCase>);

}  // namespace
}  // namespace bn
