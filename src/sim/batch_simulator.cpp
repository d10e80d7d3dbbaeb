#include "src/sim/batch_simulator.h"

#include <algorithm>
#include <cmath>

#include "kernels/seen_objects.h"
#include "src/core/config_keys.h"
#include "src/core/parallel.h"
#include "src/render/renderer.h"
#include "src/scene/scene_mesh.h"

namespace bn {

void IndexSceneCategories(SceneResources* scene) {
  scene->object_category.clear();
  scene->category_names.clear();
  if (!scene->mesh) return;
  int32_t max_id = -1;
  for (const auto& object : scene->mesh->objects) max_id = std::max(max_id, object.id);
  scene->object_category.assign(static_cast<size_t>(max_id + 1), -1);
  for (const auto& object : scene->mesh->objects) {
    if (object.id < 0) continue;
    auto it = std::find(scene->category_names.begin(), scene->category_names.end(), object.category);
    int32_t index = static_cast<int32_t>(it - scene->category_names.begin());
    if (it == scene->category_names.end()) scene->category_names.push_back(object.category);
    scene->object_category[static_cast<size_t>(object.id)] = index;
  }
}

const KeyTable<SimConfig>& SimConfigKeys() {
  static const KeyTable<SimConfig> keys =
      KeyTable<SimConfig>("SimConfig")
          .Number("sim.max_steps", &SimConfig::max_steps, ConfigRange::Closed(1, 1000000),
                  "actions per episode, STOP included (habitat: 500)")
          .Include(&SimConfig::dynamics, DynamicsConfigKeys())
          .Number("sim.success_distance_m", &SimConfig::success_distance_m, ConfigRange::OpenClosed(0, 100),
                  "success: STOP with geodesic distance to a goal view point below this (habitat's ObjectNav: 0.1)")
          .Number("sim.seed", &SimConfig::seed, ConfigRange::Closed(0, 9007199254740992.0),
                  "run seed for every CounterRng stream")
          .Include(&SimConfig::camera, CameraSpecKeys());
  return keys;
}

Status ValidateSimConfig(const SimConfig& c) {
  BN_RETURN_IF_ERROR(SimConfigKeys().Validate(c));  // sim.*, camera.*
  if (!(c.target_seen_fraction > 0 && c.target_seen_fraction <= 1)) {
    return InvalidArgument("sim.target_seen_fraction must be in (0, 1]");
  }
  return Status::Ok();
}

void EpisodeBatch::Resize(int n) {
  num_slots = n;
  const size_t s = static_cast<size_t>(n);
  active.assign(s, 0);
  done.assign(s, 0);
  scene.assign(s, nullptr);
  episode.assign(s, nullptr);
  position.assign(s, Vec3f{});
  yaw_rad.assign(s, 0.f);
  steps.assign(s, 0);
  last_action.assign(s, -1);
  collided.assign(s, 0);
  stop_called.assign(s, 0);
  path_length_m.assign(s, 0.f);
  start_distance_m.assign(s, 0.f);
  closest_view_point.assign(s, -1);
  distance_to_goal_m.assign(s, 0.f);
  optimal_actions.assign(s, -1);
  object_goal.assign(s, -1);
  goal_object_mask.assign(s, {});
  target_seen.assign(s, 0);
  goals.assign(s, NavGoals{});
  metrics.assign(s, EpisodeMetrics{});
}

Result<std::unique_ptr<BatchSimulator>> BatchSimulator::Create(const SimConfig& config, int num_slots) {
  BN_RETURN_IF_ERROR(ValidateSimConfig(config));
  if (num_slots <= 0) return InvalidArgument("batch size must be positive (got " + std::to_string(num_slots) + ")");
  std::unique_ptr<BatchSimulator> sim(new BatchSimulator());
  sim->config_ = config;
  if (sim->config_.detector) BN_RETURN_IF_ERROR(perception::ValidateDetectorModel(&*sim->config_.detector));
  sim->follower_config_.goal_radius_m = config.success_distance_m;
  sim->follower_config_.dynamics = config.dynamics;
  sim->batch_.Resize(num_slots);
  BN_ASSIGN_OR_RETURN(sim->renderer_, BatchRenderer::Create(config.camera, num_slots, config.rgb));
  sim->poses_.resize(static_cast<size_t>(num_slots));
  sim->scenes_.assign(static_cast<size_t>(num_slots), nullptr);
  sim->render_mask_.assign(static_cast<size_t>(num_slots), 0);
  sim->just_finished_.assign(static_cast<size_t>(num_slots), 0);
  sim->new_frames_.assign(static_cast<size_t>(num_slots), 0);
  if (config.detector) {
    sim->detector_episode_.resize(static_cast<size_t>(num_slots));
    sim->detected_.assign(static_cast<size_t>(num_slots) * config.camera.width * config.camera.height, -1);
  }
  return sim;
}

BatchSimulator::~BatchSimulator() = default;

Status BatchSimulator::ResetOne(int slot, const EpisodeSpec& episode, const SceneResources& scene) {
  EpisodeBatch& b = batch_;
  const NavMesh& nav = *scene.navmesh;
  const std::string label = "episode " + episode.scene_id + "/" + episode.episode_id;
  auto snapped = nav.Snap(episode.start.position);
  if (!snapped) return InvalidArgument(label + ": start position is not on the navmesh");
  const float dx = snapped->x - episode.start.position.x, dz = snapped->z - episode.start.position.z;
  if (std::sqrt(dx * dx + dz * dz) > config_.start_snap_max_m) {
    return InvalidArgument(label + ": start position is off the navmesh (nearest navigable point " +
                           std::to_string(std::sqrt(dx * dx + dz * dz)) + " m away)");
  }
  if (episode.view_points.empty()) return InvalidArgument(label + ": the goal has no view points");
  NavGoals goals = nav.PrepareGoals(episode.view_points.data(), episode.view_points.size());
  const AgentPose start{*snapped, episode.start.yaw_rad};
  int closest = -1;
  const float d0 = nav.GeodesicDistance(start.position, goals, &closest);
  if (!std::isfinite(d0)) {
    return InvalidArgument(label + ": no goal view point is reachable from the start (island " +
                           std::to_string(nav.IslandId(start.position)) + ")");
  }
  b.optimal_actions[slot] =
      config_.optimal_actions
          ? OptimalActionCount(nav, follower_config_, start, episode.view_points.data(), episode.view_points.size())
          : -1;
  b.goals[slot] = std::move(goals);
  b.scene[slot] = &scene;
  b.episode[slot] = &episode;
  b.position[slot] = start.position;
  b.yaw_rad[slot] = WrapYaw(start.yaw_rad);
  b.steps[slot] = 0;
  b.last_action[slot] = -1;
  b.collided[slot] = 0;
  b.stop_called[slot] = 0;
  b.path_length_m[slot] = 0;
  b.start_distance_m[slot] = d0;
  b.closest_view_point[slot] = closest;
  b.distance_to_goal_m[slot] = d0;
  b.object_goal[slot] = episode.object_goal;
  if (config_.detector) {
    perception::BeginDetectorEpisode(*config_.detector, config_.seed, episode.key, scene.object_category,
                                     scene.category_names, &detector_episode_[static_cast<size_t>(slot)]);
  }
  // Goal pixels: the episode's goal instances, or every instance of the goal category when none are named.
  auto& mask = b.goal_object_mask[slot];
  mask.assign(scene.object_category.size(), 0);
  if (!episode.goal_object_ids.empty()) {
    for (int32_t id : episode.goal_object_ids) {
      if (id >= 0 && static_cast<size_t>(id) < mask.size()) mask[static_cast<size_t>(id)] = 1;
    }
  } else {
    for (size_t id = 0; id < mask.size(); ++id) {
      const int32_t c = scene.object_category[id];
      mask[id] = (c >= 0 && scene.category_names[static_cast<size_t>(c)] == episode.object_category) ? 1 : 0;
    }
  }
  b.target_seen[slot] = 0;
  b.metrics[slot] = EpisodeMetrics{};
  b.done[slot] = 0;
  b.active[slot] = 1;
  return Status::Ok();
}

std::vector<Status> BatchSimulator::Reset(const std::vector<int>& slots,
                                          const std::vector<const EpisodeSpec*>& episodes,
                                          const std::vector<const SceneResources*>& scenes) {
  std::vector<Status> status(slots.size());
  ParallelFor(slots.size(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      batch_.active[slots[i]] = 0;
      status[i] = ResetOne(slots[i], *episodes[i], *scenes[i]);
    }
  });
  std::fill(render_mask_.begin(), render_mask_.end(), 0);
  for (size_t i = 0; i < slots.size(); ++i) {
    if (status[i].ok()) render_mask_[slots[i]] = 1;
  }
  RenderSlots(render_mask_);
  for (size_t i = 0; i < slots.size(); ++i) {
    if (status[i].ok()) CheckTargetSeen(slots[i]);
  }
  std::fill(render_mask_.begin(), render_mask_.end(), 0);
  return status;
}

void BatchSimulator::Release(int slot) {
  batch_.active[slot] = 0;
  batch_.done[slot] = 0;
  batch_.scene[slot] = nullptr;
  batch_.episode[slot] = nullptr;
  batch_.goals[slot] = NavGoals{};
}

void BatchSimulator::Move(const Action* actions, const std::function<bool(int)>& frozen) {
  EpisodeBatch& b = batch_;
  ParallelFor(
      static_cast<size_t>(b.num_slots),
      [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
          render_mask_[s] = 0;
          if (!b.active[s] || b.done[s] || (frozen && frozen(static_cast<int>(s)))) continue;
          const Action action = actions[s];
          bool collided = false;
          const AgentPose before = b.Pose(static_cast<int>(s));
          const AgentPose after = StepAgent(*b.scene[s]->navmesh, before, action, config_.dynamics, &collided);
          b.path_length_m[s] += Distance(before.position, after.position);
          b.position[s] = after.position;
          b.yaw_rad[s] = after.yaw_rad;
          b.collided[s] = collided ? 1 : 0;
          b.last_action[s] = static_cast<int32_t>(action);
          b.steps[s] += 1;
          if (action == Action::kStop) b.stop_called[s] = 1;
          // STOP ends the episode without a new observation; every other action needs one.
          render_mask_[s] = action == Action::kStop ? 0 : 1;
        }
      },
      4);
}

void BatchSimulator::Sense(const std::function<bool(int)>& rgb_wanted) {
  for (int s = 0; s < batch_.num_slots; ++s) {
    new_frames_[s] = render_mask_[s] && batch_.steps[s] < config_.max_steps ? 1 : 0;
  }
  if (!rgb_wanted || !config_.rgb) {
    RenderSlots(render_mask_);
    return;
  }
  rgb_mask_.resize(render_mask_.size());
  for (size_t s = 0; s < render_mask_.size(); ++s)
    rgb_mask_[s] = render_mask_[s] && rgb_wanted(static_cast<int>(s)) ? 1 : 0;
  RenderSlots(render_mask_, rgb_mask_.data());
}

void BatchSimulator::RenderSlots(const std::vector<uint8_t>& mask, const uint8_t* rgb_wanted) {
  bool any = false;
  for (int s = 0; s < batch_.num_slots; ++s) {
    scenes_[s] = batch_.scene[s] ? batch_.scene[s]->render.get() : nullptr;
    poses_[s] = batch_.Pose(s);
    any = any || (mask[s] && scenes_[s]);
  }
  if (!any) return;
  // Every masked slot has a scene (set at reset), so Render cannot fail here.
  renderer_->Render(scenes_.data(), poses_.data(), mask.data(), batch_.num_slots, SensorMode::kPacket, rgb_wanted);
}

void BatchSimulator::CheckTargetSeen(int slot) {
  EpisodeBatch& b = batch_;
  if (b.target_seen[slot]) return;
  const int pixels = config_.camera.width * config_.camera.height;
  const int threshold = std::max(1, static_cast<int>(std::ceil(config_.target_seen_fraction * pixels)));
  const int64_t count = kernels::SumMaskOverIds(
      kernels::Span<const int32_t>(semantic(slot), static_cast<size_t>(pixels)), b.goal_object_mask[slot]);
  if (count >= threshold) b.target_seen[slot] = 1;
}

void BatchSimulator::Detect(const std::vector<uint8_t>& frames) {
  if (!config_.detector) return;
  const size_t bound = static_cast<size_t>(ThreadIndexBound());
  while (detector_scratch_.size() < bound) detector_scratch_.push_back(std::make_unique<perception::DetectorScratch>());
  const int32_t w = config_.camera.width, h = config_.camera.height;
  ParallelFor(static_cast<size_t>(batch_.num_slots), [&](size_t begin, size_t end) {
    perception::DetectorScratch& scratch =
        *detector_scratch_[static_cast<size_t>(ThreadIndex()) % detector_scratch_.size()];
    for (size_t s = begin; s < end; ++s) {
      if (!frames[s]) continue;
      const int slot = static_cast<int>(s);
      perception::DetectFrame(*config_.detector, {semantic(slot), depth(slot), w, h}, batch_.steps[s],
                              &detector_episode_[s], &scratch, detected_.data() + s * static_cast<size_t>(w * h));
    }
  });
}

const int32_t* BatchSimulator::perceived_ids(int slot) const {
  if (!config_.detector) return semantic(slot);
  return detected_.data() +
         static_cast<size_t>(slot) * static_cast<size_t>(config_.camera.width * config_.camera.height);
}

PerceivedObjects BatchSimulator::perceived_objects(int slot) const {
  if (config_.detector) {
    const perception::DetectorEpisode& e = detector_episode_[static_cast<size_t>(slot)];
    return {&e.label_category, &e.category_names, e.num_instances};
  }
  const SceneResources& scene = *batch_.scene[slot];
  return {&scene.object_category, &scene.category_names, static_cast<int32_t>(scene.object_category.size())};
}

void BatchSimulator::Score() {
  EpisodeBatch& b = batch_;
  std::fill(just_finished_.begin(), just_finished_.end(), 0);
  ParallelFor(
      static_cast<size_t>(b.num_slots),
      [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
          if (!b.active[s] || b.done[s]) continue;
          const int slot = static_cast<int>(s);
          if (render_mask_[s]) CheckTargetSeen(slot);
          if (b.stop_called[s] || b.steps[s] >= config_.max_steps) {
            b.distance_to_goal_m[s] = b.scene[s]->navmesh->GeodesicDistance(b.position[s], b.goals[s]);
            b.metrics[s] = ComputeMetrics(Outcome(slot), config_.success_distance_m);
            b.done[s] = 1;
            just_finished_[s] = 1;
          }
        }
      },
      2);
  finished_.clear();
  for (int s = 0; s < b.num_slots; ++s) {
    if (just_finished_[s]) finished_.push_back(s);
  }
}

const float* BatchSimulator::depth(int slot) const { return renderer_->depth(slot); }
const int32_t* BatchSimulator::semantic(int slot) const { return renderer_->semantic(slot); }
const uint8_t* BatchSimulator::rgb(int slot) const { return renderer_->rgb(slot); }
CameraIntrinsics BatchSimulator::intrinsics() const { return renderer_->intrinsics(); }

EpisodeOutcome BatchSimulator::Outcome(int slot) const {
  const EpisodeBatch& b = batch_;
  EpisodeOutcome o;
  o.stop_called = b.stop_called[slot] != 0;
  o.start_distance_m = b.start_distance_m[slot];
  o.final_distance_m = b.distance_to_goal_m[slot];
  o.path_length_m = b.path_length_m[slot];
  o.actions = b.steps[slot];
  o.optimal_actions = b.optimal_actions[slot];
  return o;
}

}  // namespace bn
