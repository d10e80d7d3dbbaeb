// SHF and LFG through the evaluator on a generated 2-house x 4-episode dataset at 160 x 120, with the LLM
// served by the in-process cooccurrence server: runs complete and pay for their calls, the episodes do not
// depend on threads, batch size or latency, and a failing server falls back to FPE's map.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/eval/results.h"
#include "tests/common/eval_run.h"
#include "tests/common/llm_eval_fixture.h"

namespace bn {
namespace {

using bn::testing::ComparableRows;
using bn::testing::EpisodeRows;
using bn::testing::RunLlmConfig;
using bn::testing::SharedCooccurrenceServer;
using bn::testing::StartCooccurrenceServer;

std::string TmpDir(const std::string& name) { return bn::testing::ScratchDir("shf", name); }

RunSummary Sum(const std::vector<EpisodeRow>& rows) {
  for (const auto& r : rows) {
    EXPECT_EQ(r.api_calls % 2, 0) << "one positive and one negative request per LLM plan: " << r.episode_id;
  }
  return bn::testing::SummarizeRows(rows);
}

void ExpectPaidRun(const std::string& config_name) {
  auto t2 = RunLlmConfig(config_name, TmpDir(config_name + "-t2-b4"), 2, 4, SharedCooccurrenceServer().base_url());
  ASSERT_TRUE(t2.ok()) << t2.status().ToString();
  EXPECT_EQ(t2->summary.episodes, 8);
  EXPECT_EQ(t2->summary.errors, 0);
  EXPECT_GT(t2->summary.success_rate, 0.0);
  const RunSummary t = Sum(EpisodeRows(t2->episodes_path));
  EXPECT_GT(t.api_calls, 0);
  EXPECT_GT(t.prompt_tokens, 0);
  EXPECT_GT(t.completion_tokens, 0);
  EXPECT_GT(t.cost_usd, 0.0);
  EXPECT_EQ(t.llm_fallbacks, 0);

  // One thread, one slot, and a slower server with jitter: the same episodes (timing fields aside).
  auto slow = StartCooccurrenceServer(0, 5, 10);
  ASSERT_NE(slow, nullptr);
  auto t1 = RunLlmConfig(config_name, TmpDir(config_name + "-t1-b1"), 1, 1, slow->base_url());
  ASSERT_TRUE(t1.ok()) << t1.status().ToString();
  EXPECT_EQ(ComparableRows(t1->episodes_path), ComparableRows(t2->episodes_path));
}

TEST(ShfEval, PaysForLlmCallsSucceedsAndIsDeterministic) { ExpectPaidRun("shf"); }

TEST(LfgEval, PaysForLlmCallsSucceedsAndIsDeterministic) { ExpectPaidRun("lfg"); }

TEST(ShfEval, FailingServerFallsBackToTheFpeMap) {
  // Every request is an HTTP 500: each LLM plan counts a fallback and plans with FPE's 'Explore' map, so
  // the episodes are FPE's.
  auto broken = StartCooccurrenceServer(1.0);
  ASSERT_NE(broken, nullptr);
  auto shf = RunLlmConfig("shf", TmpDir("shf-broken"), 2, 4, broken->base_url(), {"llm.max_retries=0"});
  ASSERT_TRUE(shf.ok()) << shf.status().ToString();
  auto fpe = RunLlmConfig("fpe", TmpDir("fpe-ref"), 2, 4, broken->base_url());
  ASSERT_TRUE(fpe.ok()) << fpe.status().ToString();
  const std::vector<EpisodeRow> a = EpisodeRows(shf->episodes_path), b = EpisodeRows(fpe->episodes_path);
  ASSERT_EQ(a.size(), b.size());
  const RunSummary t = Sum(a);
  EXPECT_GT(t.llm_fallbacks, 0);
  EXPECT_GT(t.api_calls, 0);
  EXPECT_EQ(t.cost_usd, 0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].episode_id, b[i].episode_id);
    EXPECT_EQ(a[i].steps, b[i].steps) << a[i].episode_id;
    EXPECT_EQ(a[i].success, b[i].success) << a[i].episode_id;
    EXPECT_EQ(a[i].plans, b[i].plans) << a[i].episode_id;
    EXPECT_EQ(a[i].llm_retries, 0) << a[i].episode_id;
    EXPECT_EQ(a[i].api_calls, 2 * a[i].llm_fallbacks) << a[i].episode_id;
  }
}

TEST(ShfEval, PaperRescaleLeavesFewerEmptyActionMaps) {
  // code: min-max over clusters, so a lone cluster or a tie gives an all-zero map; paper: alpha = (H + k)/2k
  // is zero only when all k samples vote against a cluster and none for it.
  auto code = RunLlmConfig("shf", TmpDir("shf-code"), 2, 4, SharedCooccurrenceServer().base_url());
  auto paper = RunLlmConfig("shf", TmpDir("shf-paper"), 2, 4, SharedCooccurrenceServer().base_url(),
                            {"policy.rescale=paper", "policy.parse=tolerant"});
  ASSERT_TRUE(code.ok() && paper.ok());
  EXPECT_EQ(paper->summary.errors, 0);
  const RunSummary tc = Sum(EpisodeRows(code->episodes_path)), tp = Sum(EpisodeRows(paper->episodes_path));
  EXPECT_GT(tc.api_calls, 0);
  EXPECT_GT(tp.api_calls, 0);
  EXPECT_LT(paper->summary.empty_avm_rate, code->summary.empty_avm_rate);
  EXPECT_NE(ComparableRows(code->episodes_path), ComparableRows(paper->episodes_path));
}

// configs/lfg_paper.yaml (SHF without the trajectory map, the paper's LFG) plans differently from SHF on the
// same episodes and LLM; switching the trajectory map back on gives SHF's rows again.
TEST(ShfEval, PaperLfgDropsTheTrajectoryMap) {
  auto shf = RunLlmConfig("shf", TmpDir("shf-ref"), 2, 4, SharedCooccurrenceServer().base_url());
  auto lfg = RunLlmConfig("lfg_paper", TmpDir("lfg-paper"), 2, 4, SharedCooccurrenceServer().base_url());
  auto back = RunLlmConfig("lfg_paper", TmpDir("lfg-paper-h"), 2, 4, SharedCooccurrenceServer().base_url(),
                           {"policy.value_maps.trajectory=true"});
  ASSERT_TRUE(shf.ok() && lfg.ok() && back.ok());
  EXPECT_NE(ComparableRows(lfg->episodes_path), ComparableRows(shf->episodes_path));
  EXPECT_EQ(ComparableRows(back->episodes_path), ComparableRows(shf->episodes_path));
}

TEST(ShfEval, ReplayFromTheCacheGivesTheSameEpisodesForFree) {
  const std::string cache = TmpDir("cache") + "/llm.sqlite";
  auto first = RunLlmConfig("shf", TmpDir("shf-record"), 2, 4, SharedCooccurrenceServer().base_url(),
                            {"llm.cache_mode=read-write", "llm.cache_path=" + cache});
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // Replay-only (the cache key holds the endpoint, so the same server): a miss would be a fallback.
  auto replay = RunLlmConfig("shf", TmpDir("shf-replay"), 1, 2, SharedCooccurrenceServer().base_url(),
                             {"llm.cache_mode=replay-only", "llm.cache_path=" + cache});
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  const RunSummary a = Sum(EpisodeRows(first->episodes_path)), b = Sum(EpisodeRows(replay->episodes_path));
  EXPECT_GT(a.cost_usd, 0.0);
  EXPECT_EQ(b.cost_usd, 0.0);
  EXPECT_EQ(b.llm_fallbacks, 0);
  EXPECT_EQ(a.api_calls, b.api_calls);
  std::vector<std::string> x, y;
  for (EpisodeRow r : EpisodeRows(first->episodes_path)) {
    r.wall_s = r.llm_wait_s = r.cost_usd = 0;
    x.push_back(EpisodeRowToJson(r));
  }
  for (EpisodeRow r : EpisodeRows(replay->episodes_path)) {
    r.wall_s = r.llm_wait_s = r.cost_usd = 0;
    y.push_back(EpisodeRowToJson(r));
  }
  EXPECT_EQ(x, y);
}

TEST(ShfEval, BadLlmConfigNamesTheKey) {
  auto r = RunLlmConfig("shf", TmpDir("shf-bad"), 1, 1, SharedCooccurrenceServer().base_url(),
                        {"llm.cache_mode=read-write"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cache"), std::string::npos) << r.status().ToString();
}

}  // namespace
}  // namespace bn
