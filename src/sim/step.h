#pragma once
// The step: one ordered list of stages over every running slot of a BatchSimulator and its policy
// (ARCHITECTURE §1). `batchnav eval` (src/eval/evaluator.cpp, and `bench pipeline` through it) and the Python
// BatchEnv (src/eval/batch_env.cpp) step only through these functions, so a stage is added or moved here and
// nowhere else. src/sim/README.md opens with the list.
//
//   reset  (ResetStage, for slots that start an episode)  policy Reset -> observer -> observe the first frame
//   step   (StepBatch)   act (LLM pump, wait, Act) -> move -> sense -> observe -> score
//   observe (ObserveStage, after sense and at reset)   detect -> map -> plan
#include <cstddef>
#include <cstdint>
#include <vector>

#include "src/core/agent.h"

namespace bn {

class BatchSimulator;
class Policy;

// Seconds per stage, summed over a run (--profile).
struct StageTimes {
  double reset = 0;  // starting episodes: picking them, scene loads, the simulator's and the policy's Reset
  double act = 0, move = 0, sense = 0, detect = 0, map = 0, plan = 0, score = 0;
  double llm_wait = 0;  // steps in which every running slot was frozen on an LLM reply (nothing to compute)
  // The same stages in CPU seconds of the whole process (all threads, TBB workers' waiting included): on a
  // shared machine these compare across runs where the wall seconds above do not.
  struct Cpu {
    double act = 0, move = 0, sense = 0, map = 0, plan = 0, score = 0;
  } cpu;
};

// Told when a slot starts an episode, after the policy's Reset and before the episode's first frame is mapped
// (e.g. `eval --save-vis` attaching its recorder to the slot's plans).
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  // `episode` is the episode's index in the caller's list (file order).
  virtual void OnEpisodeStart(int slot, size_t episode, const BatchSimulator& sim, Policy* policy) = 0;
};

// Who chooses a step's actions.
enum class ActionSource {
  kPolicy,  // the act stage asks the policy (the evaluator)
  kCaller,  // the caller filled actions[] (BatchEnv: Python, or ActStage of its expert); the caller sees every
            // frame, so every rendered frame gets RGB when sim.config().rgb is on
};

// The act stage: pump the policy's asynchronous work once (LLM client: submit queued prompts, collect replies,
// unfreeze slots); when every running slot is frozen, block briefly for a reply instead of spinning (counted
// as llm_wait); then the policy's actions for the running slots that are not frozen. actions[N].
void ActStage(const BatchSimulator& sim, Policy& policy, Action* actions, StageTimes* times);

// The observe stages on the slots with frames[s] != 0 (new frames on which their episodes go on): detect (the
// detector model's frame, src/perception; nothing under the GT detector), then map, then plan. `policy` may be
// nullptr (no policy: nothing to observe, nothing detected).
void ObserveStage(BatchSimulator& sim, Policy* policy, const std::vector<uint8_t>& frames, StageTimes* times);

// The reset stage, for slots the simulator has just reset (BatchSimulator::Reset succeeded): the policy's Reset,
// `observer` (may be nullptr; episodes[i] is the index of the episode slots[i] starts), then ObserveStage on
// their first frames — the seed's first act(obs) maps the reset observation (and plans when no scan is
// configured) before deciding. `policy` may be nullptr.
void ResetStage(BatchSimulator& sim, Policy* policy, const std::vector<int>& slots, const std::vector<size_t>& episodes,
                EpisodeObserver* observer, StageTimes* times);

// One lockstep step of every running slot: act (with ActionSource::kPolicy), move, sense, observe, score. A
// frozen slot (policy->Frozen) takes no step. `policy` may be nullptr with kCaller (the simulator alone).
// Returns the agent steps taken (slots that moved). Finished slots are in sim.finished() afterwards; refilling
// them is the caller's (SlotScheduler).
int64_t StepBatch(BatchSimulator& sim, Policy* policy, Action* actions, ActionSource source, StageTimes* times);

}  // namespace bn
