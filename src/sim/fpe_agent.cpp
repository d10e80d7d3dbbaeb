#include "src/sim/fpe_agent.h"

#include <algorithm>
#include <cmath>

#include "kernels/waypoint.h"
#include "src/scene/scene_mesh.h"
#include "src/sim/batch_simulator.h"

namespace bn {

namespace k = bn::kernels;

Status ValidateFpeConfig(const FpeConfig& c) {
  // map.* and policy.*, the rule map.grid_resolution_m >= map.resolution_m, and the plan's copy of
  // map.grid_resolution_m equal to the map's.
  return FpeConfigKeys().Validate(c);
}

namespace {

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

k::MapCameraPose AgentCameraPose(const FpeAgentSlot& agent, const BatchSimulator& sim, int s) {
  const EpisodeBatch& b = sim.batch();
  const FpeEpisodeMap& m = agent.map;
  const Vec3f cam = b.position[s] + Vec3f{0.f, sim.config().camera.height_m, 0.f};
  return k::MapPoseFromHabitat(cam.x, cam.y, cam.z, b.yaw_rad[s], m.origin_world.x, m.origin_world.y, m.origin_world.z);
}

void ResetFpeAgent(const FpeConfig& config, const BatchSimulator& sim, int slot, FpeAgentSlot* st) {
  const EpisodeBatch& b = sim.batch();
  const SceneResources& scene = *b.scene[slot];
  const EpisodeSpec& episode = *b.episode[slot];

  FpeMapEpisodeInfo info;
  if (scene.mesh) info.scene_bounds = scene.mesh->bounds;
  info.initial_camera_world = b.position[slot] + Vec3f{0.f, sim.config().camera.height_m, 0.f};
  // Objects as the policy perceives them (the detector's labels, false positives included, or the GT ids).
  const PerceivedObjects perceived = sim.perceived_objects(slot);
  info.object_category = perceived.category;
  info.category_names = perceived.names;
  if (sim.detector_enabled()) info.true_instances = perceived.true_labels;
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
  ResetEpisodeMap(config.map, info, &st->map);

  st->rotation_mode = true;
  st->rotation_count = 0;
  st->failed_mode = false;
  st->found_goal = false;
  st->plan_position = {};
  st->plan.path.clear();
  st->plan.plan_weights.clear();
  st->plan.kind = FpePlanKind::kNormal;
  st->path_begin = 0;
  st->waypoint = {};
  st->stats = PolicyEpisodeStats{};
  ResetMapController(&st->controller);
  if (config.controller == FpeController::kGtFollower) {
    GreedyFollowerConfig fc;
    fc.goal_radius_m = config.follower_goal_radius_m;
    fc.dynamics = sim.config().dynamics;
    st->follower.emplace(*scene.navmesh, fc);
  } else {
    st->follower.reset();
  }
}

void MapAgentFrame(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* st, FpeAgentScratch* ts) {
  const CameraIntrinsics ki = sim.intrinsics();
  FpeFrame frame;
  frame.depth_m = sim.depth(s);
  frame.instance_ids = sim.perceived_ids(s);
  frame.intrinsics = {sim.config().camera.width, sim.config().camera.height, ki.f_px, ki.cx, ki.cy};
  frame.camera = AgentCameraPose(*st, sim, s);
  MapFrame(config.map, frame, &st->map, &ts->map, &ts->profile);
}

void BeginFpePlan(const BatchSimulator& sim, int s, FpeAgentSlot* st) {
  st->rotation_mode = false;
  st->rotation_count = 0;
  st->plan_camera = AgentCameraPose(*st, sim, s);
  st->plan_step = sim.batch().steps[s];
}

PlanValuesView MadePlanValues(const FpePlanScratch& ps, const FpePlanResult& plan) {
  PlanValuesView maps;
  maps.nav_cells = k::Span<const int32_t>(ps.nav_cells.data(), plan.navigable_cells);
  if (plan.has_target) maps.values = ps.values;
  if (plan.has_target && plan.kind != FpePlanKind::kApproach) maps.action = ps.action;
  maps.frontier_points = k::Span<const k::Point2d>(ps.frontier_points.data(), plan.frontier_points);
  return maps;
}

void ApplyFpePlan(const FpeConfig& config, const PlanValuesView& maps, FpeAgentSlot* st, FpeAgentScratch* ts) {
  const k::MapCameraPose& cam = st->plan_camera;
  st->found_goal = st->plan.found_goal;
  st->stats.plans += 1;
  if (!st->plan.non_empty_action_map) st->stats.empty_avm_plans += 1;
  if (st->found_goal) st->stats.target_detected = true;
  if (st->found_goal && st->plan.kind == FpePlanKind::kApproach) {
    // A goal registration: the approach this plan starts heads for a false detection or a true one.
    st->stats.last_goal_false = st->plan.false_goal;
    if (st->plan.false_goal) st->stats.false_goal_registrations += 1;
  }
  st->plan_position = {static_cast<float>(cam.x_m), static_cast<float>(cam.y_m), static_cast<float>(cam.h_m)};
  st->path_begin = 0;
  st->waypoint = st->plan.waypoint;
  if (config.controller == FpeController::kMap) {
    FpeTimer t(&ts->profile, FpeKernel::kControllerGrid);
    MapControllerOnPlan(ControllerParams(config), st->map, &st->controller, &ts->controller);
  }
  if (st->observer) {
    PlanSnapshotView v;
    v.step = st->plan_step;
    v.map = &st->map;
    v.nav_cells = maps.nav_cells;
    v.values = maps.values;
    v.action = maps.action;
    v.frontier_points = maps.frontier_points;
    v.plan = &st->plan;
    v.camera = cam;
    st->observer->OnPlan(v);
  }
}

Action DecideFpeAgent(const FpeConfig& config, const BatchSimulator& sim, int s, FpeAgentSlot* st,
                      FpeAgentScratch* ts) {
  if (st->rotation_mode) {
    st->rotation_count += 1;
    return Action::kTurnRight;
  }
  const EpisodeBatch& b = sim.batch();
  const k::MapCameraPose cam = AgentCameraPose(*st, sim, s);
  k::WaypointAdvanceParams wp;
  wp.advance_radius_m = config.waypoint_advance_m;
  k::AdvanceWaypoint(st->plan.path, &st->path_begin, cam.x_m, cam.y_m, wp, &st->waypoint);

  Action action = Action::kStop;
  bool error = false;
  if (config.controller == FpeController::kGtFollower) {
    FpeTimer t(&ts->profile, FpeKernel::kFollower);
    // The waypoint goes back to Habitat at the agent base's height (objnav_agent: pid_waypoint).
    const Vec3f goal{static_cast<float>(st->waypoint.x + st->map.origin_world.x), b.position[s].y,
                     static_cast<float>(st->waypoint.y + st->map.origin_world.z)};
    const FollowerDecision d = st->follower->NextAction(b.Pose(s), goal);
    error = d.status != FollowerStatus::kOk;  // GreedyFollowerError -> a = None
    action = d.action;
  } else {
    FpeTimer t(&ts->profile, FpeKernel::kMapController);
    const MapControllerParams params = ControllerParams(config);
    if (b.last_action[s] == static_cast<int32_t>(Action::kMoveForward) && b.collided[s]) {
      MapControllerOnCollision(params, cam, config.map.bands, &st->controller, &st->map);
    }
    const MapControllerDecision d = MapControllerStep(params, cam, st->waypoint, &st->controller, &ts->controller);
    error = d.error;
    action = d.action;
  }

  const double mx = cam.x_m - st->plan_position.x, my = cam.y_m - st->plan_position.y,
               mh = cam.h_m - st->plan_position.h;
  const double moved = std::sqrt(mx * mx + my * my + mh * mh);
  if (error) {
    st->failed_mode = true;
    st->rotation_mode = true;
    return Action::kTurnRight;
  }
  if ((action == Action::kStop || moved > config.replan_distance_m) && (!st->found_goal || st->failed_mode)) {
    st->failed_mode = false;
    st->rotation_mode = true;
    return Action::kTurnRight;
  }
  return action;  // STOP here ends the episode: the goal was found and the controller reached its waypoint
}

size_t FpeAgentBytes(const FpeAgentSlot& st) {
  return sizeof(FpeAgentSlot) + st.map.Bytes() + st.plan.path.size() * sizeof(k::Point2d) +
         st.plan.plan_weights.size() * sizeof(int32_t) + st.controller.Bytes();
}

}  // namespace bn
