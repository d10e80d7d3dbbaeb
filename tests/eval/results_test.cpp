#include <gtest/gtest.h>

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
  EXPECT_NE(table.find("| fpe (GT follower) | 2 | 1 | 50.0 | 40.0 |"), std::string::npos) << table;
  // Table 5: 4 of 10 plans had an empty action value map; Table 2: runtime 10 s over 3 episodes.
  EXPECT_NE(table.find("| fpe (GT follower) | 10 | 4 | 40.0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 0.003 | 3.33 |"), std::string::npos) << table;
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
