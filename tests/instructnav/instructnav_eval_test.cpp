// InstructNav-GT through the evaluator on a generated 2-house x 4-episode dataset at 160 x 120: against the
// in-process cooccurrence LlmServer (runs complete, pay for their calls, do not depend on threads, batch size
// or latency; a failing server falls back and is counted) and against a scripted server (the panorama really
// goes out as a JPEG data URL, the space-stripping switch, the re-asks on unparsable replies).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <string>
#include <vector>

#include "src/eval/results.h"
#include "tests/common/base64_decode.h"
#include "tests/common/eval_run.h"
#include "tests/common/llm_eval_fixture.h"
#include "tests/instructnav/scripted_server.h"

namespace bn {
namespace {

using bn::testing::Base64Decode;
using bn::testing::ComparableRows;
using bn::testing::EpisodeRows;
using bn::testing::kLlmTestHeight;
using bn::testing::kLlmTestWidth;
using bn::testing::SharedCooccurrenceServer;
using bn::testing::StartCooccurrenceServer;
using bn::testing::SummarizeRows;

std::string TmpDir(const std::string& name) { return bn::testing::ScratchDir("instructnav", name); }

Result<EvalResult> RunInav(const std::string& out_dir, int threads, int batch, const std::string& base_url,
                           std::vector<std::string> overrides = {}) {
  return bn::testing::RunLlmConfig("instructnav_gt", out_dir, threads, batch, base_url, std::move(overrides));
}

TEST(InstructNavEval, PaysForLlmCallsSucceedsAndIsDeterministic) {
  auto t2 = RunInav(TmpDir("t2-b4"), 2, 4, SharedCooccurrenceServer().base_url());
  ASSERT_TRUE(t2.ok()) << t2.status().ToString();
  EXPECT_EQ(t2->summary.episodes, 8);
  EXPECT_EQ(t2->summary.errors, 0);
  EXPECT_TRUE(t2->privileged_controller);
  const std::vector<EpisodeRow> rows = EpisodeRows(t2->episodes_path);
  const RunSummary t = SummarizeRows(rows);
  EXPECT_GT(t.plans, 8);
  EXPECT_GT(t.api_calls, t.plans);  // a DCoN and an intuition request per plan
  EXPECT_GT(t.prompt_tokens, 0);
  EXPECT_GT(t.completion_tokens, 0);
  EXPECT_GT(t.cost_usd, 0.0);
  EXPECT_EQ(t.llm_fallbacks, 0);
  EXPECT_GT(t2->summary.success_rate, 0.0);
  for (const auto& r : rows) EXPECT_EQ(r.api_calls % 2, 0) << "DCoN + intuition per plan: " << r.episode_id;

  // One thread, one slot, and a slower server with jitter: the same episodes (timing fields aside).
  auto slow = StartCooccurrenceServer(0, 5, 10);
  ASSERT_NE(slow, nullptr);
  auto t1 = RunInav(TmpDir("t1-b1"), 1, 1, slow->base_url());
  ASSERT_TRUE(t1.ok()) << t1.status().ToString();
  EXPECT_EQ(ComparableRows(t1->episodes_path), ComparableRows(t2->episodes_path));
}

TEST(InstructNavEval, FailingServerFallsBackAndCountsIt) {
  // Every request is an HTTP 500 (no client retries): each question burns its 10 attempts, then the DCoN
  // falls back to Action/Landmark None and the intuition to a random view.
  auto broken = StartCooccurrenceServer(1.0);
  ASSERT_NE(broken, nullptr);
  auto r = RunInav(TmpDir("broken"), 2, 4, broken->base_url(), {"llm.max_retries=0", "sim.max_steps=120"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->summary.errors, 0);
  const std::vector<EpisodeRow> rows = EpisodeRows(r->episodes_path);
  const RunSummary t = SummarizeRows(rows);
  EXPECT_GT(t.llm_fallbacks, 0);
  EXPECT_EQ(t.cost_usd, 0.0);
  for (const auto& row : rows) {
    EXPECT_EQ(row.api_calls, 10 * row.llm_fallbacks) << row.episode_id;
    EXPECT_EQ(row.llm_fallbacks % 2, 0) << "a DCoN and an intuition fallback per plan: " << row.episode_id;
    EXPECT_LE(row.llm_fallbacks, 2 * row.plans) << row.episode_id;
    EXPECT_EQ(row.llm_retries, 0) << row.episode_id;
  }
  // Action None selects no action map: the normal plans' AVMs are empty (failure plans use 'Explore').
  EXPECT_GE(t.empty_avm_plans, t.plans - t.plans / 10) << t.plans;
}

// ------------------------------------------------------------------------------------- scripted replies

const char* kExplore = "Answer={'Reason':'the bed is near', 'Action':'Explore', 'Landmark':'bed', 'Flag':False}";
const char* kDirection3 = "Thinking Process: open space on the right.\nJudgement: Direction 3";

TEST(InstructNavEval, PanoramaGoesOutAsAJpegDataUrlAfterEachDcon) {
  bn::testing::ScriptedLlmServer server([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? kDirection3 : kExplore);
  });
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
    EXPECT_EQ(img.cols, 3 * kLlmTestWidth + 40);
    EXPECT_EQ(img.rows, 2 * kLlmTestHeight + 30);
  }
  EXPECT_GT(dcon, 8);
  EXPECT_EQ(dcon, intuition);
  const RunSummary t = SummarizeRows(EpisodeRows(r->episodes_path));
  EXPECT_EQ(t.api_calls, static_cast<int64_t>(requests.size()));
  EXPECT_EQ(t.prompt_tokens, 100 * t.api_calls);
  EXPECT_EQ(t.llm_fallbacks, 0);
  // 'Explore' is FPE's frontier map: rarely empty.
  EXPECT_LT(t.empty_avm_plans, t.plans);

  // Without the intuition call (the scrutinized code): one DCoN request per plan, no image.
  bn::testing::ScriptedLlmServer text_only([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? kDirection3 : kExplore);
  });
  auto off =
      RunInav(TmpDir("no-intuition"), 2, 4, text_only.base_url(), {"sim.max_steps=100", "policy.intuition=false"});
  ASSERT_TRUE(off.ok()) << off.status().ToString();
  for (const auto& q : text_only.requests()) {
    EXPECT_FALSE(q.intuition);
    EXPECT_TRUE(q.image_urls.empty());
  }
  const RunSummary o = SummarizeRows(EpisodeRows(off->episodes_path));
  EXPECT_EQ(o.api_calls, static_cast<int64_t>(text_only.requests().size()));
  EXPECT_GT(o.api_calls, 0);
  EXPECT_LE(o.api_calls, o.plans);
  EXPECT_NE(ComparableRows(off->episodes_path), ComparableRows(r->episodes_path));
}

TEST(InstructNavEval, SpaceStrippingDecidesWhetherMoveForwardHasAMap) {
  const char* move = "Answer={'Reason':'go on', 'Action':'Move Forward', 'Landmark':'bed', 'Flag':False}";
  auto reply = [move](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(q.intuition ? kDirection3 : move);
  };
  // The code: 'MoveForward' names no action map, so every normal plan's AVM is empty (a failure plan after a
  // controller error uses the 'Explore' map and may not be).
  bn::testing::ScriptedLlmServer a(reply);
  auto code = RunInav(TmpDir("strip"), 2, 4, a.base_url(), {"sim.max_steps=100"});
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  const RunSummary tc = SummarizeRows(EpisodeRows(code->episodes_path));
  EXPECT_GT(tc.plans, 8);
  EXPECT_GE(tc.empty_avm_plans, tc.plans - tc.plans / 10) << tc.plans;
  // The switch: spaces kept, 'Move Forward' is Move_Forward and paints the view ahead.
  bn::testing::ScriptedLlmServer b(reply);
  auto kept = RunInav(TmpDir("keep"), 2, 4, b.base_url(), {"sim.max_steps=100", "policy.strip_spaces=false"});
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  const RunSummary tk = SummarizeRows(EpisodeRows(kept->episodes_path));
  EXPECT_GT(tk.plans, 8);
  EXPECT_LE(2 * tk.empty_avm_plans, tk.plans) << tk.empty_avm_plans << " of " << tk.plans;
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
  for (const auto& row : EpisodeRows(r->episodes_path)) {
    // Per LLM plan: 3 DCoN + 3 intuition requests and one fallback each.
    EXPECT_EQ(row.api_calls, 3 * row.llm_fallbacks) << row.episode_id;
    EXPECT_EQ(row.llm_fallbacks % 2, 0) << row.episode_id;
  }
  // The tolerant parser does not rescue prose without a dict either, but a markdown-fenced dict it does.
  bn::testing::ScriptedLlmServer fenced([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(
        q.intuition
            ? "**Judgement:** Direction 11"
            : "```json\nAnswer={\"Reason\": \"x\", \"Action\": \"Explore\", \"Landmark\": \"bed\", \"Flag\": false}\n```");
  });
  auto strict =
      RunInav(TmpDir("fenced-strict"), 2, 4, fenced.base_url(), {"sim.max_steps=60", "policy.max_parse_attempts=2"});
  ASSERT_TRUE(strict.ok());
  // JSON false is not a Python literal; no 'Judgement: Direction'.
  EXPECT_GT(SummarizeRows(EpisodeRows(strict->episodes_path)).llm_fallbacks, 0);
  bn::testing::ScriptedLlmServer fenced2([](const bn::testing::ScriptedLlmServer::Request& q, int) {
    return std::string(
        q.intuition
            ? "**Judgement:** Direction 11"
            : "```json\nAnswer={\"Reason\": \"x\", \"Action\": \"Explore\", \"Landmark\": \"bed\", \"Flag\": false}\n```");
  });
  auto tolerant = RunInav(TmpDir("fenced-tolerant"), 2, 4, fenced2.base_url(),
                          {"sim.max_steps=60", "policy.max_parse_attempts=2", "policy.parse=tolerant"});
  ASSERT_TRUE(tolerant.ok());
  const RunSummary tt = SummarizeRows(EpisodeRows(tolerant->episodes_path));
  EXPECT_EQ(tt.llm_fallbacks, 0);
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
    return std::string(q.intuition
                           ? kDirection3
                           : "Answer={'Reason':'found it', 'Action':'Explore', 'Landmark':'unicorn', 'Flag':True}");
  });
  auto never = RunInav(TmpDir("unicorn"), 2, 4, unicorn.base_url(), {"sim.max_steps=150"});
  ASSERT_TRUE(never.ok()) << never.status().ToString();
  for (const auto& row : EpisodeRows(never->episodes_path)) {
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
  for (const auto& row : EpisodeRows(r->episodes_path)) {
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
