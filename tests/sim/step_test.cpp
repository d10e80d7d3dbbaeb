// The step's stage list (src/sim/step.h) with a policy that records every call: the order of the stages,
// which slots each stage sees (frozen slots take no step and get no frame, STOP and the last step's frame
// are not observed, the reset stage observes the first frame), and who acts.
#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "src/sim/batch_simulator.h"
#include "src/sim/policy.h"
#include "src/sim/step.h"
#include "tests/sim/sim_fixture.h"

namespace bn {
namespace {

std::string Slots(const char* stage, const std::vector<uint8_t>& frames) {
  std::string s = stage;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i]) s += " " + std::to_string(i);
  }
  return s;
}

// Records the calls; actions[s] = next[s]; slots in `frozen` wait until WaitForReplies clears them.
class SpyPolicy final : public Policy {
 public:
  explicit SpyPolicy(int slots) : next(static_cast<size_t>(slots), Action::kTurnLeft) {}
  std::string name() const override { return "spy"; }
  bool privileged() const override { return false; }
  void Reset(int slot, const BatchSimulator&) override { log.push_back("reset " + std::to_string(slot)); }
  void Pump() override { log.push_back("pump"); }
  void WaitForReplies(double) override {
    log.push_back("wait");
    frozen.clear();
  }
  void Act(const BatchSimulator& sim, Action* actions) override {
    log.push_back("act");
    for (int s = 0; s < sim.num_slots(); ++s) {
      if (sim.Running(s) && !Frozen(s)) actions[s] = next[static_cast<size_t>(s)];
    }
  }
  void Map(const BatchSimulator&, const std::vector<uint8_t>& frames) override { log.push_back(Slots("map", frames)); }
  void Plan(const BatchSimulator&, const std::vector<uint8_t>& frames) override {
    log.push_back(Slots("plan", frames));
  }
  bool Frozen(int slot) const override { return frozen.count(slot) > 0; }
  PolicyEpisodeStats Stats(int) const override { return {}; }

  std::vector<std::string> log;
  std::set<int> frozen;
  std::vector<Action> next;
};

class LogObserver final : public EpisodeObserver {
 public:
  explicit LogObserver(std::vector<std::string>* log) : log_(log) {}
  void OnEpisodeStart(int slot, size_t episode, const BatchSimulator&, Policy*) override {
    log_->push_back("start " + std::to_string(slot) + " episode " + std::to_string(episode));
  }

 private:
  std::vector<std::string>* log_;
};

// Two episodes of a generated house in slots 0 and 1 of a 3-slot simulator at 64 x 48 (slot 2 stays idle).
class StepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    episodes_ = bn::testing::TwoHouseEpisodes(2);
    ASSERT_EQ(episodes_.size(), 2u);
    sim_ = bn::testing::SmallSimulator(3, /*max_steps=*/3);
    ASSERT_NE(sim_, nullptr);
    std::vector<const EpisodeSpec*> specs;
    std::vector<const SceneResources*> scenes;
    for (const RunEpisode& e : episodes_) {
      auto scene = pool_.Acquire(e.spec.scene_id, e.scene_path);
      ASSERT_TRUE(scene.ok()) << scene.status().ToString();
      specs.push_back(&e.spec);
      scenes.push_back(*scene);
    }
    for (const Status& s : sim_->Reset({0, 1}, specs, scenes)) ASSERT_TRUE(s.ok()) << s.ToString();
  }

  ScenePool pool_{NavMeshSettings{}};
  std::vector<RunEpisode> episodes_;
  std::unique_ptr<BatchSimulator> sim_;
  SpyPolicy policy_{3};
  std::vector<Action> actions_ = std::vector<Action>(3, Action::kStop);
};

TEST_F(StepTest, ResetStageResetsTellsTheObserverThenObservesTheFirstFrames) {
  LogObserver observer(&policy_.log);
  StageTimes times;
  ResetStage(*sim_, &policy_, {0, 1}, {7, 8}, &observer, &times);
  EXPECT_EQ(policy_.log, (std::vector<std::string>{"reset 0", "start 0 episode 7", "reset 1", "start 1 episode 8",
                                                   "map 0 1", "plan 0 1"}));
}

TEST_F(StepTest, StagesRunInOrderAndFrozenSlotsTakeNoStep) {
  policy_.frozen = {1};
  StageTimes times;
  EXPECT_EQ(StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kPolicy, &times), 1);
  EXPECT_EQ(policy_.log, (std::vector<std::string>{"pump", "act", "map 0", "plan 0"}));
  EXPECT_EQ(sim_->batch().steps[0], 1);
  EXPECT_EQ(sim_->batch().steps[1], 0);
  EXPECT_EQ(times.llm_wait, 0.0);

  // Every running slot frozen: the act stage waits for a reply (which unfreezes slot 1 here) and pumps again.
  policy_.log.clear();
  policy_.frozen = {0, 1};
  EXPECT_EQ(StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kPolicy, &times), 2);
  EXPECT_EQ(policy_.log, (std::vector<std::string>{"pump", "wait", "pump", "act", "map 0 1", "plan 0 1"}));
  EXPECT_GT(times.llm_wait, 0.0);
  EXPECT_GT(times.act, 0.0);
  EXPECT_GT(times.sense, 0.0);
}

TEST_F(StepTest, StopAndTheLastStepEndTheEpisodeWithoutObservingItsFrame) {
  policy_.next[0] = Action::kStop;
  StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kPolicy, nullptr);
  EXPECT_EQ(policy_.log.back(), "plan 1");
  EXPECT_EQ(sim_->finished(), std::vector<int>{0});
  // max_steps = 3: slot 1's third frame is rendered but not observed, and the episode ends.
  StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kPolicy, nullptr);
  EXPECT_EQ(policy_.log.back(), "plan 1");
  policy_.log.clear();
  StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kPolicy, nullptr);
  EXPECT_EQ(policy_.log, (std::vector<std::string>{"pump", "act", "map", "plan"}));
  EXPECT_EQ(sim_->finished(), std::vector<int>{1});
  EXPECT_EQ(sim_->batch().steps[1], 3);
}

TEST_F(StepTest, TheCallerActsWithoutTheActStage) {
  actions_ = {Action::kMoveForward, Action::kTurnRight, Action::kStop};
  EXPECT_EQ(StepBatch(*sim_, &policy_, actions_.data(), ActionSource::kCaller, nullptr), 2);
  EXPECT_EQ(policy_.log, (std::vector<std::string>{"map 0 1", "plan 0 1"}));
  EXPECT_EQ(sim_->batch().last_action[1], static_cast<int32_t>(Action::kTurnRight));
  // No policy at all: the simulator alone.
  EXPECT_EQ(StepBatch(*sim_, nullptr, actions_.data(), ActionSource::kCaller, nullptr), 2);
  EXPECT_EQ(sim_->batch().steps[0], 2);
}

}  // namespace
}  // namespace bn
