#pragma once
// FPE, the paper's Frontier Proximity Explorer (§4.1, Algorithm 1) as its code runs it (SCR objnav_agent
// --agent frontier --gt_semantics): per-episode map every step, a plan after a 12-turn scan and at every
// replan (13 turns), and a low-level controller that follows the plan's waypoints.
//
// FPE is MapPolicy (src/sim/map_policy.h: the shared agent's reset, map and decide stages) with one hook:
// StartPlan = MakeFpePlan, the 'Explore' plan, then ApplyFpePlan. It asks no LLM, so no slot ever waits.
// The seed's act(obs_t) = mapper.update(obs_t) + [make_plan] + decide is our Map + Plan of step t-1 followed
// by the Act of step t, with obs_t identical (the pose does not change in between).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/sim/fpe_agent.h"
#include "src/sim/map_policy.h"
#include "src/sim/policy.h"

namespace bn {

struct FpeSlot {
  FpeAgentSlot agent;
};
struct FpeScratch {
  FpeAgentScratch agent;
};

class FpePolicy final : public MapPolicy<FpeSlot, FpeScratch> {
 public:
  FpePolicy(int num_slots, const FpeConfig& config);

  std::string name() const override { return "fpe"; }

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
  SlotView View(int s) const;
  const FpeEpisodeMap& EpisodeMap(int s) const { return slot(s).agent.map; }
  const FpePlanResult& LastPlan(int s) const { return slot(s).agent.plan; }

 private:
  void StartPlan(int s, const BatchSimulator& sim, FpeSlot& slot, FpeScratch& scratch) override;
};

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config);

}  // namespace bn
