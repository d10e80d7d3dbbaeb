#pragma once
// The agent every map-based policy shares (FPE, SHF, LFG, InstructNav-GT): one slot's episode map, the
// seed's act() state machine (objnav_agent.py, seed-code-facts §7) and the bookkeeping after a plan. The
// policies differ only in how a plan's action value map is made; everything here is the same for all.
//
//   reset:  fresh map, rotation_mode, no plan, a follower on the scene's navmesh (GT controller)
//   map:    MapFrame on every new frame (trajectory, layers, seen objects)
//   plan:   when rotation_count reaches scan_turns: BeginFpePlan, the policy's own plan, then ApplyFpePlan
//   decide: TURN_RIGHT while scanning; else waypoint advance, controller call, replan triggers
//
// Free functions over one slot's state; MapPolicy (src/sim/map_policy.h) owns the slots and runs them in its
// parallel stages.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/span.h"
#include "src/core/agent.h"
#include "src/core/parallel.h"
#include "src/core/status.h"
#include "src/nav/greedy_follower.h"
#include "src/sim/fpe_controller.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"
#include "src/sim/fpe_profile.h"
#include "src/sim/plan_observer.h"
#include "src/sim/policy.h"

namespace bn {

class BatchSimulator;

enum class FpeController {
  kGtFollower,  // habitat's ShortestPathFollower on the ground-truth navmesh (the seed; privileged)
  kMap,         // follows A* on the agent's own planning grid; collisions mark cells blocked (not privileged)
};

struct FpeConfig {
  FpeMapParams map;
  FpePlanParams plan;
  FpeController controller = FpeController::kGtFollower;
  int scan_turns = 12;                  // right turns before the first plan; a replan costs scan_turns + 1
  double replan_distance_m = 3.0;       // replan once this far (3-D camera distance) from the last plan's pose
  double waypoint_advance_m = 0.6;      // waypoint advance radius (skip 5, look ahead 2)
  float follower_goal_radius_m = 0.5f;  // ShortestPathFollower(goal_radius=0.5): STOP inside it
  // Map controller.
  double heading_tolerance_deg = 15;  // move forward when the heading error is within this
  int max_collisions_per_plan = 8;    // more collisions since the last plan count as a controller error
  double bump_radius_m = 0.1;         // fine cells marked as obstacles around a collision point
};

// FpeConfigKeys().Check: every map.* / policy.* range and name, map.grid_resolution_m >= map.resolution_m, and
// the plan's grid resolution equal to the map's (one key fills both). Errors name the config key.
Status ValidateFpeConfig(const FpeConfig& config);

template <class S>
class KeyTable;
// map.* and the FPE pipeline's policy.* keys (the plan's, the state machine's and the controller's).
const KeyTable<FpeConfig>& FpeConfigKeys();

// One slot's agent. Buffers survive the slot's episodes (assign keeps capacity).
struct FpeAgentSlot {
  FpeEpisodeMap map;
  // The seed's agent state (objnav_agent reset()).
  bool rotation_mode = true;
  int rotation_count = 0;
  bool failed_mode = false;
  bool found_goal = false;
  kernels::Point3f plan_position;  // camera, mapper frame, at the last plan
  // The plan in progress (kept while the slot waits for an LLM; the pose does not change meanwhile).
  kernels::MapCameraPose plan_camera;  // mapper frame, when the plan started
  int64_t plan_step = 0;               // the episode's step count then
  FpePlanResult plan;
  size_t path_begin = 0;
  kernels::Point2d waypoint;
  PolicyEpisodeStats stats;
  std::optional<GreedyFollower> follower;
  MapControllerState controller;
  PlanObserver* observer = nullptr;  // --save-vis; nullptr = off
};

// Per-thread scratch of the shared stages.
struct FpeAgentScratch {
  FpeMapScratch map;
  FpePlanScratch plan;
  MapControllerScratch controller;
  FpeProfile profile;
};

// One T per worker thread, selected by ThreadIndex() (the slot of the default arena every stage runs in),
// so two bodies running at the same time never share one. Scratch never influences results, only speed.
template <class T>
class PerThread {
 public:
  // Call before a parallel stage (see ThreadIndexBound).
  void Ensure() {
    const size_t n = static_cast<size_t>(ThreadIndexBound());
    while (items_.size() < n) items_.push_back(std::make_unique<T>());
  }
  T& Local() { return *items_[static_cast<size_t>(ThreadIndex()) % items_.size()]; }
  const std::vector<std::unique_ptr<T>>& all() const { return items_; }

 private:
  std::vector<std::unique_ptr<T>> items_;
};

// The camera (RGB sensor) pose of slot s in the slot's mapper frame.
kernels::MapCameraPose AgentCameraPose(const FpeAgentSlot& agent, const BatchSimulator& sim, int s);

// A new episode in slot s: the goal classes (the episode's category plus the scene category of every goal
// instance, as the seed's goals set), a fresh map, the seed's reset() state, a follower for the GT controller.
void ResetFpeAgent(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* agent);
// mapper.update for slot s's current frame.
void MapAgentFrame(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* agent,
                   FpeAgentScratch* scratch);
// The scan of slot s ended: rotation_mode off, counter reset (the start of make_plan); the plan's camera pose
// and step.
void BeginFpePlan(const BatchSimulator& sim, int s, FpeAgentSlot* agent);

// What the plan's value maps were, for the observer (spans valid during the call).
struct PlanValuesView {
  kernels::Span<const int32_t> nav_cells;
  kernels::Span<const float> values, action;
  kernels::Span<const kernels::Point2d> frontier_points;
};
// The maps MakeFpePlan left in `scratch` for `plan` (no values without a target, no A for an approach).
PlanValuesView MadePlanValues(const FpePlanScratch& scratch, const FpePlanResult& plan);
// After agent->plan was made (at agent->plan_camera): found_goal, plan/empty-AVM/detection counters, the plan
// pose, the first waypoint, the map controller's grid, and the observer.
void ApplyFpePlan(const FpeConfig& config, const PlanValuesView& maps, FpeAgentSlot* agent, FpeAgentScratch* scratch);
// The rest of the seed's act(): TURN_RIGHT while scanning (counting the turn), else advance the waypoint, ask
// the controller, and start a scan on a controller error (failure mode), on STOP or after moving
// replan_distance_m unless approaching the goal. STOP returned here ends the episode.
Action DecideFpeAgent(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* agent,
                      FpeAgentScratch* scratch);
// Bytes of the slot's per-episode state (map layers, object memory, path, controller grid).
size_t FpeAgentBytes(const FpeAgentSlot& agent);

}  // namespace bn
