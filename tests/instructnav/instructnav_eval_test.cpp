// InstructNav-GT through the evaluator on a generated 2-house x 4-episode dataset at 160 x 120: against the
// in-process cooccurrence LlmServer (runs complete, pay for their calls, do not depend on threads, batch size
// or latency; a failing server falls back and is counted) and against a scripted server (the panorama really
// goes out as a JPEG data URL, the space-stripping switch, the re-asks on unparsable replies).
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/results.h"
#include "src/llm/server.h"
#include "tests/common/test_datasets.h"
#include "tests/instructnav/scripted_server.h"

namespace bn {
namespace {

constexpr int kWidth = 160, kHeight = 120;

std::string TmpDir(const std::string& name) {
  // Per process: ctest runs the tests of one binary as parallel processes.
  const std::string dir = std::string(BN_TEST_TMP) + "/instructnav/" + std::to_string(getpid()) + "/" + name;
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

Result<EvalResult> RunInav(const std::string& out_dir, int threads, int batch, const std::string& base_url,
                       std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), {"dataset.path=" + Dataset(), "camera.width=" + std::to_string(kWidth),
                                       "camera.height=" + std::to_string(kHeight), "llm.base_url=" + base_url,
                                       "sim.max_steps=300"});
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/instructnav_gt.yaml", overrides);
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
  std::vector<EpisodeRow> rows;
  for (const std::string& line : bn::testing::ReadLines(path)) {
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
  int64_t api_calls = 0, prompt_tokens = 0, completion_tokens = 0, fallbacks = 0, plans = 0, empty = 0;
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
    t.empty += r.empty_avm_plans;
    t.cost_usd += r.cost_usd;
    EXPECT_LE(r.empty_avm_plans, r.plans);
  }
  return t;
}

TEST(InstructNavEval, PaysForLlmCallsSucceedsAndIsDeterministic) {
  auto t2 = RunInav(TmpDir("t2-b4"), 2, 4, Server().base_url());
  ASSERT_TRUE(t2.ok()) << t2.status().ToString();
  EXPECT_EQ(t2->summary.episodes, 8);
  EXPECT_EQ(t2->summary.errors, 0);
  EXPECT_TRUE(t2->privileged_controller);
  const std::vector<EpisodeRow> rows = Rows(t2->episodes_path);
  const Totals t = Sum(rows);
  EXPECT_GT(t.plans, 8);
  EXPECT_GT(t.api_calls, t.plans);  // a DCoN and an intuition request per plan
  EXPECT_GT(t.prompt_tokens, 0);
  EXPECT_GT(t.completion_tokens, 0);
  EXPECT_GT(t.cost_usd, 0.0);
  EXPECT_EQ(t.fallbacks, 0);
  EXPECT_GT(t2->summary.success_rate, 0.0);
  for (const auto& r : rows) EXPECT_EQ(r.api_calls % 2, 0) << "DCoN + intuition per plan: " << r.episode_id;

  // One thread, one slot, and a slower server with jitter: the same episodes (timing fields aside).
  auto slow = StartServer(0, 5, 10);
  ASSERT_NE(slow, nullptr);
  auto t1 = RunInav(TmpDir("t1-b1"), 1, 1, slow->base_url());
  ASSERT_TRUE(t1.ok()) << t1.status().ToString();
  EXPECT_EQ(Comparable(t1->episodes_path), Comparable(t2->episodes_path));
}

TEST(InstructNavEval, FailingServerFallsBackAndCountsIt) {
  // Every request is an HTTP 500 (no client retries): each question burns its 10 attempts, then the DCoN
  // falls back to Action/Landmark None and the intuition to a random view.
  auto broken = StartServer(1.0);
  ASSERT_NE(broken, nullptr);
  auto r = RunInav(TmpDir("broken"), 2, 4, broken->base_url(), {"llm.max_retries=0", "sim.max_steps=120"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->summary.errors, 0);
  const std::vector<EpisodeRow> rows = Rows(r->episodes_path);
  const Totals t = Sum(rows);
  EXPECT_GT(t.fallbacks, 0);
  EXPECT_EQ(t.cost_usd, 0.0);
  for (const auto& row : rows) {
    EXPECT_EQ(row.api_calls, 10 * row.llm_fallbacks) << row.episode_id;
    EXPECT_EQ(row.llm_fallbacks % 2, 0) << "a DCoN and an intuition fallback per plan: " << row.episode_id;
    EXPECT_LE(row.llm_fallbacks, 2 * row.plans) << row.episode_id;
    EXPECT_EQ(row.llm_retries, 0) << row.episode_id;
  }
  // Action None selects no action map: the normal plans' AVMs are empty (failure plans use 'Explore').
  EXPECT_GE(t.empty, t.plans - t.plans / 10) << t.plans;
}

// ------------------------------------------------------------------------------------- scripted replies

const char* kExplore = "Answer={'Reason':'the bed is near', 'Action':'Explore', 'Landmark':'bed', 'Flag':False}";
const char* kDirection3 = "Thinking Process: open space on the right.\nJudgement: Direction 3";

std::string Base64Decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  int buf = 0, bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    buf = (buf << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((buf >> bits) & 0xff));
    }
  }
  return out;
}

TEST(InstructNavEval, PanoramaGoesOutAsAJpegDataUrlAfterEachDcon) {
  bn::testing::ScriptedLlmServer server([](const bn::testing::ScriptedLlmServer::Request& q, int) { return std::string(q.intuition ? kDirection3 : kExplore); });
  auto r = RunInav(TmpDir("panorama"), 2, 4, server.base_url(), {"sim.max_steps=100"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const auto requests = server.requests();
  int dcon = 0, intuition = 0;
  for (const auto& q : requests) {
    if (!q.intuition) {
      ++dcon;
      EXPECT_TRUE(q.image_urls.empty());
      EXPECT_NE(q.user_text.find("<Navigation Instruction>:Find the <"), std::string::npos);
      continue;
    }
    ++intuition;
    // The sub-instruction is the Action-Landmark the DCoN just answered.
    EXPECT_NE(q.user_text.find("<Sub Instruction>:Explore-bed"), std::string::npos) << q.user_text;
    ASSERT_EQ(q.image_urls.size(), 1u);
    const std::string prefix = "data:image/jpeg;base64,";
    ASSERT_EQ(q.image_urls[0].compare(0, prefix.size(), prefix), 0);
    const std::string jpeg = Base64Decode(q.image_urls[0].substr(prefix.size()));
    const cv::Mat img = cv::imdecode(std::vector<uint8_t>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.cols, 3 * kWidth + 40);
    EXPECT_EQ(img.rows, 2 * kHeight + 30);
  }
  EXPECT_GT(dcon, 8);
  EXPECT_EQ(dcon, intuition);
  const Totals t = Sum(Rows(r->episodes_path));
  EXPECT_EQ(t.api_calls, static_cast<int64_t>(requests.size()));
  EXPECT_EQ(t.prompt_tokens, 100 * t.api_calls);
  EXPECT_EQ(t.fallbacks, 0);
  // 'Explore' is FPE's frontier map: rarely empty.
  EXPECT_LT(t.empty, t.plans);

  // Without the intuition call (the scrutinized code): one DCoN request per plan, no image.
  bn::testing::ScriptedLlmServer text_only([](const bn::testing::ScriptedLlmServer::Request& q, int) { return std::string(q.intuition ? kDirection3 : kExplore); });
  auto off = RunInav(TmpDir("no-intuition"), 2, 4, text_only.base_url(), {"sim.max_steps=100", "policy.intuition=false"});
  ASSERT_TRUE(off.ok()) << off.status().ToString();
  for (const auto& q : text_only.requests()) {
    EXPECT_FALSE(q.intuition);
    EXPECT_TRUE(q.image_urls.empty());
  }
  const Totals o = Sum(Rows(off->episodes_path));
  EXPECT_EQ(o.api_calls, static_cast<int64_t>(text_only.requests().size()));
  EXPECT_GT(o.api_calls, 0);
  EXPECT_LE(o.api_calls, o.plans);
  EXPECT_NE(Comparable(off->episodes_path), Comparable(r->episodes_path));
}

TEST(InstructNavEval, SpaceStrippingDecidesWhetherMoveForwardHasAMap) {
  const char* move = "Answer={'Reason':'go on', 'Action':'Move Forward', 'Landmark':'bed', 'Flag':False}";
  auto reply = [move](const bn::testing::ScriptedLlmServer::Request& q, int) { return std::string(q.intuition ? kDirection3 : move); };
  // The code: 'MoveForward' names no action map, so every normal plan's AVM is empty (a failure plan after a
  // controller error uses the 'Explore' map and may not be).
  bn::testing::ScriptedLlmServer a(reply);
  auto code = RunInav(TmpDir("strip"), 2, 4, a.base_url(), {"sim.max_steps=100"});
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  const Totals tc = Sum(Rows(code->episodes_path));
  EXPECT_GT(tc.plans, 8);
  EXPECT_GE(tc.empty, tc.plans - tc.plans / 10) << tc.plans;
  // The switch: spaces kept, 'Move Forward' is Move_Forward and paints the view ahead.
  bn::testing::ScriptedLlmServer b(reply);
  auto kept = RunInav(TmpDir("keep"), 2, 4, b.base_url(), {"sim.max_steps=100", "policy.strip_spaces=false"});
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  const Totals tk = Sum(Rows(kept->episodes_path));
  EXPECT_GT(tk.plans, 8);
  EXPECT_LE(2 * tk.empty, tk.plans) << tk.empty << " of " << tk.plans;
}

TEST(InstructNavEval, UnparsableRepliesAreAskedAgainThenFallBack) {
  // DCoN never parses (no braces): max_parse_attempts requests, then Action/Landmark None; the intuition
  // answers "Stop" (no "Judgement: Direction"): re-asked, then a random view.
  auto reply = [](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? "Thinking Process: here.\nJudgement: Stop" : "I would explore the house.");
  };
  bn::testing::ScriptedLlmServer server(reply);
  auto r = RunInav(TmpDir("reask"), 2, 4, server.base_url(), {"sim.max_steps=100", "policy.max_parse_attempts=3"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  int dcon = 0, intuition = 0;
  for (const auto& q : server.requests()) {
    if (q.intuition) {
      ++intuition;
      EXPECT_NE(q.user_text.find("<Sub Instruction>:None-None"), std::string::npos) << q.user_text;
    } else {
      ++dcon;
    }
  }
  EXPECT_GT(dcon, 0);
  EXPECT_EQ(dcon, intuition);
  EXPECT_EQ(dcon % 3, 0);
  for (const auto& row : Rows(r->episodes_path)) {
    // Per LLM plan: 3 DCoN + 3 intuition requests and one fallback each.
    EXPECT_EQ(row.api_calls, 3 * row.llm_fallbacks) << row.episode_id;
    EXPECT_EQ(row.llm_fallbacks % 2, 0) << row.episode_id;
  }
  // The tolerant parser does not rescue prose without a dict either, but a markdown-fenced dict it does.
  bn::testing::ScriptedLlmServer fenced([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? "**Judgement:** Direction 11"
                                 : "```json\nAnswer={\"Reason\": \"x\", \"Action\": \"Explore\", \"Landmark\": \"bed\", \"Flag\": false}\n```");
  });
  auto strict = RunInav(TmpDir("fenced-strict"), 2, 4, fenced.base_url(), {"sim.max_steps=60", "policy.max_parse_attempts=2"});
  ASSERT_TRUE(strict.ok());
  EXPECT_GT(Sum(Rows(strict->episodes_path)).fallbacks, 0);  // JSON false is not a Python literal; no 'Judgement: Direction'
  bn::testing::ScriptedLlmServer fenced2([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? "**Judgement:** Direction 11"
                                 : "```json\nAnswer={\"Reason\": \"x\", \"Action\": \"Explore\", \"Landmark\": \"bed\", \"Flag\": false}\n```");
  });
  auto tolerant = RunInav(TmpDir("fenced-tolerant"), 2, 4, fenced2.base_url(),
                          {"sim.max_steps=60", "policy.max_parse_attempts=2", "policy.parse=tolerant"});
  ASSERT_TRUE(tolerant.ok());
  const Totals tt = Sum(Rows(tolerant->episodes_path));
  EXPECT_EQ(tt.fallbacks, 0);
  EXPECT_GT(tt.api_calls, 0);
}

// The goal name inside "Find the <X>." of a DCoN user text.
std::string InstructGoal(const std::string& user_text) {
  const size_t a = user_text.find("Find the <");
  if (a == std::string::npos) return "";
  const size_t b = user_text.find('>', a);
  return user_text.substr(a + 10, b - a - 10);
}

TEST(InstructNavEval, FlagApproachesTheLandmarkAndFallsBackWhenItMatchesNothing) {
  // Flag True with a Landmark no entity has: every approach map is empty, the plan falls back to a normal
  // one and forgets the goal, so the agent never stops.
  bn::testing::ScriptedLlmServer unicorn([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? kDirection3
                                 : "Answer={'Reason':'found it', 'Action':'Explore', 'Landmark':'unicorn', 'Flag':True}");
  });
  auto never = RunInav(TmpDir("unicorn"), 2, 4, unicorn.base_url(), {"sim.max_steps=150"});
  ASSERT_TRUE(never.ok()) << never.status().ToString();
  for (const auto& row : Rows(never->episodes_path)) {
    EXPECT_EQ(row.steps, 150) << row.episode_id;
    EXPECT_EQ(row.success, 0.0) << row.episode_id;
    EXPECT_NE(row.failure_cause, "timeout") << "the goal was never registered: " << row.episode_id;
  }

  // Flag True with the instruction's goal as the Landmark: the approach works for the goals whose
  // instruction name is the GT class, never for plant / tv_monitor, which translate_objnav renames to
  // potted_plant / television_set (seed-code-facts §9.3).
  bn::testing::ScriptedLlmServer named([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    if (q.intuition) return std::string(kDirection3);
    return "Answer={'Reason':'r', 'Action':'Explore', 'Landmark':'" + InstructGoal(q.user_text) + "', 'Flag':True}";
  });
  auto r = RunInav(TmpDir("named"), 2, 4, named.base_url(), {"sim.max_steps=300"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  int successes = 0;
  for (const auto& row : Rows(r->episodes_path)) {
    if (row.object_category == "plant" || row.object_category == "tv_monitor") {
      EXPECT_EQ(row.success, 0.0) << row.episode_id;
      EXPECT_EQ(row.steps, 300) << row.episode_id;
    }
    successes += row.success > 0;
  }
  EXPECT_GT(successes, 0);
}

}  // namespace
}  // namespace bn
