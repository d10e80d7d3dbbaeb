#pragma once
// A built-in policy drives every slot of a BatchSimulator. It keeps its own per-slot state (struct of
// arrays) and runs in the stages of ARCHITECTURE §1 (the order is StepBatch's, src/sim/step.h): act before
// the simulator moves, map and plan after it senses and on the first frame of a new episode. Every stage is a
// parallel loop over slots inside the policy; nothing is shared between slots.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/core/status.h"

namespace bn {

class BatchSimulator;

// Per-episode counters that end up in the episode's result row.
struct PolicyEpisodeStats {
  int64_t plans = 0;
  int64_t empty_avm_plans = 0;           // plans whose action value map was empty, counted as the code counts them
  bool target_detected = false;          // the policy registered the goal (e.g. FPE switched to approach)
  int64_t false_goal_registrations = 0;  // approaches that headed for a detector's false positive only
  bool last_goal_false = false;          // the last registered goal was a false detection (-> false_detection_stop)
  int64_t api_calls = 0, prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0;
  int64_t llm_fallbacks = 0, llm_retries = 0;
  double llm_wait_s = 0;
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // True when the policy uses ground truth beyond its observations (e.g. the navmesh follower).
  virtual bool privileged() const = 0;
  // The simulator just reset `slot` successfully. Its first frame comes next through Map and Plan.
  virtual void Reset(int slot, const BatchSimulator& sim) = 0;
  // Once per step on the calling thread, outside every parallel loop, before act: drives asynchronous work
  // such as the LLM client (submits queued prompts, collects replies, unfreezes slots).
  virtual void Pump() {}
  // The evaluator calls this instead of stepping when every running slot is frozen: block up to max_ms
  // until some awaited reply arrives (the time is the run's LLM wait), rather than spin on Pump().
  virtual void WaitForReplies(double max_ms) {}
  // act: actions[s] for every running slot s that is not frozen.
  virtual void Act(const BatchSimulator& sim, Action* actions) = 0;
  // map and plan: the slots with frames[s] != 0 ([N]) have a new frame on which their episode goes on (after
  // the sense stage: sim.new_frames(); at reset: the episode's first frame). Other slots are left alone.
  virtual void Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {}
  virtual void Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {}
  // A frozen slot waits (e.g. for an LLM reply) and takes no step.
  virtual bool Frozen(int slot) const { return false; }
  // With sim.rgb on: whether slot's coming frame needs colour (asked before the sense stage); the others skip
  // the RGB shading. Default: every frame.
  virtual bool WantsRgb(int slot) const { return true; }
  virtual PolicyEpisodeStats Stats(int slot) const = 0;
  // Per-kernel / per-stage seconds accumulated so far as a JSON object, or "" (for --profile).
  virtual std::string ProfileJson() const { return ""; }
};

// The ground-truth upper bound: habitat's greedy geodesic follower to the nearest goal view point, STOP
// inside the success radius. Privileged.
std::unique_ptr<Policy> MakeOraclePolicy(int num_slots);
// The lower bound: uniform random actions (STOP included), from a counter-based stream keyed by
// (seed, episode, step).
std::unique_ptr<Policy> MakeRandomPolicy(int num_slots, uint64_t seed);
// For the sensor-only benchmark: random MOVE_FORWARD / TURN_LEFT / TURN_RIGHT (never STOP), no mapping or
// planning, so a run measures the simulator alone (move, sense, score).
std::unique_ptr<Policy> MakeSensorOnlyPolicy(int num_slots, uint64_t seed);

}  // namespace bn
