// `batchnav merge` and `eval --shard --resume` on oracle shards of a small dataset: what is missing, duplicated
// or inconsistent is named; merging is idempotent; nothing batchnav did not write is replaced.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "src/eval/results.h"
#include "tests/shard/shard_fixture.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

using testing::ReadFile;
using testing::ReadLines;
using testing::ShardTmp;
using testing::WriteFile;

const std::string& Dataset() {
  static const std::string path = testing::CachedHouseDataset(2, 10, 7);
  return path;
}

std::vector<std::string> Set(std::vector<std::string> extra = {}) {
  std::vector<std::string> set = {"dataset.path=" + Dataset(), "camera.width=160", "camera.height=120"};
  set.insert(set.end(), extra.begin(), extra.end());
  return set;
}

// Runs shards `which` of 3 of the oracle into `out`.
void RunShards(const std::string& out, std::vector<int> which = {0, 1, 2}, std::vector<std::string> extra = {}) {
  for (int i : which) {
    auto r = testing::RunShard("configs/oracle.yaml", Set(extra), out, ShardSpec{i, 3});
    ASSERT_TRUE(r.ok()) << r.status().ToString();
  }
}

std::string Shard(const std::string& out, int i) { return out + "/shards/" + std::to_string(i) + "-of-3"; }

Result<MergeResult> Merge(const std::string& dir, bool allow_partial = false) {
  MergeOptions o;
  o.inputs = {dir};
  o.allow_partial = allow_partial;
  return MergeShards(o);
}

std::string AllProblems(const MergeResult& r) {
  std::string text;
  for (const auto& p : r.problems) text += p + "\n";
  return text;
}

TEST(Merge, MissingShardIsNamedAndNothingIsWritten) {
  const std::string out = ShardTmp("missing-shard");
  RunShards(out, {0, 2});
  auto r = Merge(out);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->complete);
  EXPECT_FALSE(r->written);
  EXPECT_NE(AllProblems(*r).find("shard 1-of-3: not started"), std::string::npos) << AllProblems(*r);
  EXPECT_EQ(r->missing_episodes, 7);
  EXPECT_FALSE(std::filesystem::exists(out + "/episodes.jsonl"));
  ASSERT_EQ(r->shards.size(), 3u);
  EXPECT_TRUE(r->shards[0].complete);
  EXPECT_FALSE(r->shards[1].started);
  // --allow-partial merges the 13 there are and says so.
  auto partial = Merge(out, true);
  ASSERT_TRUE(partial.ok()) << partial.status().ToString();
  EXPECT_TRUE(partial->written);
  EXPECT_EQ(ReadLines(out + "/episodes.jsonl").size(), 13u);
  const auto j = testing::ReadJson(out + "/summary.json");
  EXPECT_FALSE(j["merged"]["complete"].get<bool>());
  EXPECT_EQ(j["merged"]["missing_episodes"].get<int>(), 7);
  EXPECT_EQ(j["episodes"].get<int>(), 13);
  // The CLI: exit 1 without --allow-partial, naming the shard on stderr.
  const std::string log = out + "/merge.log";
  const int status = std::system((std::string(BN_BATCHNAV_BIN) + " merge " + out + " > " + log + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(ReadFile(log).find("shard 1-of-3: not started"), std::string::npos) << ReadFile(log);
  // Running the missing shard completes the merge; the partial files are replaced.
  RunShards(out, {1});
  auto full = Merge(out);
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  EXPECT_TRUE(full->complete) << AllProblems(*full);
  EXPECT_EQ(ReadLines(out + "/episodes.jsonl").size(), 20u);
}

TEST(Merge, MissingAndDuplicatedEpisodesAreNamed) {
  const std::string out = ShardTmp("episodes");
  RunShards(out);
  // Shard 1 as a kill leaves it: two rows short, a torn line, no summary.json.
  auto lines = ReadLines(Shard(out, 1) + "/episodes.jsonl");
  ASSERT_EQ(lines.size(), 7u);
  const auto dropped_a = EpisodeRowFromJson(lines[5]), dropped_b = EpisodeRowFromJson(lines[6]);
  std::string kept;
  for (size_t i = 0; i < 5; ++i) kept += lines[i] + "\n";
  WriteFile(Shard(out, 1) + "/episodes.jsonl", kept + lines[6].substr(0, 20));
  std::filesystem::remove(Shard(out, 1) + "/summary.json");
  // Shard 2's file gets a second copy of one of its rows.
  const auto lines2 = ReadLines(Shard(out, 2) + "/episodes.jsonl");
  WriteFile(Shard(out, 2) + "/episodes.jsonl", ReadFile(Shard(out, 2) + "/episodes.jsonl") + lines2[0] + "\n");
  const auto duplicated = EpisodeRowFromJson(lines2[0]);

  auto r = Merge(out);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->written);
  const std::string problems = AllProblems(*r);
  EXPECT_NE(problems.find("2 of 7 episodes missing"), std::string::npos) << problems;
  EXPECT_NE(problems.find("episode " + dropped_a->episode_id + " of " + dropped_a->scene_id), std::string::npos)
      << problems;
  EXPECT_NE(problems.find("episode " + dropped_b->episode_id + " of " + dropped_b->scene_id), std::string::npos)
      << problems;
  EXPECT_NE(problems.find("--shard 1/3 --resume"), std::string::npos) << problems;
  EXPECT_NE(problems.find("episode " + duplicated->episode_id + " of " + duplicated->scene_id + ": more than one row"),
            std::string::npos)
      << problems;
  EXPECT_EQ(r->missing_episodes, 2);
  EXPECT_EQ(r->duplicate_rows, 1);

  // --resume runs only the missing two, drops the torn line and writes the summary; the merge is then whole
  // once the duplicate is gone.
  auto resumed = testing::RunShard("configs/oracle.yaml", Set(), out, ShardSpec{1, 3}, 2, 4, /*resume=*/true);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_EQ(testing::ReadJson(Shard(out, 1) + "/summary.json")["resumed_episodes"].get<int>(), 5);
  EXPECT_EQ(ReadLines(Shard(out, 1) + "/episodes.jsonl").size(), 7u);
  std::string fixed;
  for (const auto& line : lines2) fixed += line + "\n";
  WriteFile(Shard(out, 2) + "/episodes.jsonl", fixed);
  auto whole = Merge(out);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  EXPECT_TRUE(whole->complete) << AllProblems(*whole);
  // And it equals an unsharded run.
  auto one = testing::RunShard("configs/oracle.yaml", Set(), ShardTmp("episodes-one"), std::nullopt);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(testing::ComparableLines(out + "/episodes.jsonl"), testing::ComparableLines(one->episodes_path));
  // agent_steps counts the steps each invocation took, so a resumed shard counts only its last two episodes.
  auto merged_summary = testing::ComparableSummary(out + "/summary.json"),
       one_summary = testing::ComparableSummary(one->summary_path);
  merged_summary.erase("agent_steps");
  one_summary.erase("agent_steps");
  EXPECT_EQ(merged_summary, one_summary);
}

TEST(Merge, IsIdempotentAndReadsOnlyShards) {
  const std::string out = ShardTmp("idempotent");
  RunShards(out);
  const std::string shard0 = ReadFile(Shard(out, 0) + "/episodes.jsonl");
  ASSERT_TRUE(Merge(out).ok());
  const std::string episodes = ReadFile(out + "/episodes.jsonl"), summary = ReadFile(out + "/summary.json");
  auto again = Merge(out);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->complete);
  EXPECT_EQ(ReadFile(out + "/episodes.jsonl"), episodes);
  EXPECT_EQ(ReadFile(out + "/summary.json"), summary);
  EXPECT_EQ(ReadFile(Shard(out, 0) + "/episodes.jsonl"), shard0);
  // Shard folders given one by one, merged elsewhere: the same rows.
  MergeOptions o;
  o.inputs = {Shard(out, 2), Shard(out, 0), Shard(out, 1)};
  o.out_dir = ShardTmp("idempotent-elsewhere");
  auto elsewhere = MergeShards(o);
  ASSERT_TRUE(elsewhere.ok()) << elsewhere.status().ToString();
  EXPECT_EQ(ReadFile(o.out_dir + "/episodes.jsonl"), episodes);
  o.out_dir.clear();
  auto no_out = MergeShards(o);
  ASSERT_FALSE(no_out.ok());
  EXPECT_NE(no_out.status().message().find("--out is required"), std::string::npos);
}

TEST(Merge, NeverReplacesResultsItDidNotWrite) {
  const std::string out = ShardTmp("foreign");
  auto one = testing::RunShard("configs/oracle.yaml", Set(), out, std::nullopt);  // an unsharded run in <out>
  ASSERT_TRUE(one.ok());
  RunShards(out);
  const std::string before = ReadFile(out + "/episodes.jsonl");
  auto r = Merge(out);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("was not written by `batchnav merge`"), std::string::npos)
      << r.status().message();
  EXPECT_EQ(ReadFile(out + "/episodes.jsonl"), before);
}

TEST(Merge, ShardsOfDifferentRunsAreRefused) {
  const std::string a = ShardTmp("run-a"), b = ShardTmp("run-b");
  RunShards(a, {0, 1});
  RunShards(b, {2}, {"sim.max_steps=300"});
  MergeOptions o;
  o.inputs = {Shard(a, 0), Shard(a, 1), Shard(b, 2)};
  o.out_dir = ShardTmp("run-ab");
  auto r = MergeShards(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("different configs"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("sim.max_steps (500 vs 300)"), std::string::npos) << r.status().message();
  // Another split of the same run in the same folder.
  auto other = testing::RunShard("configs/oracle.yaml", Set(), a, ShardSpec{0, 2});
  ASSERT_TRUE(other.ok());
  auto mixed = Merge(a);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("shards of different splits"), std::string::npos) << mixed.status().message();
  // A shard given twice.
  o.inputs = {Shard(a, 0), Shard(a, 0)};
  auto twice = MergeShards(o);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("given twice"), std::string::npos) << twice.status().message();
  // Not a shard folder at all.
  o.inputs = {Dataset()};
  auto not_shards = MergeShards(o);
  ASSERT_FALSE(not_shards.ok());
  EXPECT_NE(not_shards.status().message().find("neither a shard folder"), std::string::npos);
}

TEST(ShardResume, CompleteShardIsKeptAndOtherConfigsAreRefused) {
  const std::string out = ShardTmp("resume");
  RunShards(out, {1});
  const std::string summary = ReadFile(Shard(out, 1) + "/summary.json");
  auto again = testing::RunShard("configs/oracle.yaml", Set(), out, ShardSpec{1, 3}, 1, 2, /*resume=*/true);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_TRUE(again->already_complete);
  EXPECT_EQ(again->summary.episodes, 7);
  EXPECT_EQ(ReadFile(Shard(out, 1) + "/summary.json"), summary);  // its timings survive a resubmission
  // The same shard folder under another config is refused, naming the file.
  auto other = testing::RunShard("configs/oracle.yaml", Set({"sim.max_steps=300"}), out, ShardSpec{1, 3}, 2, 4, true);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("shard.json was written by a different run"), std::string::npos)
      << other.status().message();
  {  // Two runs never write into one shard folder at once.
    auto lock = OutputLock::Acquire(Shard(out, 0));
    ASSERT_TRUE(lock.ok());
    auto blocked = testing::RunShard("configs/oracle.yaml", Set(), out, ShardSpec{0, 3}, 2, 4, true);
    ASSERT_FALSE(blocked.ok());
    EXPECT_NE(blocked.status().message().find("another batchnav eval is writing"), std::string::npos);
  }
  // The lock file exists only while held; one a killed run left behind (unlocked) does not block the next run.
  EXPECT_FALSE(fs::exists(Shard(out, 0) + "/eval.lock"));
  WriteFile(Shard(out, 0) + "/eval.lock", "");
  auto after_kill = testing::RunShard("configs/oracle.yaml", Set(), out, ShardSpec{0, 3}, 2, 4, true);
  ASSERT_TRUE(after_kill.ok()) << after_kill.status().ToString();
  EXPECT_FALSE(fs::exists(Shard(out, 0) + "/eval.lock"));
}

}  // namespace
}  // namespace bn
