#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "src/eval/results.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

TEST(Results, RowRoundTripsThroughJson) {
  EpisodeRow row;
  row.scene_id = "a/a.glb";
  row.episode_id = "4";
  row.object_category = "bed";
  row.success = 1;
  row.spl = 0.5;
  row.steps = 42;
  row.optimal_actions = 17;
  row.failure_cause = "success";
  row.cost_usd = 0.25;
  const std::string line = EpisodeRowToJson(row);
  EXPECT_NE(line.find("\"error\":null"), std::string::npos);
  auto back = EpisodeRowFromJson(line);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(EpisodeRowToJson(*back), line);
  row.error = "scene x.glb: not found";
  auto with_error = EpisodeRowFromJson(EpisodeRowToJson(row));
  ASSERT_TRUE(with_error.ok());
  EXPECT_EQ(*with_error->error, "scene x.glb: not found");
  EXPECT_FALSE(EpisodeRowFromJson("{\"episode_id\": \"1\"}").ok());
  EXPECT_FALSE(EpisodeRowFromJson("not json").ok());
}

TEST(Results, SummaryAveragesOverEpisodesWithoutError) {
  std::vector<EpisodeRow> rows(3);
  rows[0].success = 1;
  rows[0].spl = 0.8;
  rows[0].steps = 100;
  rows[0].plans = 4;
  rows[0].empty_avm_plans = 1;
  rows[1].success = 0;
  rows[1].steps = 500;
  rows[1].plans = 6;
  rows[1].empty_avm_plans = 3;
  rows[2].error = "bad";
  const RunSummary s = Summarize(rows, 10.0);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_EQ(s.errors, 1);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.spl, 0.4);
  EXPECT_DOUBLE_EQ(s.mean_steps, 300);
  EXPECT_DOUBLE_EQ(s.empty_avm_rate, 0.4);
  EXPECT_DOUBLE_EQ(s.steps_per_s, 60);
  const std::string table = FormatResultsTable("fpe", s, true);
  // Two episodes (SR 1 and 0): the resample means are 0, 0.5 and 1.
  EXPECT_NE(table.find("| fpe (GT follower) | 2 | 1 | 50.0 [0.0, 100.0] | 40.0 [0.0, 80.0] |"), std::string::npos)
      << table;
  // Table 5: 4 of 10 plans had an empty action value map; Table 2: runtime 10 s over 3 episodes.
  EXPECT_NE(table.find("| fpe (GT follower) | 10 | 4 | 40.0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 0.003 | 3.33 |"), std::string::npos) << table;
}

EpisodeRow Row(const std::string& scene, int id, const std::string& category, double success, const char* cause) {
  EpisodeRow r;
  r.scene_id = scene;
  r.episode_id = std::to_string(id);
  r.object_category = category;
  r.success = success;
  r.spl = 0.7 * success;
  r.soft_spl = 0.5 + 0.03 * id;
  r.aspl = 0.6 * success;
  r.steps = 40 + 10 * id;
  r.failure_cause = cause;
  return r;
}

TEST(Results, SummaryCountsFailureCausesAndCategories) {
  std::vector<EpisodeRow> rows{Row("a", 0, "bed", 1, "success"),
                               Row("a", 1, "bed", 0, "bad_stop"),
                               Row("a", 2, "chair", 0, "never_saw_target"),
                               Row("b", 0, "chair", 1, "success"),
                               Row("b", 1, "toilet", 0, "false_detection_stop"),
                               Row("b", 2, "sofa", 0, "error")};
  rows[5].error = "scene b.glb: not found";
  const RunSummary s = Summarize(rows, 1.0);
  const std::vector<std::pair<std::string, int64_t>> causes{
      {"success", 2}, {"bad_stop", 1}, {"never_saw_target", 1},    {"saw_target_not_reached", 0},
      {"timeout", 0}, {"error", 1},    {"false_detection_stop", 1}};
  EXPECT_EQ(s.failure_causes, causes);
  ASSERT_EQ(s.categories.size(), 4u);
  EXPECT_EQ(s.categories[0].category, "bed");
  EXPECT_EQ(s.categories[0].metrics.episodes, 2);
  EXPECT_DOUBLE_EQ(s.categories[0].metrics.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.categories[0].metrics.mean_steps, 45);
  EXPECT_EQ(s.categories[2].category, "sofa");  // only an error row: no metrics
  EXPECT_EQ(s.categories[2].metrics.errors, 1);
  EXPECT_TRUE(std::isnan(s.categories[2].metrics.success_rate));
  const std::string table = FormatResultsTable("fpe", s, false);
  EXPECT_NE(table.find("| fpe | 2 | 1 | 1 | 0 | 0 | 1 | 1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| bed | 2 | 0 | 50.0 | 35.0 | 51.5 | 30.0 | 45.0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| sofa | 0 | 1 | no episodes |"), std::string::npos) << table;
  const auto j = nlohmann::json::parse(SummaryJson(s, RunRecord{}));
  EXPECT_EQ(j["failure_causes"]["false_detection_stop"], 1);
  EXPECT_EQ(j["failure_causes"]["timeout"], 0);
  EXPECT_EQ(j["per_category"]["chair"]["episodes"], 2);
  EXPECT_TRUE(j["per_category"]["sofa"]["success_rate"].is_null());
  EXPECT_EQ(j["ci"]["resamples"], 2000);
}

TEST(Results, IntervalsDoNotDependOnTheOrderEpisodesFinishedIn) {
  std::vector<EpisodeRow> rows;
  for (int i = 0; i < 30; ++i) rows.push_back(Row(i % 2 ? "a" : "b", i, "bed", i % 3 == 0 ? 0 : 1, "success"));
  const RunSummary forward = Summarize(rows, 0);
  std::reverse(rows.begin(), rows.end());
  std::swap(rows[3], rows[17]);
  const RunSummary shuffled = Summarize(rows, 0);
  EXPECT_EQ(forward.success_rate_ci.lo, shuffled.success_rate_ci.lo);
  EXPECT_EQ(forward.success_rate_ci.hi, shuffled.success_rate_ci.hi);
  EXPECT_EQ(forward.soft_spl_ci.lo, shuffled.soft_spl_ci.lo);
  EXPECT_LT(forward.success_rate_ci.lo, forward.success_rate);
  EXPECT_GT(forward.success_rate_ci.hi, forward.success_rate);
  // The same intervals as the stats module on the canonical order.
  std::vector<double> spl;
  for (const EpisodeRow& r : CanonicalOrder(rows)) spl.push_back(r.spl);
  const stats::Interval direct = stats::BootstrapMeanCi(spl);
  EXPECT_EQ(forward.spl_ci.lo, direct.lo);
  EXPECT_EQ(forward.spl_ci.hi, direct.hi);
}

TEST(Results, NoEpisodeWithMetricsIsNullAndSaysSo) {
  std::vector<EpisodeRow> rows{Row("a", 0, "bed", 0, "error"), Row("a", 1, "bed", 0, "error"),
                               Row("a", 2, "bed", 0, "error")};
  rows[0].error = rows[1].error = "scene /d/a.glb: cannot open file";
  rows[2].error = "episode 2: start is off the navmesh";
  const RunSummary s = Summarize(rows, 2.0);
  EXPECT_FALSE(s.has_metrics());
  EXPECT_TRUE(std::isnan(s.success_rate) && std::isnan(s.mean_steps) && std::isnan(s.spl_ci.lo));
  const auto j = nlohmann::json::parse(SummaryJson(s, RunRecord{}));
  for (const char* key : {"success_rate", "spl", "soft_spl", "aspl", "mean_steps"})
    EXPECT_TRUE(j[key].is_null()) << key;
  EXPECT_TRUE(j["spl_ci"][0].is_null());
  EXPECT_EQ(j["errors"], 3);
  const std::string table = FormatResultsTable("fpe", s, false);
  EXPECT_NE(table.find("| fpe | 0 | 3 | no episodes | - | - | - |"), std::string::npos) << table;
  EXPECT_EQ(table.find("nan"), std::string::npos) << table;
  EXPECT_EQ(NoMetricReason(rows),
            "all 3 episodes failed: 2 x scene /d/a.glb: cannot open file; 1 x episode 2: start "
            "is off the navmesh");
  rows.pop_back();
  EXPECT_EQ(NoMetricReason(rows), "all 2 episodes failed: scene /d/a.glb: cannot open file");
  EXPECT_EQ(NoMetricReason({}), "no episode finished");
  rows.push_back(Row("a", 3, "bed", 1, "success"));
  EXPECT_EQ(NoMetricReason(rows), "");
  const RunSummary empty = Summarize({}, 0);
  EXPECT_TRUE(std::isnan(empty.success_rate));
  EXPECT_TRUE(empty.categories.empty());
}

TEST(Results, ProgressLineHasElapsedTimeAndNoEtaBeforeAnEpisodeFinished) {
  ProgressState p;
  p.total = 200;
  p.resumed = 20;
  p.done = 20;  // only resumed rows so far
  p.with_metrics = 20;
  p.success_sum = 10;
  p.spl_sum = 5;
  p.agent_steps = 1000;
  p.elapsed_s = 83;
  EXPECT_EQ(FormatProgressLine(p), "episodes 20/200  SR 0.500  SPL 0.250  12 agent-steps/s  elapsed 1m23s  ETA -");
  p.done = 30;  // 10 finished in 83 s: 170 more take 1411 s
  EXPECT_EQ(FormatProgressLine(p), "episodes 30/200  SR 0.500  SPL 0.250  12 agent-steps/s  elapsed 1m23s  ETA 23m31s");
  ProgressState start;
  start.total = 5;
  EXPECT_EQ(FormatProgressLine(start), "episodes 0/5  SR -  SPL -  0 agent-steps/s  elapsed 0s  ETA -");
  start.elapsed_s = 7300;
  start.done = 1;
  EXPECT_NE(FormatProgressLine(start).find("elapsed 2h01m40s  ETA 8h06m40s"), std::string::npos);
}

TEST(Results, EpisodeLogRejectsCorruptMiddleLine) {
  const std::string dir = testing::TmpDir("log-corrupt");
  {
    std::ofstream out(dir + "/episodes.jsonl");
    out << "garbage\n" << EpisodeRowToJson(EpisodeRow{}) << "\n";
  }
  auto log = EpisodeLog::Open(dir, /*resume=*/true);
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find("episodes.jsonl:1"), std::string::npos) << log.status().message();
}

}  // namespace
}  // namespace bn
