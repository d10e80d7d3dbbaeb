#pragma once
// FPE, the paper's Frontier Proximity Explorer (§4.1, Algorithm 1) as its code runs it (SCR objnav_agent
// --agent frontier --gt_semantics): per-episode map every step, a plan after a 12-turn scan and at every
// replan (13 turns), and a low-level controller that follows the plan's waypoints.
//
// Stages (the evaluator's order: act -> move -> sense -> map -> plan -> score):
//   Reset  new episode in a slot: fresh map and state; its first observation is mapped in the next Act.
//   Map    every running slot that received a new frame: MapFrame (trajectory, layers, seen objects).
//   Plan   slots whose scan just completed (rotation_count == scan_turns): MakeFpePlan.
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

#include "src/nav/greedy_follower.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"
#include "src/sim/fpe_profile.h"
#include "src/sim/policy.h"

namespace bn {

enum class FpeController {
  kGtFollower,  // habitat's ShortestPathFollower on the ground-truth navmesh (the seed; privileged)
  kMap,         // follows A* on the agent's own planning grid; collisions mark cells blocked (not privileged)
};

struct FpeConfig {
  FpeMapParams map;
  FpePlanParams plan;
  FpeController controller = FpeController::kGtFollower;
  int scan_turns = 12;               // right turns before the first plan; a replan costs scan_turns + 1
  double replan_distance_m = 3.0;    // replan once this far (3-D camera distance) from the last plan's pose
  double waypoint_advance_m = 0.6;   // waypoint advance radius (skip 5, look ahead 2)
  float follower_goal_radius_m = 0.5f;  // ShortestPathFollower(goal_radius=0.5): STOP inside it
  // Map controller.
  double heading_tolerance_deg = 15;   // move forward when the heading error is within this
  int max_collisions_per_plan = 8;     // more collisions since the last plan count as a controller error
  double bump_radius_m = 0.1;          // fine cells marked as obstacles around a collision point
};

// Checks ranges once (errors name the config key).
Status ValidateFpeConfig(const FpeConfig& config);

class FpePolicy final : public Policy {
 public:
  FpePolicy(int num_slots, const FpeConfig& config);
  ~FpePolicy() override;

  std::string name() const override { return "fpe"; }
  bool privileged() const override { return config_.controller == FpeController::kGtFollower; }
  void Reset(int slot, const BatchSimulator& sim) override;
  void Act(const BatchSimulator& sim, Action* actions) override;
  void Map(const BatchSimulator& sim) override;
  void Plan(const BatchSimulator& sim) override;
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

  struct Slot;
  struct ThreadScratch;

 private:
  ThreadScratch& Scratch();
  void EnsureScratch();
  Action Decide(int slot, const BatchSimulator& sim, ThreadScratch& scratch);
  void MapSlot(int slot, const BatchSimulator& sim, ThreadScratch& scratch);

  FpeConfig config_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::unique_ptr<ThreadScratch>> scratch_;  // [MaxThreads()]
  size_t max_episode_bytes_ = 0;
};

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config);

}  // namespace bn
