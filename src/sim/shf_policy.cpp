#include "src/sim/shf_policy.h"

#include <algorithm>
#include <map>
#include <optional>

#include "kernels/dbscan.h"
#include "kernels/map_layers.h"
#include "src/llm/prompts.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/kernel_check.h"

namespace bn {

namespace k = bn::kernels;

Status ValidateShfConfig(const ShfConfig& c) {
  BN_RETURN_IF_ERROR(ValidateFpeConfig(c.fpe));
  BN_RETURN_IF_ERROR(ShfConfigKeys().Validate(c));
  return llm::ValidateLlmClientConfig(c.llm);
}

struct ShfSlot {
  FpeAgentSlot agent;        // map, state machine, controller, last plan, counters
  PerceivedObjects objects;  // the slot's objects as perceived (detector labels or GT ids)
  std::string goal;          // the raw episode category, as the code puts it into the prompt
  LlmSeedStream seeds;       // one seed per request pair (both polarities share it)

  // The normal plan in progress (kept while the slot waits; the map does not change meanwhile).
  std::vector<k::Point2d> frontier_points;
  std::vector<int32_t> labels;  // DBSCAN cluster per frontier point
  int32_t clusters = 0;
  std::vector<std::vector<std::string>> options;  // the prompt's unique non-empty object sets
  std::vector<int32_t> cluster_option;            // per cluster: index into options, -1 for an empty set
  bool llm_plan = false;                          // the action is 'LLM' (entities and clusters exist)
  bool llm_ok = false;                            // scores came back; false: the FPE map stands in
  bool retry_used = false;                        // max V == 0 already recomputed once
  bool full_fusion = false;                       // LFG's fallback: the full (S + A + H) / 3 stack
  bool landmark = false;                          // after an empty approach map: S (1.5 m) joins the fusion
  std::vector<float> cluster_scores;
};

struct ShfScratch {
  FpeAgentScratch agent;
  k::DbscanScratch dbscan;
  std::vector<int32_t> cluster_cells;
};

ShfPolicy::ShfPolicy(int num_slots, const ShfConfig& config, std::unique_ptr<llm::LlmClient> client)
    : MapPolicy(num_slots, config.fpe, std::move(client)), config_(config) {}

ShfPolicy::~ShfPolicy() = default;

void ShfPolicy::ResetSlot(int s, const BatchSimulator& sim, ShfSlot& st) {
  const EpisodeSpec& episode = *sim.batch().episode[s];
  st.objects = sim.perceived_objects(s);
  st.goal = episode.object_category;
  st.seeds.Reset(episode);
}

std::vector<llm::ChatRequest> ShfPolicy::Requests(int, ShfSlot& st) {
  const uint64_t seed = st.seeds.Next(config_.sample_seed);
  std::vector<llm::ChatRequest> requests;
  for (const llm::VotePolarity polarity : {llm::VotePolarity::kPositive, llm::VotePolarity::kNegative}) {
    llm::ChatRequest r;
    r.messages = llm::ShfMessages(st.options, st.goal, polarity);
    r.n = config_.k;
    r.temperature = config_.temperature;
    r.tag = polarity == llm::VotePolarity::kPositive ? "shf_pos" : "shf_neg";
    r.seed = seed;
    requests.push_back(std::move(r));
  }
  return requests;
}

LlmWait ShfPolicy::OnReplies(int, ShfSlot& st, const std::vector<std::optional<llm::ChatResponse>>& replies) {
  const std::optional<llm::ChatResponse>& pos = replies[0];
  const std::optional<llm::ChatResponse>& neg = replies[1];
  for (const auto* r : {&pos, &neg}) {
    if (r->has_value()) CountLlmReply(**r, &st.agent.stats);
  }
  st.llm_ok = pos.has_value() && neg.has_value() && pos->ok() && neg->ok();
  if (!st.llm_ok) {
    // The code would retry choose_clusters and then crash; we plan with the FPE map and count it.
    st.agent.stats.llm_fallbacks += 1;
    return LlmWait::kReady;
  }
  const llm::ShfParseOptions parse{config_.tolerant_parse};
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
    st.cluster_scores[static_cast<size_t>(c)] = config_.rescale == ShfRescale::kPaperAlpha
                                                    ? static_cast<float>((h + kk) / (2 * kk))
                                                    : static_cast<float>(h / kk);
  }
  if (config_.rescale == ShfRescale::kCodeMinMax) {
    const auto [lo, hi] = std::minmax_element(st.cluster_scores.begin(), st.cluster_scores.end());
    const float mn = *lo, range = *hi - *lo;
    for (float& v : st.cluster_scores) v = (v - mn) / (range + 1e-6f);
  }
  return LlmWait::kReady;
}

void ShfPolicy::StartPlan(int s, const BatchSimulator&, ShfSlot& st, ShfScratch& ts) {
  FpeAgentSlot& agent = st.agent;
  FpeAgentScratch& as = ts.agent;
  const FpePlanParams& p = config_.fpe.plan;
  const FpeEpisodeMap& map = agent.map;
  const bool found = map.GoalSeen();
  const size_t n = CollectNavigable(map, &as.plan, &as.profile).size();
  if (found || agent.failed_mode || n == 0) {
    // Approach, failure and no-navigable plans use no LLM: they are FPE's.
    FpePlanRequest req;
    req.found_goal = found;
    req.failed_mode = agent.failed_mode;
    req.camera_x_m = agent.plan_camera.x_m;
    req.camera_y_m = agent.plan_camera.y_m;
    MakeFpePlan(p, map, req, &as.plan, &as.profile, &agent.plan);
    if (!(found && !agent.failed_mode && agent.plan.fell_back && n > 0)) {
      ApplyFpePlan(config_.fpe, MadePlanValues(as.plan, agent.plan), &agent, &as);
      return;
    }
    // An empty approach map: the code recomputes a normal plan, i.e. an 'LLM' plan (without action_only)
    // with the goal as the landmark, and forgets the goal. That is the plan's one fallback.
  }
  const bool approach_fallback = found && !agent.failed_mode;
  {
    FpePlanMaps maps(p, map, k::Span<const int32_t>(as.plan.nav_cells.data(), n), &as.plan, &as.profile);
    maps.Frontiers();
    st.frontier_points = as.plan.frontier_points;
    FpeTimer t(&as.profile, FpeKernel::kFrontierClusters);
    st.labels.resize(st.frontier_points.size());
    st.clusters = 0;
    if (!st.frontier_points.empty()) {
      BN_KERNEL_CHECK(k::Dbscan2d(st.frontier_points, config_.cluster_eps_m, 1, &ts.dbscan, st.labels, &st.clusters));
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
  for (size_t i = 0; i < n; ++i) mean_h += map.nav_h[static_cast<size_t>(as.plan.nav_cells[i])];
  mean_h /= static_cast<double>(n);
  std::vector<std::vector<std::string>> sets(static_cast<size_t>(st.clusters));
  bool any_entity = false;
  if (st.clusters > 0) {
    for (size_t id = 0; id < map.objects.size(); ++id) {
      const k::SeenObject& o = map.objects[id];
      if (!o.seen() || o.points <= 0 || !(map.object_flags[id] & k::kObjectEligible)) continue;
      const std::vector<int32_t>& category = *st.objects.category;
      if (id >= category.size() || category[id] < 0) continue;
      const double ox = o.sum_x / o.points, oy = o.sum_y / o.points, oh = o.sum_h / o.points;
      size_t best = 0;
      double best_d = 1e300;
      for (size_t c = 0; c < sets.size(); ++c) {
        const double dx = ox - cx[c] / cn[c], dy = oy - cy[c] / cn[c], dh = oh - mean_h;
        const double d = dx * dx + dy * dy + dh * dh;
        if (d < best_d) best_d = d, best = c;
      }
      sets[best].push_back((*st.objects.names)[static_cast<size_t>(category[id])]);
      any_entity = true;
    }
  }
  st.llm_plan = any_entity && st.clusters > 0;  // else the code's 'LLM' -> 'Explore' fallback
  st.retry_used = approach_fallback;
  st.full_fusion = approach_fallback;
  st.landmark = approach_fallback;
  st.llm_ok = false;
  if (!st.llm_plan) {
    FinishPlan(s, st, ts);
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
  AwaitReplies(s);
}

void ShfPolicy::FinishPlan(int s, ShfSlot& st, ShfScratch& ts) {
  FpeAgentSlot& agent = st.agent;
  const FpePlanParams& p = config_.fpe.plan;
  const FpeEpisodeMap& map = agent.map;
  const k::GridGeometry& fine = map.fine;
  FpePlanScratch* ps = &ts.agent.plan;
  FpeProfile* profile = &ts.agent.profile;
  FpePlanResult* r = &agent.plan;
  const k::Span<const int32_t> nav = CollectNavigable(map, ps, profile);
  const size_t n = nav.size();

  k::ValueArgmax best;
  for (;;) {
    // Every pass builds its maps afresh (a retry follows a new LLM reply or a switch to the full stack).
    FpePlanMaps maps(p, map, nav, ps, profile);
    maps.UseFrontiers(st.frontier_points);
    if (st.llm_plan && st.llm_ok) {
      // 'LLM': each cluster's score within r_SHF of its frontier points (later clusters overwrite).
      FpeTimer t(profile, FpeKernel::kFrontierDistance);
      ps->action.assign(n, 0.f);
      ts.cluster_cells.assign(fine.cell_count(), -1);
      for (size_t i = 0; i < st.frontier_points.size(); ++i) {
        const int32_t ix = fine.CellX(st.frontier_points[i].x), iy = fine.CellY(st.frontier_points[i].y);
        if (!fine.Contains(ix, iy)) continue;
        int32_t& c = ts.cluster_cells[static_cast<size_t>(iy) * fine.width + ix];
        c = std::max(c, st.labels[i]);
      }
      BN_KERNEL_CHECK(
          k::ClusterScoreActionMap(k::ConstGridView<int32_t>(ts.cluster_cells.data(), fine.width, fine.height),
                                   fine.resolution_m, nav, st.cluster_scores, config_.r_shf_m, ps->action));
      if (config_.rescale == ShfRescale::kPaperAlpha) {
        for (float& a : ps->action) a = std::min(1.0f, a);
      }
    } else {
      // 'Explore' (no entities / no clusters, or the LLM failed): FPE's action map.
      maps.ExploreAction();
    }
    const bool action_only = config_.action_only && !st.full_fusion;
    ps->values.resize(n);
    if (action_only) {
      BN_KERNEL_CHECK(k::FuseValueMaps({}, ps->action, {}, {}, {}, k::FusionParams::ActionOnly(), ps->values));
    } else {
      if (p.maps.trajectory) maps.Trajectory();
      if (p.maps.obstacle_mask) maps.Blocked();
      const bool with_s = st.landmark && p.maps.semantic;
      if (with_s) maps.Semantic(p.semantic_radius_m);
      FpeTimer t(profile, FpeKernel::kFusion);
      FuseNormalPlan(p, with_s ? k::Span<const float>(ps->semantic) : k::Span<const float>(), ps->action,
                     ps->trajectory, {}, ps->blocked, false, ps->values);
    }
    best = k::ArgmaxFirst(ps->values);
    if (best.value == 0 && !st.retry_used) {
      // objnav_agent :281-287: recompute without action_only; an 'LLM' action asks the LLM again.
      st.retry_used = true;
      st.full_fusion = true;
      if (st.llm_plan) {
        AwaitReplies(s);
        return;
      }
      continue;
    }
    break;
  }

  r->kind = FpePlanKind::kNormal;
  r->fell_back = st.retry_used;
  r->found_goal = false;
  r->false_goal = false;
  // An action map switched off (policy.value_maps.action) gives the plan no preference: empty. LFG's
  // action-only plan has nothing but A.
  r->non_empty_action_map = (p.maps.action || (config_.action_only && !st.full_fusion)) && k::AnyNonZero(ps->action);
  r->frontier_points = st.frontier_points.size();
  r->navigable_cells = n;
  FinishFpePlanPath(p, map, nav, ps->values, best, agent.plan_camera.x_m, agent.plan_camera.y_m, ps, profile, r);
  PlanValuesView views;
  views.nav_cells = nav;
  views.values = ps->values;
  views.action = ps->action;
  views.frontier_points = st.frontier_points;
  ApplyFpePlan(config_.fpe, views, &agent, &ts.agent);
}

}  // namespace bn
