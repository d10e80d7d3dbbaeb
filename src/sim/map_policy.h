#pragma once
// The base of the policies that map every frame into a per-episode map and plan on it: FPE, SHF / LFG and
// InstructNav-GT. It owns what they share — one FpeAgentSlot per slot (map, the seed's state machine,
// controller, counters; src/sim/fpe_agent.h), per-thread scratch, the parallel stage loops, the LLM client and
// the slots' waiting for replies (frozen: no step, no frame) — so a policy file holds only its hooks:
//
//   ResetSlot(s, sim, slot)              a new episode, after the shared agent's reset (the policy's own state)
//   MapSlot(s, sim, slot, scratch)       one new frame (default: MapAgentFrame)
//   StartPlan(s, sim, slot, scratch)     the scan is complete (BeginFpePlan done): make the plan and
//                                        ApplyFpePlan, or AwaitReplies(s) to ask an LLM first
//   Requests(s, slot)                    the pump submits the waiting slot's requests (in slot order)
//   OnReplies(s, slot, replies)          all of them are in: kReady (finish in the next act) or kQueued (ask again)
//   FinishPlan(s, slot, scratch)         act stage of a ready slot: the plan from the replies, then ApplyFpePlan
//   ExtraProfileJson()                   the policy's own timers for ProfileJson
//
// The stages (their order is StepBatch's, src/sim/step.h):
//   Reset    ResetFpeAgent + ResetSlot
//   Pump     submit queued requests, pump the client, OnReplies for slots whose replies are all in
//   Act      per running slot: FinishPlan when ready; then, unless frozen, DecideFpeAgent (the seed's act())
//   Map      per slot with a new frame: MapSlot
//   Plan     per slot with a new frame whose scan is complete (rotation_count == scan_turns): StartPlan
// Every stage is a ParallelFor over slots (grain 1) with per-thread scratch; a frozen slot's map cannot
// change while it waits, so episodes do not depend on latency, threads or batching.
//
// `Slot` and `Scratch` are the policy's per-slot state and per-thread scratch; each holds the shared part as
// its member `agent` (FpeAgentSlot, FpeAgentScratch).
#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/core/parallel.h"
#include "src/llm/client.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/fpe_agent.h"
#include "src/sim/llm_policy_support.h"
#include "src/sim/plan_observer.h"
#include "src/sim/policy.h"

namespace bn {

// Where a slot is in asking the LLM.
enum class LlmWait {
  kNone,    // not waiting
  kQueued,  // requests to submit at the next pump (frozen)
  kSent,    // submitted, replies outstanding (frozen)
  kReady,   // replies in: the plan finishes in the next act stage
};

template <class Slot, class Scratch>
class MapPolicy : public Policy, public PlanObservable {
 public:
  ~MapPolicy() override {
    // Replies still in flight belong to nobody; wait a moment for them so the client shuts down cleanly.
    if (client_) client_->WaitAll(1000);
  }

  bool privileged() const override { return fpe_.controller == FpeController::kGtFollower; }
  void Reset(int s, const BatchSimulator& sim) final;
  void Pump() final;
  void WaitForReplies(double max_ms) final {
    if (client_) client_->WaitAny(max_ms);
  }
  void Act(const BatchSimulator& sim, Action* actions) final;
  void Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) final;
  void Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) final;
  bool Frozen(int s) const final {
    const LlmWait w = waits_[static_cast<size_t>(s)].state;
    return w == LlmWait::kQueued || w == LlmWait::kSent;
  }
  PolicyEpisodeStats Stats(int s) const final { return slot(s).agent.stats; }
  // The shared kernels' seconds and calls per stage summed over threads, episode_bytes_max, the policy's
  // ExtraProfileJson and, with an LLM client, its counters as "llm".
  std::string ProfileJson() const final;

  void SetPlanObserver(int s, PlanObserver* observer) final { slot(s).agent.observer = observer; }
  const FpeEpisodeMap* EpisodeMapOf(int s) const final { return &slot(s).agent.map; }
  // Bytes of the slot's per-episode state (map layers, object memory, path, controller grid).
  size_t EpisodeBytes(int s) const { return FpeAgentBytes(slot(s).agent); }
  size_t MaxEpisodeBytes() const { return max_episode_bytes_; }

 protected:
  // client may be nullptr (a policy that asks no LLM).
  MapPolicy(int num_slots, const FpeConfig& fpe, std::unique_ptr<llm::LlmClient> client)
      : fpe_(fpe), client_(std::move(client)), waits_(static_cast<size_t>(num_slots)) {
    for (int i = 0; i < num_slots; ++i) slots_.push_back(std::make_unique<Slot>());
  }

  virtual void ResetSlot(int s, const BatchSimulator& sim, Slot& slot) {}
  virtual void MapSlot(int s, const BatchSimulator& sim, Slot& slot, Scratch& scratch) {
    MapAgentFrame(fpe_, sim, s, &slot.agent, &scratch.agent);
  }
  virtual void StartPlan(int s, const BatchSimulator& sim, Slot& slot, Scratch& scratch) = 0;
  virtual std::vector<llm::ChatRequest> Requests(int s, Slot& slot) { return {}; }
  virtual LlmWait OnReplies(int s, Slot& slot, const std::vector<std::optional<llm::ChatResponse>>& replies) {
    return LlmWait::kReady;
  }
  virtual void FinishPlan(int s, Slot& slot, Scratch& scratch) {}
  // `"key": {...}` members appended to ProfileJson's object, or "".
  virtual std::string ExtraProfileJson() const { return ""; }

  // Freezes slot s until its Requests went out at the next pump and OnReplies said kReady (called from
  // StartPlan or FinishPlan).
  void AwaitReplies(int s) {
    Wait& w = waits_[static_cast<size_t>(s)];
    w.state = LlmWait::kQueued;
    w.start = std::chrono::steady_clock::now();
  }
  Slot& slot(int s) { return *slots_[static_cast<size_t>(s)]; }
  const Slot& slot(int s) const { return *slots_[static_cast<size_t>(s)]; }

  const FpeConfig fpe_;
  std::unique_ptr<llm::LlmClient> client_;
  PerThread<Scratch> scratch_;

 private:
  struct Wait {
    LlmWait state = LlmWait::kNone;
    std::chrono::steady_clock::time_point start;  // when the slot froze (its llm_wait_s)
    std::vector<llm::RequestId> requests;
  };
  void Submit(int s);
  // body(s, slot, scratch) for every slot s with take(s), in a ParallelFor over the slots (grain 1).
  template <class Take, class Body>
  void ForSlots(const BatchSimulator& sim, const Take& take, const Body& body) {
    scratch_.Ensure();
    ParallelFor(
        static_cast<size_t>(sim.num_slots()),
        [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i) {
            const int s = static_cast<int>(i);
            if (take(s)) body(s, *slots_[i], scratch_.Local());
          }
        },
        1);
  }

  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<Wait> waits_;  // [N]
  size_t max_episode_bytes_ = 0;
};

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Reset(int s, const BatchSimulator& sim) {
  ResetFpeAgent(fpe_, sim, s, &slot(s).agent);
  waits_[static_cast<size_t>(s)] = Wait{};
  ResetSlot(s, sim, slot(s));
}

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Submit(int s) {
  Wait& w = waits_[static_cast<size_t>(s)];
  w.requests.clear();
  for (llm::ChatRequest& r : Requests(s, slot(s))) w.requests.push_back(client_->Submit(std::move(r)));
  w.state = LlmWait::kSent;
}

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Pump() {
  if (!client_) return;
  const int n = static_cast<int>(slots_.size());
  // Submission in slot order keeps the request ids (and so the backoff jitter streams) reproducible.
  for (int s = 0; s < n; ++s) {
    if (waits_[static_cast<size_t>(s)].state == LlmWait::kQueued) Submit(s);
  }
  client_->Pump();
  for (int s = 0; s < n; ++s) {
    Wait& w = waits_[static_cast<size_t>(s)];
    if (w.state != LlmWait::kSent) continue;
    const bool all_in =
        std::all_of(w.requests.begin(), w.requests.end(), [&](llm::RequestId id) { return client_->IsDone(id); });
    if (!all_in) continue;
    std::vector<std::optional<llm::ChatResponse>> replies;
    for (llm::RequestId id : w.requests) replies.push_back(client_->TakeResult(id));
    if (OnReplies(s, slot(s), replies) == LlmWait::kReady) {
      w.state = LlmWait::kReady;
      AddLlmWait(w.start, &slot(s).agent.stats);
    } else {
      Submit(s);  // a re-ask goes out in this same pump, so it costs no extra step of waiting
    }
  }
}

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Act(const BatchSimulator& sim, Action* actions) {
  ForSlots(
      sim, [&](int s) { return sim.Running(s); },
      [&](int s, Slot& st, Scratch& ts) {
        Wait& w = waits_[static_cast<size_t>(s)];
        actions[s] = Action::kStop;  // ignored while frozen
        if (w.state == LlmWait::kReady) {
          w.state = LlmWait::kNone;
          FinishPlan(s, st, ts);
        }
        if (!Frozen(s)) actions[s] = DecideFpeAgent(fpe_, sim, s, &st.agent, &ts.agent);
      });
}

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {
  ForSlots(
      sim, [&](int s) { return frames[static_cast<size_t>(s)] != 0; },
      [&](int s, Slot& st, Scratch& ts) { MapSlot(s, sim, st, ts); });
}

template <class Slot, class Scratch>
void MapPolicy<Slot, Scratch>::Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {
  auto scan_complete = [&](int s) {
    return frames[static_cast<size_t>(s)] != 0 && slot(s).agent.rotation_count == fpe_.scan_turns;
  };
  ForSlots(sim, scan_complete, [&](int s, Slot& st, Scratch& ts) {
    BeginFpePlan(sim, s, &st.agent);
    StartPlan(s, sim, st, ts);
  });
  for (int s = 0; s < sim.num_slots(); ++s) {
    if (sim.Running(s)) max_episode_bytes_ = std::max(max_episode_bytes_, EpisodeBytes(s));
  }
}

template <class Slot, class Scratch>
std::string MapPolicy<Slot, Scratch>::ProfileJson() const {
  FpeProfile total;
  for (const auto& s : scratch_.all()) total.Merge(s->agent.profile);
  std::string j = FpeProfileJson(total);
  j.pop_back();  // the object's closing brace
  j += ", \"episode_bytes_max\": " + std::to_string(max_episode_bytes_);
  const std::string extra = ExtraProfileJson();
  if (!extra.empty()) j += ", " + extra;
  if (client_) j += ", " + LlmClientProfileJson(*client_);
  return j + "}";
}

// Makes a map-based policy P that asks an LLM: the config's checks (`valid`), the client for config.llm (loads
// the price table; errors name the llm.* key or file), then P(num_slots, config, client).
template <class P, class Config>
Result<std::unique_ptr<P>> MakeLlmMapPolicy(int num_slots, const Config& config, const Status& valid) {
  BN_RETURN_IF_ERROR(valid);
  BN_ASSIGN_OR_RETURN(std::unique_ptr<llm::LlmClient> client, llm::LlmClient::Create(config.llm));
  return std::make_unique<P>(num_slots, config, std::move(client));
}

}  // namespace bn
