#include "src/sim/shf_policy.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <thread>

#include "kernels/dbscan.h"
#include "kernels/map_layers.h"
#include "kernels/waypoint.h"
#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/scene/scene_mesh.h"
#include "src/llm/prompts.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/fpe_controller.h"

namespace bn {

namespace k = bn::kernels;
using Clock = std::chrono::steady_clock;

Status ValidateShfConfig(const ShfConfig& c) {
  BN_RETURN_IF_ERROR(ValidateFpeConfig(c.fpe));
  if (c.k < 1) return InvalidArgument("policy.k must be >= 1");
  if (!(c.temperature >= 0)) return InvalidArgument("policy.temperature must be >= 0");
  if (!(c.r_shf_m > 0)) return InvalidArgument("policy.r_shf_m must be positive");
  if (!(c.cluster_eps_m > 0)) return InvalidArgument("policy.cluster_eps_m must be positive");
  return llm::ValidateLlmClientConfig(c.llm);
}

enum class LlmWait { kNone, kQueued, kSent, kReady };

struct ShfPolicy::Slot {
  FpeEpisodeMap map;
  const SceneResources* scene = nullptr;
  std::string goal;  // the raw episode category, as the code puts it into the prompt
  uint64_t episode_key = 0;   // HashString(scene_id/episode_id): the request seeds' stream
  uint64_t submissions = 0;   // request pairs sent this episode
  bool needs_initial_map = false;
  bool rotation_mode = true;
  int rotation_count = 0;
  bool failed_mode = false;
  bool found_goal = false;
  k::Point3f plan_position;
  FpePlanResult plan;
  size_t path_begin = 0;
  k::Point2d waypoint;
  PolicyEpisodeStats stats;
  std::optional<GreedyFollower> follower;
  MapControllerState controller;

  // The normal plan in progress (kept while the slot waits; the map does not change meanwhile).
  k::MapCameraPose plan_camera;
  std::vector<k::Point2d> frontier_points;
  std::vector<int32_t> labels;                       // DBSCAN cluster per frontier point
  int32_t clusters = 0;
  std::vector<std::vector<std::string>> options;     // the prompt's unique non-empty object sets
  std::vector<int32_t> cluster_option;               // per cluster: index into options, -1 for an empty set
  bool llm_plan = false;                             // the action is 'LLM' (entities and clusters exist)
  bool llm_ok = false;                               // scores came back; false: the FPE map stands in
  bool retry_used = false;                           // max V == 0 already recomputed once
  bool full_fusion = false;                          // LFG's fallback: the full (S + A + H) / 3 stack
  bool landmark = false;                             // after an empty approach map: S (1.5 m) joins the fusion
  std::vector<float> cluster_scores;
  LlmWait wait = LlmWait::kNone;
  llm::RequestId pos_id = 0, neg_id = 0;
  Clock::time_point wait_start;
};

struct ShfPolicy::ThreadScratch {
  FpeMapScratch map;
  FpePlanScratch plan;
  MapControllerScratch controller;
  k::DbscanScratch dbscan;
  std::vector<int32_t> cluster_cells;
  FpeProfile profile;
};

namespace {

k::MapCameraPose CameraPose(const FpeEpisodeMap& m, const EpisodeBatch& b, int s, float camera_height_m) {
  const Vec3f cam = b.position[s] + Vec3f{0.f, camera_height_m, 0.f};
  return k::MapPoseFromHabitat(cam.x, cam.y, cam.z, b.yaw_rad[s], m.origin_world.x, m.origin_world.y, m.origin_world.z);
}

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

// Planar distances from the navigable cells to the fine cells where s->seeds != 0.
void PlanarDistances(const k::GridGeometry& fine, k::Span<const int32_t> nav, FpePlanScratch* s, std::vector<float>* out) {
  s->dist2.resize(fine.cell_count());
  k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(s->seeds.data(), fine.width, fine.height), &s->edt,
                                k::GridView<float>(s->dist2.data(), fine.width, fine.height), {});
  out->resize(nav.size());
  k::GatherPlanarDistances(k::ConstGridView<float>(s->dist2.data(), fine.width, fine.height), fine.resolution_m, nav, *out);
}

// The seed's frontier points (the same grid and rule as MakeFpePlan).
void Frontiers(const FpePlanParams& p, const FpeEpisodeMap& map, FpePlanScratch* s, std::vector<k::Point2d>* out) {
  const k::GridGeometry fgrid = k::BoundingBoxGeometryOfCells(
      map.fine, k::NavigableBounds(map.NavView(), map.ObstacleView(), true), p.grid_resolution_m);
  s->labels.resize(fgrid.cell_count());
  const k::GridView<uint8_t> labels(s->labels.data(), fgrid.width, fgrid.height);
  k::RasterizeCoarseLabels(map.Layers(), fgrid, labels);
  s->frontier_cells.resize(fgrid.cell_count());
  size_t nf = 0;
  k::ExtractFrontiers(labels, p.frontier, &s->frontier, s->frontier_cells, &nf, {});
  out->resize(nf);
  k::CellsToPoints(k::Span<const k::Cell>(s->frontier_cells.data(), nf), fgrid, k::CellPointMode::kCorner, *out);
}

}  // namespace

Result<std::unique_ptr<ShfPolicy>> ShfPolicy::Create(int num_slots, const ShfConfig& config) {
  BN_RETURN_IF_ERROR(ValidateShfConfig(config));
  BN_ASSIGN_OR_RETURN(std::unique_ptr<llm::LlmClient> client, llm::LlmClient::Create(config.llm));
  return std::unique_ptr<ShfPolicy>(new ShfPolicy(num_slots, config, std::move(client)));
}

ShfPolicy::ShfPolicy(int num_slots, const ShfConfig& config, std::unique_ptr<llm::LlmClient> client)
    : config_(config), client_(std::move(client)) {
  for (int i = 0; i < num_slots; ++i) slots_.push_back(std::make_unique<Slot>());
}

ShfPolicy::~ShfPolicy() {
  // Replies still in flight belong to nobody; give them a moment so the client shuts down cleanly.
  if (client_) client_->WaitAll(1000);
}

void ShfPolicy::EnsureScratch() {
  const size_t n = static_cast<size_t>(std::max({MaxThreads(), static_cast<int>(std::thread::hardware_concurrency()), 1}));
  while (scratch_.size() < n) scratch_.push_back(std::make_unique<ThreadScratch>());
}

ShfPolicy::ThreadScratch& ShfPolicy::Scratch() { return *scratch_[static_cast<size_t>(ThreadIndex()) % scratch_.size()]; }

void ShfPolicy::Reset(int slot, const BatchSimulator& sim) {
  Slot& st = *slots_[static_cast<size_t>(slot)];
  const EpisodeBatch& b = sim.batch();
  const SceneResources& scene = *b.scene[slot];
  const EpisodeSpec& episode = *b.episode[slot];
  FpeMapEpisodeInfo info;
  if (scene.mesh) info.scene_bounds = scene.mesh->bounds;
  info.initial_camera_world = b.position[slot] + Vec3f{0.f, sim.config().camera.height_m, 0.f};
  info.object_category = &scene.object_category;
  info.category_names = &scene.category_names;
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
  ResetEpisodeMap(config_.fpe.map, info, &st.map);
  st.scene = &scene;
  st.goal = episode.object_category;
  st.episode_key = HashString(episode.scene_id + "/" + episode.episode_id);
  st.submissions = 0;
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
  st.wait = LlmWait::kNone;
  ResetMapController(&st.controller);
  if (config_.fpe.controller == FpeController::kGtFollower) {
    GreedyFollowerConfig fc;
    fc.goal_radius_m = config_.fpe.follower_goal_radius_m;
    fc.dynamics = sim.config().dynamics;
    st.follower.emplace(*scene.navmesh, fc);
  } else {
    st.follower.reset();
  }
}

bool ShfPolicy::Frozen(int slot) const {
  const LlmWait w = slots_[static_cast<size_t>(slot)]->wait;
  return w == LlmWait::kQueued || w == LlmWait::kSent;
}

void ShfPolicy::SubmitPrompts(Slot& st) {
  auto request = [&](llm::VotePolarity polarity) {
    llm::ChatRequest r;
    r.messages = llm::ShfMessages(st.options, st.goal, polarity);
    r.n = config_.k;
    r.temperature = config_.temperature;
    r.tag = polarity == llm::VotePolarity::kPositive ? "shf_pos" : "shf_neg";
    // A temperature-1 API samples afresh at every plan; a per-(episode, plan) seed gives a seeded server
    // the same behaviour (repeated prompts get new samples) while replies stay reproducible.
    r.seed = CounterRng(config_.sample_seed, st.episode_key, st.submissions).NextU64() >> 11;
    return client_->Submit(std::move(r));
  };
  st.pos_id = request(llm::VotePolarity::kPositive);
  st.neg_id = request(llm::VotePolarity::kNegative);
  st.submissions += 1;
  st.wait = LlmWait::kSent;
}

void ShfPolicy::Pump() {
  // Submission in slot order keeps the request ids (and so the backoff jitter streams) reproducible.
  for (auto& sp : slots_) {
    if (sp->wait == LlmWait::kQueued) SubmitPrompts(*sp);
  }
  client_->Pump();
  const llm::ShfParseOptions parse{config_.tolerant_parse};
  for (auto& sp : slots_) {
    Slot& st = *sp;
    if (st.wait != LlmWait::kSent || !client_->IsDone(st.pos_id) || !client_->IsDone(st.neg_id)) continue;
    const std::optional<llm::ChatResponse> pos = client_->TakeResult(st.pos_id), neg = client_->TakeResult(st.neg_id);
    st.wait = LlmWait::kReady;
    st.stats.llm_wait_s += std::chrono::duration<double>(Clock::now() - st.wait_start).count();
    for (const auto* r : {&pos, &neg}) {
      if (!r->has_value()) continue;
      st.stats.api_calls += 1;
      st.stats.prompt_tokens += (*r)->usage.prompt_tokens;
      st.stats.completion_tokens += (*r)->usage.completion_tokens;
      st.stats.cost_usd += (*r)->cost_usd;
      st.stats.llm_retries += (*r)->retries;
    }
    st.llm_ok = pos.has_value() && neg.has_value() && pos->ok() && neg->ok();
    if (!st.llm_ok) {
      // The code would retry choose_clusters and then crash; we plan with the FPE map and count it.
      st.stats.llm_fallbacks += 1;
      continue;
    }
    const int m = static_cast<int>(st.options.size());
    auto votes = [&](const llm::ChatResponse& r) {
      std::vector<std::string> texts;
      for (const auto& c : r.choices) texts.push_back(c.content);
      return llm::CountShfVotes(texts, m, parse);
    };
    const std::vector<int> vp = votes(*pos), vn = votes(*neg);
    const double kk = config_.k;
    st.cluster_scores.assign(static_cast<size_t>(st.clusters), 0.f);
    for (int32_t c = 0; c < st.clusters; ++c) {
      const int32_t o = st.cluster_option[static_cast<size_t>(c)];
      const int h = o < 0 ? 0 : vp[static_cast<size_t>(o)] - vn[static_cast<size_t>(o)];
      // code: p = count / k (the denominator is the completions asked for); paper: alpha = (H + k) / 2k.
      st.cluster_scores[static_cast<size_t>(c)] =
          config_.rescale == ShfRescale::kPaperAlpha ? static_cast<float>((h + kk) / (2 * kk)) : static_cast<float>(h / kk);
    }
    if (config_.rescale == ShfRescale::kCodeMinMax) {
      const auto [lo, hi] = std::minmax_element(st.cluster_scores.begin(), st.cluster_scores.end());
      const float mn = *lo, range = *hi - *lo;
      for (float& s : st.cluster_scores) s = (s - mn) / (range + 1e-6f);
    }
  }
}

void ShfPolicy::MapSlot(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  Slot& st = *slots_[static_cast<size_t>(s)];
  const CameraIntrinsics ki = sim.intrinsics();
  FpeFrame frame;
  frame.depth_m = sim.depth(s);
  frame.instance_ids = sim.semantic(s);
  frame.intrinsics = {sim.config().camera.width, sim.config().camera.height, ki.f_px, ki.cx, ki.cy};
  frame.camera = CameraPose(st.map, sim.batch(), s, sim.config().camera.height_m);
  MapFrame(config_.fpe.map, frame, &st.map, &ts.map, &ts.profile);
}

namespace {

// The bookkeeping every plan shares (FPE's PlanOne after MakeFpePlan).
void ApplyPlan(const FpeConfig& config, ShfPolicy::Slot& st, const k::MapCameraPose& cam, MapControllerScratch* cs,
               FpeProfile* profile) {
  st.found_goal = st.plan.found_goal;
  st.stats.plans += 1;
  if (!st.plan.non_empty_action_map) st.stats.empty_avm_plans += 1;
  if (st.found_goal) st.stats.target_detected = true;
  st.plan_position = {static_cast<float>(cam.x_m), static_cast<float>(cam.y_m), static_cast<float>(cam.h_m)};
  st.path_begin = 0;
  st.waypoint = st.plan.waypoint;
  if (config.controller == FpeController::kMap) {
    FpeTimer t(profile, FpeKernel::kControllerGrid);
    MapControllerOnPlan(ControllerParams(config), st.map, &st.controller, cs);
  }
}

}  // namespace

void ShfPolicy::StartPlan(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  Slot& st = *slots_[static_cast<size_t>(s)];
  st.rotation_mode = false;
  st.rotation_count = 0;
  st.plan_camera = CameraPose(st.map, sim.batch(), s, sim.config().camera.height_m);
  const FpePlanParams& p = config_.fpe.plan;
  const bool found = st.map.GoalSeen();
  size_t n = 0;
  {
    FpeTimer t(&ts.profile, FpeKernel::kCollectNavigable);
    ts.plan.nav_cells.resize(st.map.fine.cell_count());
    k::CollectNavigableCells(st.map.NavView(), ts.plan.nav_cells, &n);
  }
  if (found || st.failed_mode || n == 0) {
    // Approach, failure and no-navigable plans use no LLM: they are FPE's.
    FpePlanRequest req;
    req.found_goal = found;
    req.failed_mode = st.failed_mode;
    req.camera_x_m = st.plan_camera.x_m;
    req.camera_y_m = st.plan_camera.y_m;
    MakeFpePlan(p, st.map, req, &ts.plan, &ts.profile, &st.plan);
    if (!(found && !st.failed_mode && st.plan.fell_back && n > 0)) {
      ApplyPlan(config_.fpe, st, st.plan_camera, &ts.controller, &ts.profile);
      return;
    }
    // An empty approach map: the code recomputes a normal plan, i.e. an 'LLM' plan (without action_only)
    // with the goal as the landmark, and forgets the goal. That is the plan's one fallback.
  }
  const bool approach_fallback = found && !st.failed_mode;
  {
    FpeTimer t(&ts.profile, FpeKernel::kFrontiers);
    Frontiers(p, st.map, &ts.plan, &st.frontier_points);
    st.labels.resize(st.frontier_points.size());
    st.clusters = 0;
    if (!st.frontier_points.empty()) {
      k::Dbscan2d(st.frontier_points, config_.cluster_eps_m, 1, &ts.dbscan, st.labels, &st.clusters);
    }
  }
  // Object sets: every remembered entity's class joins the set of the nearest cluster centre (3-D; the
  // frontiers sit at the mean navigable height).
  std::vector<double> cx(static_cast<size_t>(st.clusters), 0.0), cy(cx), cn(cx);
  for (size_t i = 0; i < st.frontier_points.size(); ++i) {
    const size_t c = static_cast<size_t>(st.labels[i]);
    cx[c] += st.frontier_points[i].x;
    cy[c] += st.frontier_points[i].y;
    cn[c] += 1;
  }
  double mean_h = 0;
  for (size_t i = 0; i < n; ++i) mean_h += st.map.nav_h[static_cast<size_t>(ts.plan.nav_cells[i])];
  mean_h /= static_cast<double>(n);
  std::vector<std::vector<std::string>> sets(static_cast<size_t>(st.clusters));
  bool any_entity = false;
  if (st.clusters > 0) {
    for (size_t id = 0; id < st.map.objects.size(); ++id) {
      const k::SeenObject& o = st.map.objects[id];
      if (!o.seen() || o.points <= 0 || !(st.map.object_flags[id] & k::kObjectEligible)) continue;
      if (id >= st.scene->object_category.size() || st.scene->object_category[id] < 0) continue;
      const double ox = o.sum_x / o.points, oy = o.sum_y / o.points, oh = o.sum_h / o.points;
      size_t best = 0;
      double best_d = 1e300;
      for (size_t c = 0; c < sets.size(); ++c) {
        const double dx = ox - cx[c] / cn[c], dy = oy - cy[c] / cn[c], dh = oh - mean_h;
        const double d = dx * dx + dy * dy + dh * dh;
        if (d < best_d) best_d = d, best = c;
      }
      sets[best].push_back(st.scene->category_names[static_cast<size_t>(st.scene->object_category[id])]);
      any_entity = true;
    }
  }
  st.llm_plan = any_entity && st.clusters > 0;  // else the code's 'LLM' -> 'Explore' fallback
  st.retry_used = approach_fallback;
  st.full_fusion = approach_fallback;
  st.landmark = approach_fallback;
  st.llm_ok = false;
  if (!st.llm_plan) {
    FinishPlan(s, sim, ts);
    return;
  }
  // Unique non-empty sets, each sorted, numbered in sorted order (the code's order is Python hash order).
  std::map<std::vector<std::string>, int32_t> index;
  for (auto& set : sets) {
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
    if (!set.empty()) index.emplace(set, 0);
  }
  st.options.clear();
  for (auto& [set, i] : index) {
    i = static_cast<int32_t>(st.options.size());
    st.options.push_back(set);
  }
  st.cluster_option.resize(sets.size());
  for (size_t c = 0; c < sets.size(); ++c) st.cluster_option[c] = sets[c].empty() ? -1 : index[sets[c]];
  st.wait = LlmWait::kQueued;
  st.wait_start = Clock::now();
}

void ShfPolicy::FinishPlan(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  (void)sim;
  Slot& st = *slots_[static_cast<size_t>(s)];
  st.wait = LlmWait::kNone;
  const FpePlanParams& p = config_.fpe.plan;
  const k::GridGeometry& fine = st.map.fine;
  FpePlanScratch* ps = &ts.plan;
  FpeProfile* profile = &ts.profile;
  FpePlanResult* r = &st.plan;
  size_t n = 0;
  ps->nav_cells.resize(fine.cell_count());
  k::CollectNavigableCells(st.map.NavView(), ps->nav_cells, &n);
  const k::Span<const int32_t> nav(ps->nav_cells.data(), n);

  // H and the obstacle mask (the same kernels and arguments as MakeFpePlan).
  auto trajectory_and_mask = [&] {
    {
      FpeTimer t(profile, FpeKernel::kTrajectoryMap);
      ps->seeds.resize(fine.cell_count());
      for (size_t i = 0; i < ps->seeds.size(); ++i) ps->seeds[i] = std::isnan(st.map.traj_h[i]) ? 0 : 1;
      ps->dist2.resize(fine.cell_count());
      ps->nearest.resize(fine.cell_count());
      k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(ps->seeds.data(), fine.width, fine.height), &ps->edt,
                                    k::GridView<float>(ps->dist2.data(), fine.width, fine.height),
                                    k::GridView<int32_t>(ps->nearest.data(), fine.width, fine.height));
      ps->d_traj.resize(n);
      k::GatherDistancesWithHeight(k::ConstGridView<float>(ps->dist2.data(), fine.width, fine.height),
                                   k::ConstGridView<int32_t>(ps->nearest.data(), fine.width, fine.height),
                                   st.map.TrajectoryView(), st.map.NavView(), fine.resolution_m, nav, ps->d_traj);
      ps->trajectory.resize(n);
      k::TrajectoryValueMap(ps->d_traj, p.normalization, ps->trajectory);
    }
    FpeTimer t(profile, FpeKernel::kObstacleMask);
    ps->blocked.resize(n);
    k::ObstacleMask(st.map.ObstacleView(), st.map.NavView(), fine.resolution_m, nav, p.obstacle, &ps->obstacle, ps->blocked);
  };

  k::ValueArgmax best;
  for (;;) {
    ps->action.assign(n, 0.f);
    if (st.llm_plan && st.llm_ok) {
      // 'LLM': each cluster's score within r_SHF of its frontier points (later clusters overwrite).
      FpeTimer t(profile, FpeKernel::kFrontierDistance);
      ts.cluster_cells.assign(fine.cell_count(), -1);
      for (size_t i = 0; i < st.frontier_points.size(); ++i) {
        const int32_t ix = fine.CellX(st.frontier_points[i].x), iy = fine.CellY(st.frontier_points[i].y);
        if (!fine.Contains(ix, iy)) continue;
        int32_t& c = ts.cluster_cells[static_cast<size_t>(iy) * fine.width + ix];
        c = std::max(c, st.labels[i]);
      }
      k::ClusterScoreActionMap(k::ConstGridView<int32_t>(ts.cluster_cells.data(), fine.width, fine.height),
                               fine.resolution_m, nav, st.cluster_scores, config_.r_shf_m, ps->action);
      if (config_.rescale == ShfRescale::kPaperAlpha) {
        for (float& a : ps->action) a = std::min(1.0f, a);
      }
    } else {
      // 'Explore' (no entities / no clusters, or the LLM failed): FPE's action map.
      FpeTimer t(profile, FpeKernel::kFrontierDistance);
      if (st.frontier_points.empty()) {
        ps->d_frontier.assign(n, k::kInfiniteDistance);
      } else {
        ps->seeds.assign(fine.cell_count(), 0);
        k::RasterizePoints(st.frontier_points, fine, 1e-6, 1, k::GridView<uint8_t>(ps->seeds.data(), fine.width, fine.height));
        PlanarDistances(fine, nav, ps, &ps->d_frontier);
      }
      k::ProximityValueMap(ps->d_frontier, p.r_fpe_m, p.normalization, ps->action);
    }
    const bool action_only = config_.action_only && !st.full_fusion;
    ps->values.resize(n);
    if (action_only) {
      k::FuseValueMaps({}, ps->action, {}, {}, {}, k::FusionParams::ActionOnly(), ps->values);
    } else {
      trajectory_and_mask();
      if (st.landmark) {
        FpeTimer t(profile, FpeKernel::kSemanticMap);
        ps->seeds.assign(st.map.target.begin(), st.map.target.end());
        PlanarDistances(fine, nav, ps, &ps->d_target);
        ps->semantic.resize(n);
        k::ProximityValueMap(ps->d_target, p.semantic_radius_m, p.normalization, ps->semantic);
      }
      FpeTimer t(profile, FpeKernel::kFusion);
      k::FuseValueMaps(st.landmark ? k::Span<const float>(ps->semantic) : k::Span<const float>(), ps->action,
                       ps->trajectory, {}, ps->blocked,
                       p.fusion == FpeFusion::kPaperSum ? k::FusionParams::PaperSum() : k::FusionParams::CodeMean3(),
                       ps->values);
    }
    best = k::ArgmaxFirst(ps->values);
    if (best.value == 0 && !st.retry_used) {
      // objnav_agent :281-287: recompute without action_only; an 'LLM' action asks the LLM again.
      st.retry_used = true;
      st.full_fusion = true;
      if (st.llm_plan) {
        st.wait = LlmWait::kQueued;
        st.wait_start = Clock::now();
        return;
      }
      continue;
    }
    break;
  }

  r->kind = FpePlanKind::kNormal;
  r->fell_back = st.retry_used;
  r->found_goal = false;
  r->non_empty_action_map = k::AnyNonZero(ps->action);
  r->frontier_points = st.frontier_points.size();
  r->navigable_cells = n;
  const int32_t cell = ps->nav_cells[static_cast<size_t>(best.index)];
  r->has_target = true;
  r->target = {fine.CenterX(cell % fine.width), fine.CenterY(cell / fine.width)};
  r->target_value = best.value;

  // Costmap, the seed's transposed pathfinding matrix and A* (as in MakeFpePlan).
  const k::GridGeometry pgrid =
      k::BoundingBoxGeometryOfCells(fine, k::NavigableBounds(st.map.NavView(), {}, false), p.grid_resolution_m);
  {
    FpeTimer t(profile, FpeKernel::kCostmap);
    ps->cost.resize(pgrid.cell_count());
    k::BuildCostmap(fine, nav, ps->values, pgrid, k::GridView<float>(ps->cost.data(), pgrid.width, pgrid.height));
    ps->weights.resize(pgrid.cell_count());
    k::CostmapToPathfindingWeights(k::GridView<float>(ps->cost.data(), pgrid.width, pgrid.height), true,
                                   k::GridView<int32_t>(ps->weights.data(), pgrid.height, pgrid.width));
  }
  const k::ConstGridView<int32_t> weights(ps->weights.data(), pgrid.height, pgrid.width);
  const k::MapCameraPose& cam = st.plan_camera;
  const k::Cell start = k::SeedLayoutNode(pgrid.ClampedCellX(cam.x_m), pgrid.ClampedCellY(cam.y_m));
  const k::Cell goal = k::SeedLayoutNode(pgrid.ClampedCellX(r->target.x), pgrid.ClampedCellY(r->target.y));
  size_t len = 0;
  {
    FpeTimer t(profile, FpeKernel::kAStar);
    ps->path_nodes.resize(pgrid.cell_count());
    k::AStarStats stats;
    k::AStarPathfinding(weights, start, goal, p.astar, &ps->astar, ps->path_nodes, &len, &stats);
    r->astar_expansions = stats.expansions;
  }
  r->path.resize(len);
  for (size_t i = 0; i < len; ++i) {
    const k::Cell c = k::MapCellOfSeedNode(ps->path_nodes[i]);
    r->path[i] = {pgrid.CornerX(c.x), pgrid.CornerY(c.y)};
  }
  const int32_t w0 = k::InitialWaypointIndex(len);
  r->waypoint = w0 < 0 ? r->target : r->path[static_cast<size_t>(w0)];
  r->plan_grid = pgrid;
  r->plan_weights.resize(pgrid.cell_count());
  for (int32_t iy = 0; iy < pgrid.height; ++iy) {
    for (int32_t ix = 0; ix < pgrid.width; ++ix) r->plan_weights[static_cast<size_t>(iy) * pgrid.width + ix] = weights(iy, ix);
  }
  ApplyPlan(config_.fpe, st, cam, &ts.controller, profile);
}

void ShfPolicy::Act(const BatchSimulator& sim, Action* actions) {
  EnsureScratch();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      if (!sim.Running(s)) continue;
      ThreadScratch& ts = Scratch();
      Slot& st = *slots_[i];
      actions[i] = Action::kStop;  // ignored while frozen
      if (st.needs_initial_map) {
        st.needs_initial_map = false;
        MapSlot(s, sim, ts);
        if (st.rotation_count == config_.fpe.scan_turns) StartPlan(s, sim, ts);
      }
      if (st.wait == LlmWait::kReady) FinishPlan(s, sim, ts);
      if (Frozen(s)) continue;
      actions[i] = Decide(s, sim, ts);
    }
  }, 1);
}

void ShfPolicy::Map(const BatchSimulator& sim) {
  EnsureScratch();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      // A frozen slot did not move: its frame was mapped already.
      if (!NeedsFrame(sim, s) || slots_[i]->wait != LlmWait::kNone) continue;
      MapSlot(s, sim, Scratch());
    }
  }, 1);
}

void ShfPolicy::Plan(const BatchSimulator& sim) {
  EnsureScratch();
  ParallelFor(static_cast<size_t>(sim.num_slots()), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const int s = static_cast<int>(i);
      Slot& st = *slots_[i];
      if (!NeedsFrame(sim, s) || st.wait != LlmWait::kNone || st.rotation_count != config_.fpe.scan_turns) continue;
      StartPlan(s, sim, Scratch());
    }
  }, 1);
}

Action ShfPolicy::Decide(int s, const BatchSimulator& sim, ThreadScratch& ts) {
  // FPE's act() after the plan (FpePolicy::Decide): scan turns, waypoint advance, controller, replans.
  Slot& st = *slots_[static_cast<size_t>(s)];
  if (st.rotation_mode) {
    st.rotation_count += 1;
    return Action::kTurnRight;
  }
  const EpisodeBatch& b = sim.batch();
  const k::MapCameraPose cam = CameraPose(st.map, b, s, sim.config().camera.height_m);
  k::WaypointAdvanceParams wp;
  wp.advance_radius_m = config_.fpe.waypoint_advance_m;
  k::AdvanceWaypoint(st.plan.path, &st.path_begin, cam.x_m, cam.y_m, wp, &st.waypoint);
  Action action = Action::kStop;
  bool error = false;
  if (config_.fpe.controller == FpeController::kGtFollower) {
    FpeTimer t(&ts.profile, FpeKernel::kFollower);
    const Vec3f goal{static_cast<float>(st.waypoint.x + st.map.origin_world.x), b.position[s].y,
                     static_cast<float>(st.waypoint.y + st.map.origin_world.z)};
    const FollowerDecision d = st.follower->NextAction(b.Pose(s), goal);
    error = d.status != FollowerStatus::kOk;
    action = d.action;
  } else {
    FpeTimer t(&ts.profile, FpeKernel::kMapController);
    const MapControllerParams params = ControllerParams(config_.fpe);
    if (b.last_action[s] == static_cast<int32_t>(Action::kMoveForward) && b.collided[s]) {
      MapControllerOnCollision(params, cam, config_.fpe.map.bands, &st.controller, &st.map);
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
  if ((action == Action::kStop || moved > config_.fpe.replan_distance_m) && (!st.found_goal || st.failed_mode)) {
    st.failed_mode = false;
    st.rotation_mode = true;
    return Action::kTurnRight;
  }
  return action;
}

PolicyEpisodeStats ShfPolicy::Stats(int slot) const { return slots_[static_cast<size_t>(slot)]->stats; }

std::string ShfPolicy::ProfileJson() const {
  FpeProfile total;
  for (const auto& s : scratch_) total.Merge(s->profile);
  const llm::LlmClientStats c = client_->Stats();
  std::string j = FpeProfileJson(total);
  j.pop_back();
  return j + ", \"llm\": {\"submitted\": " + std::to_string(c.submitted) + ", \"http_requests\": " +
         std::to_string(c.http_requests) + ", \"retries\": " + std::to_string(c.retries) + ", \"failed\": " +
         std::to_string(c.failed) + "}}";
}

}  // namespace bn
