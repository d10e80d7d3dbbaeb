#include "src/sim/step.h"

#include <chrono>

#include "src/core/cpu_clock.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/policy.h"

namespace bn {

namespace {

using Clock = std::chrono::steady_clock;

// Adds the wall time (and, given a Cpu field, the process CPU time) since the last Lap or construction to
// StageTimes fields; times may be nullptr.
class StageClock {
 public:
  explicit StageClock(StageTimes* times) : times_(times) { Skip(); }
  void Lap(double StageTimes::*stage, double StageTimes::Cpu::*cpu_stage = nullptr) {
    if (!times_) return;
    const Clock::time_point now = Clock::now();
    times_->*stage += std::chrono::duration<double>(now - last_).count();
    last_ = now;
    if (cpu_stage) {
      const double cpu_now = ProcessCpuSeconds();
      times_->cpu.*cpu_stage += cpu_now - last_cpu_;
      last_cpu_ = cpu_now;
    }
  }
  // Starts the next lap without counting the time since the last one (a stage that timed itself).
  void Skip() {
    if (!times_) return;
    last_ = Clock::now();
    last_cpu_ = ProcessCpuSeconds();
  }

 private:
  StageTimes* times_;
  Clock::time_point last_;
  double last_cpu_ = 0;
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
    clock.Skip();
  }
  policy.Act(sim, actions);
  clock.Lap(&StageTimes::act, &StageTimes::Cpu::act);
}

void ObserveStage(BatchSimulator& sim, Policy* policy, const std::vector<uint8_t>& frames, StageTimes* times) {
  if (!policy) return;
  StageClock clock(times);
  sim.Detect(frames);
  clock.Lap(&StageTimes::detect);
  policy->Map(sim, frames);
  clock.Lap(&StageTimes::map, &StageTimes::Cpu::map);
  policy->Plan(sim, frames);
  clock.Lap(&StageTimes::plan, &StageTimes::Cpu::plan);
}

void ResetStage(BatchSimulator& sim, Policy* policy, const std::vector<int>& slots, const std::vector<size_t>& episodes,
                EpisodeObserver* observer, StageTimes* times) {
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
  clock.Lap(&StageTimes::move, &StageTimes::Cpu::move);
  if (source == ActionSource::kPolicy) {
    sim.Sense([policy](int s) { return policy->WantsRgb(s); });
  } else {
    sim.Sense();
  }
  clock.Lap(&StageTimes::sense, &StageTimes::Cpu::sense);
  ObserveStage(sim, policy, sim.new_frames(), times);
  clock.Skip();
  sim.Score();
  clock.Lap(&StageTimes::score, &StageTimes::Cpu::score);
  return agent_steps;
}

}  // namespace bn
