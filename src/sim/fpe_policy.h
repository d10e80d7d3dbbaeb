#pragma once
// FPE, the paper's Frontier Proximity Explorer (§4.1, Algorithm 1) as its code runs it (SCR objnav_agent
// --agent frontier --gt_semantics): per-episode map every step, a plan after a 12-turn scan and at every
// replan (13 turns), and a low-level controller that follows the plan's waypoints.
//
// Stages (the evaluator's order: act -> move -> sense -> map -> plan -> score):
//   Reset  new episode in a slot: fresh map and state; its first observation comes through Map and Plan.
//   Map    every slot with a new frame: MapFrame (trajectory, layers, seen objects).
//   Plan   those whose scan just completed (rotation_count == scan_turns): MakeFpePlan.
//   Act    the rest of the seed's act(): TURN_RIGHT while scanning, else waypoint advance, controller call
//          and the replan triggers.
// So the seed's act(obs_t) = mapper.update(obs_t) + [make_plan] + decide is our Map + Plan of step t-1
// followed by the Act of step t, with obs_t identical (the pose does not change in between).
// Each stage is a ParallelFor over slots (grain 1); scratch is per thread, state per slot; nothing is shared.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/sim/fpe_agent.h"
#include "src/sim/policy.h"

namespace bn {

class FpePolicy final : public Policy {
 public:
  FpePolicy(int num_slots, const FpeConfig& config);
  ~FpePolicy() override;

  std::string name() const override { return "fpe"; }
  bool privileged() const override { return config_.controller == FpeController::kGtFollower; }
  void Reset(int slot, const BatchSimulator& sim) override;
  void Act(const BatchSimulator& sim, Action* actions) override;
  void Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) override;
  void Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) override;
  PolicyEpisodeStats Stats(int slot) const override;

  // Per-kernel seconds and calls per stage, summed over threads: {"map": {...}, "plan": {...}, "act": {...},
  // "episode_bytes_max": N}.
  std::string ProfileJson() const override;
  // Bytes of the slot's per-episode state (map layers, object memory, path, controller grid).
  size_t EpisodeBytes(int slot) const;
  size_t MaxEpisodeBytes() const { return max_episode_bytes_; }

  // Introspection for tests and tools.
  struct SlotView {
    bool rotation_mode = true;
    int rotation_count = 0;
    bool failed_mode = false;
    bool found_goal = false;
    int64_t plans = 0;
    FpePlanKind last_plan_kind = FpePlanKind::kNormal;
    kernels::Point2d waypoint;
  };
  SlotView View(int slot) const;
  const FpeEpisodeMap& EpisodeMap(int slot) const;
  const FpePlanResult& LastPlan(int slot) const;

  void SetPlanObserver(int slot, PlanObserver* observer) override;
  const FpeEpisodeMap* EpisodeMapOf(int slot) const override { return &EpisodeMap(slot); }

 private:
  FpeConfig config_;
  std::vector<std::unique_ptr<FpeAgentSlot>> slots_;
  PerThread<FpeAgentScratch> scratch_;
  size_t max_episode_bytes_ = 0;
};

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config);

}  // namespace bn
