#include "src/sim/fpe_policy.h"

#include <algorithm>

#include "src/core/parallel.h"
#include "src/sim/batch_simulator.h"

namespace bn {

namespace k = bn::kernels;

FpePolicy::FpePolicy(int num_slots, const FpeConfig& config) : config_(config) {
  slots_.reserve(static_cast<size_t>(num_slots));
  for (int i = 0; i < num_slots; ++i) slots_.push_back(std::make_unique<FpeAgentSlot>());
}

FpePolicy::~FpePolicy() = default;

void FpePolicy::Reset(int slot, const BatchSimulator& sim) {
  ResetFpeAgent(config_, sim, slot, slots_[static_cast<size_t>(slot)].get());
}

void FpePolicy::SetPlanObserver(int slot, PlanObserver* observer) { slots_[static_cast<size_t>(slot)]->observer = observer; }

namespace {

// make_plan for the 'Explore' action (MakeFpePlan), then the shared bookkeeping.
void PlanOne(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* st, FpeAgentScratch* ts) {
  BeginFpePlan(st);
  const k::MapCameraPose cam = AgentCameraPose(*st, sim, s);
  FpePlanRequest req;
  req.found_goal = st->map.GoalSeen();
  req.failed_mode = st->failed_mode;
  req.camera_x_m = cam.x_m;
  req.camera_y_m = cam.y_m;
  MakeFpePlan(config.plan, st->map, req, &ts->plan, &ts->profile, &st->plan);
  PlanValuesView maps;
  if (st->observer) {
    const FpePlanScratch& ps = ts->plan;
    const size_t n = st->plan.navigable_cells;
    maps.nav_cells = k::Span<const int32_t>(ps.nav_cells.data(), n);
    if (st->plan.has_target) maps.values = ps.values;
    if (st->plan.has_target && st->plan.kind != FpePlanKind::kApproach) maps.action = ps.action;
    maps.frontier_points = k::Span<const k::Point2d>(ps.frontier_points.data(), st->plan.frontier_points);
  }
  ApplyFpePlan(config, cam, sim.batch().steps[s], maps, st, ts);
}

}  // namespace

void FpePolicy::Act(const BatchSimulator& sim, Action* actions) {
  scratch_.Ensure();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      if (!sim.Running(s)) continue;
      actions[i] = DecideFpeAgent(config_, sim, s, slots_[i].get(), &scratch_.Local());
    }
  }, 1);
}

void FpePolicy::Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {
  scratch_.Ensure();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (!frames[i]) continue;
      MapAgentFrame(config_, sim, static_cast<int>(i), slots_[i].get(), &scratch_.Local());
    }
  }, 1);
}

void FpePolicy::Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) {
  scratch_.Ensure();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (!frames[i] || slots_[i]->rotation_count != config_.scan_turns) continue;
      PlanOne(config_, sim, static_cast<int>(i), slots_[i].get(), &scratch_.Local());
    }
  }, 1);
  for (size_t i = 0; i < slots_.size(); ++i) {
    if (sim.Running(static_cast<int>(i))) max_episode_bytes_ = std::max(max_episode_bytes_, EpisodeBytes(static_cast<int>(i)));
  }
}

PolicyEpisodeStats FpePolicy::Stats(int slot) const { return slots_[static_cast<size_t>(slot)]->stats; }

size_t FpePolicy::EpisodeBytes(int slot) const { return FpeAgentBytes(*slots_[static_cast<size_t>(slot)]); }

FpePolicy::SlotView FpePolicy::View(int slot) const {
  const FpeAgentSlot& st = *slots_[static_cast<size_t>(slot)];
  SlotView v;
  v.rotation_mode = st.rotation_mode;
  v.rotation_count = st.rotation_count;
  v.failed_mode = st.failed_mode;
  v.found_goal = st.found_goal;
  v.plans = st.stats.plans;
  v.last_plan_kind = st.plan.kind;
  v.waypoint = st.waypoint;
  return v;
}

const FpeEpisodeMap& FpePolicy::EpisodeMap(int slot) const { return slots_[static_cast<size_t>(slot)]->map; }
const FpePlanResult& FpePolicy::LastPlan(int slot) const { return slots_[static_cast<size_t>(slot)]->plan; }

std::string FpePolicy::ProfileJson() const {
  FpeProfile total;
  for (const auto& s : scratch_.all()) total.Merge(s->profile);
  std::string j = FpeProfileJson(total);
  j.pop_back();
  return j + ", \"episode_bytes_max\": " + std::to_string(max_episode_bytes_) + "}";
}

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config) {
  return std::make_unique<FpePolicy>(num_slots, config);
}

}  // namespace bn
