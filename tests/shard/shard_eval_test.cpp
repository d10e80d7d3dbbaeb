// The issue's determinism test: FPE on 40 episodes unsharded vs --shard 0/3..2/3 + merge give the same
// episodes.jsonl rows (minus wall_s), the same summary metrics and the same tables.
#include <gtest/gtest.h>

#include "tests/shard/shard_fixture.h"

namespace bn {
namespace {

using testing::ComparableLines;
using testing::ComparableSummary;
using testing::ReadLines;
using testing::RunShard;
using testing::ShardTmp;

TEST(ShardEval, FpeShardedAndMergedEqualsOneRun) {
  // 4 houses x 10 episodes: 3 shards of 13/13/14 split two of the houses between shards.
  const std::string dataset = testing::CachedHouseDataset(4, 10, 5);
  const std::vector<std::string> set = {"dataset.path=" + dataset, "camera.width=160", "camera.height=120"};
  const std::string full_dir = ShardTmp("fpe-full");
  auto full = RunShard("configs/fpe.yaml", set, full_dir, std::nullopt, 2, 8);
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  ASSERT_EQ(ReadLines(full->episodes_path).size(), 40u);

  // Each shard with other threads and batch sizes than the unsharded run (and than each other).
  const std::string out = ShardTmp("fpe-sharded");
  const int threads[] = {1, 2, 2}, batches[] = {3, 16, 5};
  for (int i = 0; i < 3; ++i) {
    auto shard = RunShard("configs/fpe.yaml", set, out, ShardSpec{i, 3}, threads[i], batches[i]);
    ASSERT_TRUE(shard.ok()) << shard.status().ToString();
    EXPECT_EQ(shard->episodes_path, out + "/shards/" + std::to_string(i) + "-of-3/episodes.jsonl");
    EXPECT_EQ(ReadLines(shard->episodes_path).size(), i == 2 ? 14u : 13u);
  }
  MergeOptions merge;
  merge.inputs = {out};
  auto merged = MergeShards(merge);
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  ASSERT_TRUE(merged->complete);
  ASSERT_TRUE(merged->written);
  EXPECT_TRUE(merged->problems.empty());
  EXPECT_EQ(merged->merged_episodes, 40);

  EXPECT_EQ(ComparableLines(out + "/episodes.jsonl"), ComparableLines(full->episodes_path));
  EXPECT_EQ(ComparableSummary(out + "/summary.json"), ComparableSummary(full->summary_path));
  // run.json as the unsharded run's: the same config hash and episode selection (count and hash).
  const auto run_merged = testing::ReadJson(out + "/run.json"), run_full = testing::ReadJson(full_dir + "/run.json");
  EXPECT_EQ(run_merged["config_hash"], run_full["config_hash"]);
  EXPECT_EQ(run_merged["episodes"], run_full["episodes"]);
  // The tables too, once the wall-time fields are the same.
  RunSummary summary = merged->summary;
  summary.wall_s = full->summary.wall_s;
  summary.steps_per_s = full->summary.steps_per_s;
  EXPECT_EQ(FormatResultsTable(merged->method, summary, merged->privileged_controller), full->table);
  EXPECT_GT(full->summary.plans, 0);  // FPE planned: the rows carry the planner's counts

  // The merged file is in selection order (the order of the split file), whatever order the shards ran in.
  const auto lines = ReadLines(out + "/episodes.jsonl");
  std::vector<std::string> ids;
  for (const auto& line : lines)
    ids.push_back(EpisodeRowFromJson(line)->scene_id + "#" + EpisodeRowFromJson(line)->episode_id);
  auto selection = LoadDataset(dataset + "/episodes/val/val.json.gz");
  ASSERT_TRUE(selection.ok());
  ASSERT_EQ(selection->episodes.size(), ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(ids[i], selection->episodes[i].scene_id + "#" + selection->episodes[i].HabitatEpisodeId()) << i;
  }
  // Wall time: the per-shard values and their total.
  const auto j = testing::ReadJson(out + "/summary.json");
  ASSERT_EQ(j["merged"]["per_shard"].size(), 3u);
  double total = 0;
  for (const auto& s : j["merged"]["per_shard"]) total += s["wall_s"].get<double>();
  EXPECT_DOUBLE_EQ(j["wall_s"].get<double>(), total);
  EXPECT_TRUE(j["threads"].is_null());  // the shards used different thread counts
}

}  // namespace
}  // namespace bn
