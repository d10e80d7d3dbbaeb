// The agent state machine of seed-code-facts §7 on real episodes, stepped by hand in the evaluator's stage
// order: 12 right turns then the first plan (in the plan stage of the 12th step, i.e. on the 12th turn's
// frame), 13 turns per replan (the triggering turn + 12), STOP only with the goal found and no failure,
// and the per-plan empty-AVM bookkeeping (§8).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/fpe/fpe_fixture.h"

namespace bn {
namespace {

using fpe_testing::Harness;
using fpe_testing::SmallConfig;

struct StepRecord {
  Action action;
  FpePolicy::SlotView before, after;
  FpePlanKind plan_kind;
  bool plan_fell_back;
  PolicyEpisodeStats stats;
};

std::vector<StepRecord> RunEpisode(Harness& h, size_t episode) {
  std::vector<StepRecord> steps;
  Status s = h.Start(0, episode);
  EXPECT_TRUE(s.ok()) << s.ToString();
  if (!s.ok()) return steps;
  while (h.sim().Running(0)) {
    StepRecord r;
    r.before = h.policy().View(0);
    r.action = h.Step()[0];
    r.after = h.policy().View(0);
    r.plan_kind = h.policy().LastPlan(0).kind;
    r.plan_fell_back = h.policy().LastPlan(0).fell_back;
    r.stats = h.policy().Stats(0);
    steps.push_back(r);
  }
  return steps;
}

// Checks the scan/replan rhythm for scan_turns = n over one episode; returns the number of plans.
int64_t CheckRhythm(const std::vector<StepRecord>& steps, int n, const std::string& label) {
  SCOPED_TRACE(label);
  EXPECT_GT(steps.size(), static_cast<size_t>(n));
  for (int i = 0; i < n && i < static_cast<int>(steps.size()); ++i) {
    EXPECT_EQ(steps[i].action, Action::kTurnRight) << "step " << i + 1;
    EXPECT_EQ(steps[i].after.plans, i + 1 == n ? 1 : 0) << "step " << i + 1;
  }
  int64_t plans = steps.empty() ? 0 : steps.back().after.plans;
  for (size_t t = static_cast<size_t>(n); t < steps.size(); ++t) {
    const int64_t prev = steps[t - 1].after.plans;
    if (steps[t].after.plans == prev) continue;
    EXPECT_EQ(steps[t].after.plans, prev + 1) << "one plan per step at most";
    // A replan on the frame of step t (1-based t + 1): the 13 actions ending there are right turns, the first
    // of them decided outside rotation mode (the trigger), the other 12 inside.
    for (size_t j = t - n; j <= t; ++j) EXPECT_EQ(steps[j].action, Action::kTurnRight) << "step " << j + 1;
    EXPECT_FALSE(steps[t - n].before.rotation_mode) << "the trigger at step " << t - n + 1;
    for (size_t j = t - n + 1; j <= t; ++j) EXPECT_TRUE(steps[j].before.rotation_mode) << "step " << j + 1;
    EXPECT_FALSE(steps[t].after.rotation_mode);
    EXPECT_EQ(steps[t].after.rotation_count, 0);
  }
  // Empty-AVM bookkeeping: an approach plan that did not fall back always counts as empty.
  for (size_t t = 0; t < steps.size(); ++t) {
    const int64_t prev_plans = t ? steps[t - 1].stats.plans : 0,
                  prev_empty = t ? steps[t - 1].stats.empty_avm_plans : 0;
    if (steps[t].stats.plans == prev_plans) {
      EXPECT_EQ(steps[t].stats.empty_avm_plans, prev_empty);
      continue;
    }
    if (steps[t].plan_kind == FpePlanKind::kApproach && !steps[t].plan_fell_back) {
      EXPECT_EQ(steps[t].stats.empty_avm_plans, prev_empty + 1) << "approach plan at step " << t + 1;
      EXPECT_TRUE(steps[t].after.found_goal);
      EXPECT_TRUE(steps[t].stats.target_detected);
    }
  }
  // STOP ends the episode only after the goal was found, outside the failure mode.
  if (!steps.empty() && steps.back().action == Action::kStop) {
    EXPECT_TRUE(steps.back().before.found_goal);
    EXPECT_FALSE(steps.back().before.failed_mode);
  }
  for (size_t t = 0; t + 1 < steps.size(); ++t) EXPECT_NE(steps[t].action, Action::kStop);
  return plans;
}

TEST(FpeStateMachine, TwelveTurnsThenAPlanAndThirteenTurnsPerReplan) {
  auto config = SmallConfig("fpe");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  auto h = Harness::Create(*config, 1);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  int64_t replans = 0, stops = 0;
  for (size_t e = 0; e < 4; ++e) {
    const std::vector<StepRecord> steps = RunEpisode(**h, e);
    const int64_t plans = CheckRhythm(steps, 12, "episode " + std::to_string(e));
    replans += plans - 1;
    stops += !steps.empty() && steps.back().action == Action::kStop;
  }
  EXPECT_GT(replans, 0);  // the scenario exercised replanning
  EXPECT_GT(stops, 0);    // and the approach + STOP
}

TEST(FpeStateMachine, ScanTurnsIsConfigurable) {
  auto config = SmallConfig("fpe", {"policy.scan_turns=4"});
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  auto h = Harness::Create(*config, 1);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  const std::vector<StepRecord> steps = RunEpisode(**h, 0);
  EXPECT_GT(CheckRhythm(steps, 4, "scan_turns 4"), 1);
}

}  // namespace
}  // namespace bn
