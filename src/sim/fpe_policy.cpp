#include "src/sim/fpe_policy.h"

#include "src/sim/batch_simulator.h"

namespace bn {

FpePolicy::FpePolicy(int num_slots, const FpeConfig& config) : MapPolicy(num_slots, config, nullptr) {}

// make_plan for the 'Explore' action (MakeFpePlan), then the shared bookkeeping.
void FpePolicy::StartPlan(int s, const BatchSimulator& sim, FpeSlot& st, FpeScratch& ts) {
  FpePlanRequest req;
  req.found_goal = st.agent.map.GoalSeen();
  req.failed_mode = st.agent.failed_mode;
  req.camera_x_m = st.agent.plan_camera.x_m;
  req.camera_y_m = st.agent.plan_camera.y_m;
  MakeFpePlan(fpe_.plan, st.agent.map, req, &ts.agent.plan, &ts.agent.profile, &st.agent.plan);
  ApplyFpePlan(fpe_, MadePlanValues(ts.agent.plan, st.agent.plan), &st.agent, &ts.agent);
}

FpePolicy::SlotView FpePolicy::View(int s) const {
  const FpeAgentSlot& a = slot(s).agent;
  return {a.rotation_mode, a.rotation_count, a.failed_mode, a.found_goal, a.stats.plans, a.plan.kind, a.waypoint};
}

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config) {
  return std::make_unique<FpePolicy>(num_slots, config);
}

}  // namespace bn
