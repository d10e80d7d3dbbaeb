#include "src/sim/fpe_policy.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "kernels/waypoint.h"
#include "src/core/parallel.h"
#include "src/scene/scene_mesh.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/fpe_controller.h"

namespace bn {

namespace k = bn::kernels;

Status ValidateFpeConfig(const FpeConfig& c) {
  auto bad = [](const std::string& key, const std::string& why) { return InvalidArgument(key + " " + why); };
  if (!(c.map.resolution_m > 0)) return bad("map.resolution_m", "must be positive");
  if (!(c.map.grid_resolution_m >= c.map.resolution_m)) return bad("map.grid_resolution_m", "must be >= map.resolution_m");
  if (std::abs(c.plan.grid_resolution_m - c.map.grid_resolution_m) > 1e-12) {
    return bad("policy grid resolution", "must equal map.grid_resolution_m");
  }
  if (!(c.map.margin_m >= 0)) return bad("map.margin_m", "must be >= 0");
  if (!(c.map.max_extent_m >= 1)) return bad("map.max_extent_m", "must be >= 1");
  if (c.map.pixel_stride < 1) return bad("map.pixel_stride", "must be >= 1");
  if (!(c.plan.r_fpe_m > 0)) return bad("policy.r_fpe_m", "must be positive");
  if (!(c.plan.semantic_radius_m > 0)) return bad("policy.semantic_radius_m", "must be positive");
  if (!(c.plan.approach_radius_m > 0)) return bad("policy.approach_radius_m", "must be positive");
  if (!(c.plan.obstacle.clearance_m > 0)) return bad("policy.obstacle_clearance_m", "must be positive");
  if (c.scan_turns < 0) return bad("policy.scan_turns", "must be >= 0");
  if (!(c.replan_distance_m > 0)) return bad("policy.replan_distance_m", "must be positive");
  if (!(c.waypoint_advance_m > 0)) return bad("policy.waypoint_advance_m", "must be positive");
  if (!(c.follower_goal_radius_m > 0)) return bad("policy.goal_radius_m", "must be positive");
  if (!(c.heading_tolerance_deg > 0)) return bad("policy.heading_tolerance_deg", "must be positive");
  return Status::Ok();
}

// Everything one slot keeps between steps. Buffers survive the slot's episodes.
struct FpePolicy::Slot {
  FpeEpisodeMap map;
  bool needs_initial_map = false;
  // The seed's agent state (objnav_agent reset()).
  bool rotation_mode = true;
  int rotation_count = 0;
  bool failed_mode = false;
  bool found_goal = false;
  k::Point3f plan_position;  // camera, mapper frame, at the last plan
  FpePlanResult plan;
  size_t path_begin = 0;
  k::Point2d waypoint;
  PolicyEpisodeStats stats;
  std::optional<GreedyFollower> follower;
  MapControllerState controller;
};

struct FpePolicy::ThreadScratch {
  FpeMapScratch map;
  FpePlanScratch plan;
  MapControllerScratch controller;
  FpeProfile profile;
};

namespace {

k::MapCameraPose CameraPose(const FpeEpisodeMap& m, const EpisodeBatch& b, int s, float camera_height_m) {
  const Vec3f cam = b.position[s] + Vec3f{0.f, camera_height_m, 0.f};
  return k::MapPoseFromHabitat(cam.x, cam.y, cam.z, b.yaw_rad[s], m.origin_world.x, m.origin_world.y, m.origin_world.z);
}

// A frame exists for this step and another action will follow it.
bool NeedsFrame(const BatchSimulator& sim, int s) {
  const EpisodeBatch& b = sim.batch();
  return sim.Running(s) && b.last_action[s] != static_cast<int32_t>(Action::kStop) && b.steps[s] < sim.config().max_steps;
}

MapControllerParams ControllerParams(const FpeConfig& c) {
  MapControllerParams p;
  p.goal_radius_m = c.follower_goal_radius_m;
  p.heading_tolerance_deg = c.heading_tolerance_deg;
  p.max_collisions_per_plan = c.max_collisions_per_plan;
  p.bump_radius_m = c.bump_radius_m;
  p.astar = c.plan.astar;
  return p;
}

}  // namespace

FpePolicy::FpePolicy(int num_slots, const FpeConfig& config) : config_(config) {
  slots_.reserve(static_cast<size_t>(num_slots));
  for (int i = 0; i < num_slots; ++i) slots_.push_back(std::make_unique<Slot>());
}

FpePolicy::~FpePolicy() = default;

void FpePolicy::EnsureScratch() {
  // TBB may hand out arena slot indices up to the hardware concurrency even under a lower thread limit.
  const size_t n = static_cast<size_t>(std::max({MaxThreads(), static_cast<int>(std::thread::hardware_concurrency()), 1}));
  while (scratch_.size() < n) scratch_.push_back(std::make_unique<ThreadScratch>());
}

FpePolicy::ThreadScratch& FpePolicy::Scratch() {
  // The index is the thread's slot in the (default) arena every stage runs in, so two bodies running at
  // the same time never share scratch; scratch never influences results, only speed.
  const int index = ThreadIndex();
  return *scratch_[static_cast<size_t>(index) % scratch_.size()];
}

void FpePolicy::Reset(int slot, const BatchSimulator& sim) {
  Slot& st = *slots_[static_cast<size_t>(slot)];
  const EpisodeBatch& b = sim.batch();
  const SceneResources& scene = *b.scene[slot];
  const EpisodeSpec& episode = *b.episode[slot];

  FpeMapEpisodeInfo info;
  if (scene.mesh) info.scene_bounds = scene.mesh->bounds;
  info.initial_camera_world = b.position[slot] + Vec3f{0.f, sim.config().camera.height_m, 0.f};
  info.object_category = &scene.object_category;
  info.category_names = &scene.category_names;
  // The goal classes: the episode's category, plus the scene category of every goal instance (the seed's
  // goals set from episode.goals; for HM3D it takes object_name.split('_')[0]).
  info.goal_categories.push_back(episode.object_category);
  for (int32_t id : episode.goal_object_ids) {
    if (id < 0 || static_cast<size_t>(id) >= scene.object_category.size()) continue;
    const int32_t c = scene.object_category[static_cast<size_t>(id)];
    if (c < 0) continue;
    const std::string& name = scene.category_names[static_cast<size_t>(c)];
    if (std::find(info.goal_categories.begin(), info.goal_categories.end(), name) == info.goal_categories.end()) {
      info.goal_categories.push_back(name);
    }
  }
  ResetEpisodeMap(config_.map, info, &st.map);

  st.needs_initial_map = true;
  st.rotation_mode = true;
  st.rotation_count = 0;
  st.failed_mode = false;
  st.found_goal = false;
  st.plan_position = {};
  st.plan.path.clear();
  st.plan.plan_weights.clear();
  st.plan.kind = FpePlanKind::kNormal;
  st.path_begin = 0;
  st.waypoint = {};
  st.stats = PolicyEpisodeStats{};
  ResetMapController(&st.controller);
  if (config_.controller == FpeController::kGtFollower) {
    GreedyFollowerConfig fc;
    fc.goal_radius_m = config_.follower_goal_radius_m;
    fc.dynamics = sim.config().dynamics;
    st.follower.emplace(*scene.navmesh, fc);
  } else {
    st.follower.reset();
  }
}

void FpePolicy::MapSlot(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  Slot& st = *slots_[static_cast<size_t>(s)];
  const CameraIntrinsics ki = sim.intrinsics();
  FpeFrame frame;
  frame.depth_m = sim.depth(s);
  frame.instance_ids = sim.semantic(s);
  frame.intrinsics = {sim.config().camera.width, sim.config().camera.height, ki.f_px, ki.cx, ki.cy};
  frame.camera = CameraPose(st.map, sim.batch(), s, sim.config().camera.height_m);
  MapFrame(config_.map, frame, &st.map, &ts.map, &ts.profile);
}

namespace {

void PlanOne(const FpeConfig& config, FpePolicy::Slot& st, const k::MapCameraPose& cam, FpePlanScratch* scratch,
             MapControllerScratch* controller_scratch, FpeProfile* profile);

}  // namespace

void FpePolicy::Act(const BatchSimulator& sim, Action* actions) {
  EnsureScratch();
  const int n = sim.num_slots();
  ParallelFor(static_cast<size_t>(n), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      if (!sim.Running(s)) continue;
      ThreadScratch& ts = Scratch();
      Slot& st = *slots_[i];
      if (st.needs_initial_map) {
        // The reset observation: the seed's first act(obs) maps it before deciding.
        st.needs_initial_map = false;
        MapSlot(s, sim, ts);
        if (st.rotation_count == config_.scan_turns) {
          PlanOne(config_, st, CameraPose(st.map, sim.batch(), s, sim.config().camera.height_m), &ts.plan, &ts.controller, &ts.profile);
        }
      }
      actions[i] = Decide(s, sim, ts);
    }
  }, 1);
}

void FpePolicy::Map(const BatchSimulator& sim) {
  EnsureScratch();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      if (!NeedsFrame(sim, s)) continue;
      MapSlot(s, sim, Scratch());
    }
  }, 1);
}

namespace {

void PlanOne(const FpeConfig& config, FpePolicy::Slot& st, const k::MapCameraPose& cam, FpePlanScratch* scratch,
             MapControllerScratch* controller_scratch, FpeProfile* profile) {
  st.rotation_mode = false;
  st.rotation_count = 0;
  FpePlanRequest req;
  req.found_goal = st.map.GoalSeen();
  req.failed_mode = st.failed_mode;
  req.camera_x_m = cam.x_m;
  req.camera_y_m = cam.y_m;
  MakeFpePlan(config.plan, st.map, req, scratch, profile, &st.plan);
  st.found_goal = st.plan.found_goal;
  st.stats.plans += 1;
  if (!st.plan.non_empty_action_map) st.stats.empty_avm_plans += 1;
  if (st.found_goal) st.stats.target_detected = true;
  st.plan_position = {static_cast<float>(cam.x_m), static_cast<float>(cam.y_m), static_cast<float>(cam.h_m)};
  st.path_begin = 0;
  st.waypoint = st.plan.waypoint;
  if (config.controller == FpeController::kMap) {
    FpeTimer t(profile, FpeKernel::kControllerGrid);
    MapControllerOnPlan(ControllerParams(config), st.map, &st.controller, controller_scratch);
  }
}

}  // namespace

void FpePolicy::Plan(const BatchSimulator& sim) {
  EnsureScratch();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      Slot& st = *slots_[i];
      if (!NeedsFrame(sim, s) || st.rotation_count != config_.scan_turns) continue;
      ThreadScratch& ts = Scratch();
      PlanOne(config_, st, CameraPose(st.map, sim.batch(), s, sim.config().camera.height_m), &ts.plan, &ts.controller, &ts.profile);
    }
  }, 1);
  for (size_t i = 0; i < slots_.size(); ++i) {
    if (sim.Running(static_cast<int>(i))) max_episode_bytes_ = std::max(max_episode_bytes_, EpisodeBytes(static_cast<int>(i)));
  }
}

Action FpePolicy::Decide(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  Slot& st = *slots_[static_cast<size_t>(s)];
  if (st.rotation_mode) {
    st.rotation_count += 1;
    return Action::kTurnRight;
  }
  const EpisodeBatch& b = sim.batch();
  const k::MapCameraPose cam = CameraPose(st.map, b, s, sim.config().camera.height_m);
  k::WaypointAdvanceParams wp;
  wp.advance_radius_m = config_.waypoint_advance_m;
  k::AdvanceWaypoint(st.plan.path, &st.path_begin, cam.x_m, cam.y_m, wp, &st.waypoint);

  Action action = Action::kStop;
  bool error = false;
  if (config_.controller == FpeController::kGtFollower) {
    FpeTimer t(&ts.profile, FpeKernel::kFollower);
    // The waypoint goes back to Habitat at the agent base's height (objnav_agent: pid_waypoint).
    const Vec3f goal{static_cast<float>(st.waypoint.x + st.map.origin_world.x), b.position[s].y,
                     static_cast<float>(st.waypoint.y + st.map.origin_world.z)};
    const FollowerDecision d = st.follower->NextAction(b.Pose(s), goal);
    error = d.status != FollowerStatus::kOk;  // GreedyFollowerError -> a = None
    action = d.action;
  } else {
    FpeTimer t(&ts.profile, FpeKernel::kMapController);
    const MapControllerParams params = ControllerParams(config_);
    if (b.last_action[s] == static_cast<int32_t>(Action::kMoveForward) && b.collided[s]) {
      MapControllerOnCollision(params, cam, config_.map.bands, &st.controller, &st.map);
    }
    const MapControllerDecision d = MapControllerStep(params, cam, st.waypoint, &st.controller, &ts.controller);
    error = d.error;
    action = d.action;
  }

  const double mx = cam.x_m - st.plan_position.x, my = cam.y_m - st.plan_position.y, mh = cam.h_m - st.plan_position.h;
  const double moved = std::sqrt(mx * mx + my * my + mh * mh);
  if (error) {
    st.failed_mode = true;
    st.rotation_mode = true;
    return Action::kTurnRight;
  }
  if ((action == Action::kStop || moved > config_.replan_distance_m) && (!st.found_goal || st.failed_mode)) {
    st.failed_mode = false;
    st.rotation_mode = true;
    return Action::kTurnRight;
  }
  return action;  // STOP here ends the episode: the goal was found and the controller reached its waypoint
}

PolicyEpisodeStats FpePolicy::Stats(int slot) const { return slots_[static_cast<size_t>(slot)]->stats; }

size_t FpePolicy::EpisodeBytes(int slot) const {
  const Slot& st = *slots_[static_cast<size_t>(slot)];
  return sizeof(Slot) + st.map.Bytes() + st.plan.path.size() * sizeof(k::Point2d) +
         st.plan.plan_weights.size() * sizeof(int32_t) + st.controller.Bytes();
}

FpePolicy::SlotView FpePolicy::View(int slot) const {
  const Slot& st = *slots_[static_cast<size_t>(slot)];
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
  for (const auto& s : scratch_) total.Merge(s->profile);
  std::string j = FpeProfileJson(total);
  j.pop_back();
  return j + ", \"episode_bytes_max\": " + std::to_string(max_episode_bytes_) + "}";
}

std::unique_ptr<Policy> MakeFpePolicy(int num_slots, const FpeConfig& config) {
  return std::make_unique<FpePolicy>(num_slots, config);
}

}  // namespace bn
