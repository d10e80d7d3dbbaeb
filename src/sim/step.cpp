#include "src/sim/step.h"

#include <chrono>

#include "src/sim/batch_simulator.h"
#include "src/sim/policy.h"

namespace bn {

namespace {

using Clock = std::chrono::steady_clock;

// Adds the time since the last Lap (or construction) to one StageTimes field; times may be nullptr.
class StageClock {
 public:
  explicit StageClock(StageTimes* times) : times_(times) {}
  void Lap(double StageTimes::*stage) {
    const Clock::time_point now = Clock::now();
    if (times_) times_->*stage += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  // Starts the next lap without counting the time since the last one (a stage that timed itself).
  void Skip() { last_ = Clock::now(); }

 private:
  StageTimes* times_;
  Clock::time_point last_ = Clock::now();
};

bool AllRunningFrozen(const BatchSimulator& sim, const Policy& policy) {
  bool any_running = false;
  for (int s = 0; s < sim.num_slots(); ++s) {
    if (!sim.Running(s)) continue;
    if (!policy.Frozen(s)) return false;
    any_running = true;
  }
  return any_running;
}

}  // namespace

void ActStage(const BatchSimulator& sim, Policy& policy, Action* actions, StageTimes* times) {
  StageClock clock(times);
  policy.Pump();
  if (AllRunningFrozen(sim, policy)) {
    // Nothing to compute until a reply arrives: sleep in the client instead of spinning.
    policy.WaitForReplies(50);
    policy.Pump();
    clock.Lap(&StageTimes::llm_wait);
  }
  policy.Act(sim, actions);
  clock.Lap(&StageTimes::act);
}

void ObserveStage(BatchSimulator& sim, Policy* policy, const std::vector<uint8_t>& frames, StageTimes* times) {
  if (!policy) return;
  StageClock clock(times);
  sim.Detect(frames);
  clock.Lap(&StageTimes::detect);
  policy->Map(sim, frames);
  clock.Lap(&StageTimes::map);
  policy->Plan(sim, frames);
  clock.Lap(&StageTimes::plan);
}

void ResetStage(BatchSimulator& sim, Policy* policy, const std::vector<int>& slots,
                const std::vector<size_t>& episodes, EpisodeObserver* observer, StageTimes* times) {
  if (slots.empty()) return;
  StageClock clock(times);
  std::vector<uint8_t> first_frames(static_cast<size_t>(sim.num_slots()), 0);
  for (size_t i = 0; i < slots.size(); ++i) {
    if (policy) policy->Reset(slots[i], sim);
    if (observer) observer->OnEpisodeStart(slots[i], episodes[i], sim, policy);
    first_frames[static_cast<size_t>(slots[i])] = 1;
  }
  clock.Lap(&StageTimes::reset);
  ObserveStage(sim, policy, first_frames, times);
}

int64_t StepBatch(BatchSimulator& sim, Policy* policy, Action* actions, ActionSource source, StageTimes* times) {
  if (source == ActionSource::kPolicy) ActStage(sim, *policy, actions, times);
  StageClock clock(times);
  int64_t agent_steps = 0;
  for (int s = 0; s < sim.num_slots(); ++s) {
    if (sim.Running(s) && !(policy && policy->Frozen(s))) ++agent_steps;
  }
  if (policy) {
    sim.Move(actions, [policy](int s) { return policy->Frozen(s); });
  } else {
    sim.Move(actions);
  }
  clock.Lap(&StageTimes::move);
  if (source == ActionSource::kPolicy) {
    sim.Sense([policy](int s) { return policy->WantsRgb(s); });
  } else {
    sim.Sense();
  }
  clock.Lap(&StageTimes::sense);
  ObserveStage(sim, policy, sim.new_frames(), times);
  clock.Skip();
  sim.Score();
  clock.Lap(&StageTimes::score);
  return agent_steps;
}

}  // namespace bn
