// SHF and LFG through the evaluator on a generated 2-house x 4-episode dataset at 160 x 120, with the LLM
// served by the in-process cooccurrence server: runs complete and pay for their calls, the episodes do not
// depend on threads, batch size or latency, and a failing server falls back to FPE's map.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/house_dataset.h"
#include "tests/common/test_datasets.h"
#include "src/eval/results.h"
#include "src/llm/server.h"

namespace bn {
namespace {

std::string TmpDir(const std::string& name) {
  // Per process: ctest runs the tests of one binary as parallel processes.
  const std::string dir = std::string(BN_TEST_TMP) + "/shf/" + std::to_string(getpid()) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

const std::string& Dataset() {
  static const std::string path = bn::testing::CachedHouseDataset(2, 4, 1);
  return path;
}

std::unique_ptr<llm::LlmServer> StartServer(double error_rate = 0, double latency_ms = 0, double jitter_ms = 0) {
  llm::LlmServerOptions o;
  o.cooccurrence_path = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";
  o.seed = 7;
  o.threads = 8;
  o.error_rate = error_rate;
  o.latency_ms = latency_ms;
  o.latency_jitter_ms = jitter_ms;
  auto s = llm::LlmServer::Start(o);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return s.ok() ? std::move(*s) : nullptr;
}

llm::LlmServer& Server() {
  static std::unique_ptr<llm::LlmServer> server = StartServer();
  return *server;
}

Result<EvalResult> RunConfig(const std::string& config_name, const std::string& out_dir, int threads, int batch,
                       const std::string& base_url, std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), {"dataset.path=" + Dataset(), "camera.width=160", "camera.height=120",
                                       "llm.base_url=" + base_url, "sim.max_steps=300"});
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/" + config_name + ".yaml", overrides);
  if (!config.ok()) return config.status();
  auto options = EvalOptionsFromConfig(*config);
  if (!options.ok()) return options.status();
  options->out_dir = out_dir;
  options->threads = threads;
  options->batch = batch;
  options->progress = false;
  return RunEvaluation(*options);
}

std::vector<EpisodeRow> Rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<EpisodeRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (row.ok()) rows.push_back(*row);
  }
  std::sort(rows.begin(), rows.end(), [](const EpisodeRow& a, const EpisodeRow& b) { return a.Key() < b.Key(); });
  return rows;
}

// episodes.jsonl lines with the timing fields zeroed, by episode.
std::vector<std::string> Comparable(const std::string& path) {
  std::vector<std::string> out;
  for (EpisodeRow row : Rows(path)) {
    row.wall_s = 0;
    row.llm_wait_s = 0;
    out.push_back(EpisodeRowToJson(row));
  }
  return out;
}

struct Totals {
  int64_t api_calls = 0, prompt_tokens = 0, completion_tokens = 0, fallbacks = 0, plans = 0;
  double cost_usd = 0;
};
Totals Sum(const std::vector<EpisodeRow>& rows) {
  Totals t;
  for (const auto& r : rows) {
    t.api_calls += r.api_calls;
    t.prompt_tokens += r.prompt_tokens;
    t.completion_tokens += r.completion_tokens;
    t.fallbacks += r.llm_fallbacks;
    t.plans += r.plans;
    t.cost_usd += r.cost_usd;
    EXPECT_EQ(r.api_calls % 2, 0) << "one positive and one negative request per LLM plan: " << r.episode_id;
    EXPECT_LE(r.empty_avm_plans, r.plans);
  }
  return t;
}

void ExpectPaidRun(const std::string& config_name) {
  auto t2 = RunConfig(config_name, TmpDir(config_name + "-t2-b4"), 2, 4, Server().base_url());
  ASSERT_TRUE(t2.ok()) << t2.status().ToString();
  EXPECT_EQ(t2->summary.episodes, 8);
  EXPECT_EQ(t2->summary.errors, 0);
  EXPECT_GT(t2->summary.success_rate, 0.0);
  const Totals t = Sum(Rows(t2->episodes_path));
  EXPECT_GT(t.api_calls, 0);
  EXPECT_GT(t.prompt_tokens, 0);
  EXPECT_GT(t.completion_tokens, 0);
  EXPECT_GT(t.cost_usd, 0.0);
  EXPECT_EQ(t.fallbacks, 0);

  // One thread, one slot, and a slower server with jitter: the same episodes (timing fields aside).
  auto slow = StartServer(0, 5, 10);
  ASSERT_NE(slow, nullptr);
  auto t1 = RunConfig(config_name, TmpDir(config_name + "-t1-b1"), 1, 1, slow->base_url());
  ASSERT_TRUE(t1.ok()) << t1.status().ToString();
  EXPECT_EQ(Comparable(t1->episodes_path), Comparable(t2->episodes_path));
}

TEST(ShfEval, PaysForLlmCallsSucceedsAndIsDeterministic) { ExpectPaidRun("shf"); }

TEST(LfgEval, PaysForLlmCallsSucceedsAndIsDeterministic) { ExpectPaidRun("lfg"); }

TEST(ShfEval, FailingServerFallsBackToTheFpeMap) {
  // Every request is an HTTP 500: each LLM plan counts a fallback and plans with FPE's 'Explore' map, so
  // the episodes are FPE's.
  auto broken = StartServer(1.0);
  ASSERT_NE(broken, nullptr);
  auto shf = RunConfig("shf", TmpDir("shf-broken"), 2, 4, broken->base_url(), {"llm.max_retries=0"});
  ASSERT_TRUE(shf.ok()) << shf.status().ToString();
  auto fpe = RunConfig("fpe", TmpDir("fpe-ref"), 2, 4, broken->base_url());
  ASSERT_TRUE(fpe.ok()) << fpe.status().ToString();
  const std::vector<EpisodeRow> a = Rows(shf->episodes_path), b = Rows(fpe->episodes_path);
  ASSERT_EQ(a.size(), b.size());
  const Totals t = Sum(a);
  EXPECT_GT(t.fallbacks, 0);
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
  auto code = RunConfig("shf", TmpDir("shf-code"), 2, 4, Server().base_url());
  auto paper = RunConfig("shf", TmpDir("shf-paper"), 2, 4, Server().base_url(), {"policy.rescale=paper", "policy.parse=tolerant"});
  ASSERT_TRUE(code.ok() && paper.ok());
  EXPECT_EQ(paper->summary.errors, 0);
  const Totals tc = Sum(Rows(code->episodes_path)), tp = Sum(Rows(paper->episodes_path));
  EXPECT_GT(tp.api_calls, 0);
  EXPECT_LT(paper->summary.empty_avm_rate, code->summary.empty_avm_rate);
  EXPECT_NE(Comparable(code->episodes_path), Comparable(paper->episodes_path));
}

TEST(ShfEval, ReplayFromTheCacheGivesTheSameEpisodesForFree) {
  const std::string cache = TmpDir("cache") + "/llm.sqlite";
  auto first = RunConfig("shf", TmpDir("shf-record"), 2, 4, Server().base_url(),
                         {"llm.cache_mode=read-write", "llm.cache_path=" + cache});
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // Replay-only (the cache key holds the endpoint, so the same server): a miss would be a fallback.
  auto replay = RunConfig("shf", TmpDir("shf-replay"), 1, 2, Server().base_url(),
                          {"llm.cache_mode=replay-only", "llm.cache_path=" + cache});
  ASSERT_TRUE(replay.ok()) << replay.status().ToString();
  const Totals a = Sum(Rows(first->episodes_path)), b = Sum(Rows(replay->episodes_path));
  EXPECT_GT(a.cost_usd, 0.0);
  EXPECT_EQ(b.cost_usd, 0.0);
  EXPECT_EQ(b.fallbacks, 0);
  EXPECT_EQ(a.api_calls, b.api_calls);
  std::vector<std::string> x, y;
  for (EpisodeRow r : Rows(first->episodes_path)) {
    r.wall_s = r.llm_wait_s = r.cost_usd = 0;
    x.push_back(EpisodeRowToJson(r));
  }
  for (EpisodeRow r : Rows(replay->episodes_path)) {
    r.wall_s = r.llm_wait_s = r.cost_usd = 0;
    y.push_back(EpisodeRowToJson(r));
  }
  EXPECT_EQ(x, y);
}

TEST(ShfEval, BadLlmConfigNamesTheKey) {
  auto r = RunConfig("shf", TmpDir("shf-bad"), 1, 1, Server().base_url(), {"llm.cache_mode=read-write"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cache"), std::string::npos) << r.status().ToString();
}

}  // namespace
}  // namespace bn
