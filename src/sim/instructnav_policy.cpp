#include "src/sim/instructnav_policy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "kernels/map_layers.h"
#include "kernels/value_maps.h"
#include "kernels/view_maps.h"
#include "src/core/cpu_clock.h"
#include "src/core/rng.h"
#include "src/llm/prompts.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/instructnav_memory.h"
#include "src/sim/instructnav_panorama.h"
#include "src/sim/kernel_check.h"
#include "src/sim/shf_policy.h"

namespace bn {

namespace k = bn::kernels;
using Clock = std::chrono::steady_clock;

Status ValidateInstructNavConfig(const InstructNavConfig& c) {
  BN_RETURN_IF_ERROR(ValidateFpeConfig(c.fpe));
  BN_RETURN_IF_ERROR(InstructNavConfigKeys().Validate(c));
  if (c.intuition && c.fpe.scan_turns != kPanoramaViews) {
    // The panorama's "Direction i" means view i of a 12 x 30 deg scan.
    return InvalidArgument("policy.intuition needs policy.scan_turns = 12 (got " + std::to_string(c.fpe.scan_turns) +
                           ")");
  }
  if (!(c.view_action_radius_m > 0) || !(c.intuition_radius_m > 0) || !(c.door_radius_m > 0)) {
    return InvalidArgument("InstructNav map radii must be positive");
  }
  if (!(c.view_min_depth_m < c.view_max_depth_m)) return InvalidArgument("InstructNav view depth band is empty");
  return llm::ValidateLlmClientConfig(c.llm);
}

namespace {

// The question a waiting plan asks.
enum class Question { kDcon, kIntuition };

// The action strings get_action_affordance knows (exact equality, after the parser's space handling).
enum class ActionMap { kNone, kExplore, kForward, kLeft, kRight, kAround, kDoor };

ActionMap ActionMapOf(const std::string& raw, bool strip_spaces) {
  std::string a = raw;
  // Without the code's space stripping, the prompt's own spellings ('Move Forward') name the maps.
  if (!strip_spaces) std::replace(a.begin(), a.end(), ' ', '_');
  if (a == "Explore") return ActionMap::kExplore;
  if (a == "Move_Forward") return ActionMap::kForward;
  if (a == "Turn_Left") return ActionMap::kLeft;
  if (a == "Turn_Right") return ActionMap::kRight;
  if (a == "Turn_Around") return ActionMap::kAround;
  if (a == "Enter" || a == "Exit") return ActionMap::kDoor;
  return ActionMap::kNone;  // 'Approach', 'MoveForward', None, ...: all zeros
}

// Seconds per InstructNav-only stage, per thread (merged for ProfileJson).
enum class InavKernel : int { kObserve = 0, kPanorama, kViewAction, kIntuitionMap, kLandmarkSeeds, kCount };
const char* InavKernelName(InavKernel k) {
  switch (k) {
    case InavKernel::kObserve: return "observe_frame";
    case InavKernel::kPanorama: return "panorama_jpeg";
    case InavKernel::kViewAction: return "view_action_map";
    case InavKernel::kIntuitionMap: return "intuition_map";
    case InavKernel::kLandmarkSeeds: return "landmark_seeds";
    case InavKernel::kCount: break;
  }
  return "?";
}

struct InavProfile {
  std::array<double, static_cast<size_t>(InavKernel::kCount)> seconds{};      // wall
  std::array<double, static_cast<size_t>(InavKernel::kCount)> cpu_seconds{};  // the worker thread's CPU time
  std::array<int64_t, static_cast<size_t>(InavKernel::kCount)> calls{};
};

class InavTimer {
 public:
  InavTimer(InavProfile* p, InavKernel k) : p_(p), k_(k), start_(Clock::now()), cpu_start_(ThreadCpuSeconds()) {}
  ~InavTimer() {
    p_->seconds[static_cast<size_t>(k_)] += std::chrono::duration<double>(Clock::now() - start_).count();
    p_->cpu_seconds[static_cast<size_t>(k_)] += ThreadCpuSeconds() - cpu_start_;
    p_->calls[static_cast<size_t>(k_)] += 1;
  }
  InavTimer(const InavTimer&) = delete;
  InavTimer& operator=(const InavTimer&) = delete;

 private:
  InavProfile* p_;
  InavKernel k_;
  Clock::time_point start_;
  double cpu_start_;
};

}  // namespace

struct InstructNavSlot {
  FpeAgentSlot agent;  // map, state machine, controller, last plan, counters
  InstructNavMemory memory;
  PerceivedObjects objects;        // the slot's objects as perceived (detector labels or GT ids)
  std::string instruct_goal;       // "Find the <X>." (translate_objnav)
  std::string trajectory_summary;  // "A1-L1-A2-L2..."
  LlmSeedStream seeds;             // one seed per request (each attempt gets its own)
  uint64_t plans_started = 0;      // keys the intuition fallback's draw

  // The plan in progress (the map does not change while the slot waits).
  Question question = Question::kDcon;
  k::PinholeIntrinsics intrinsics;    // the camera the Move/Turn maps project into
  std::vector<std::string> observed;  // the prompt's 'observed object' list
  std::string panorama_url;           // "" without the intuition call
  llm::DconAnswer answer;
  InstructNavPlanInfo info;  // the plan in progress, then the last finished one
};

struct InstructNavScratch {
  FpeAgentScratch agent;
  InstructNavMemoryScratch memory;
  k::ViewMapScratch view;
  k::PointTree cloud;
  std::vector<k::Point3f> nav_points;
  std::vector<float> d_cloud, intuition;
  std::vector<uint8_t> seeds;
  InavProfile profile;
};

namespace {

// The memory takes every accepted instance's cells from MapFrame's seen-object pass (no second pass over the
// frame); the map itself does not change.
InstructNavConfig WithCollectedCells(InstructNavConfig c) {
  c.fpe.map.collect_object_cells = true;
  return c;
}

}  // namespace

InstructNavPolicy::InstructNavPolicy(int num_slots, const InstructNavConfig& config,
                                     std::unique_ptr<llm::LlmClient> client)
    : MapPolicy(num_slots, WithCollectedCells(config).fpe, std::move(client)), config_(WithCollectedCells(config)) {}

InstructNavPolicy::~InstructNavPolicy() = default;

void InstructNavPolicy::ResetSlot(int s, const BatchSimulator& sim, InstructNavSlot& st) {
  ResetInstructNavMemory(st.agent.map, &st.memory);
  const EpisodeSpec& episode = *sim.batch().episode[s];
  st.objects = sim.perceived_objects(s);
  st.instruct_goal = llm::InstructNavGoal(episode.object_category);
  st.trajectory_summary.clear();
  st.seeds.Reset(episode);
  st.plans_started = 0;
  st.info = InstructNavPlanInfo{};
}

const InstructNavPlanInfo& InstructNavPolicy::LastPlanInfo(int s) const { return slot(s).info; }

const FpePlanResult& InstructNavPolicy::LastPlan(int s) const { return slot(s).agent.plan; }

// ------------------------------------------------------------------------------------------- LLM exchange

std::vector<llm::ChatRequest> InstructNavPolicy::Requests(int, InstructNavSlot& st) {
  llm::ChatRequest r;
  if (st.question == Question::kDcon) {
    r.messages = llm::DconMessages(st.instruct_goal, st.trajectory_summary, st.observed);
    r.tag = "dcon";
  } else {
    r.messages = llm::IntuitionMessages(st.instruct_goal, st.trajectory_summary, st.panorama_url);
    if (!config_.image_detail.empty()) {
      for (auto& part : r.messages.back().parts) {
        if (part.kind == llm::ContentPart::Kind::kImageUrl) part.image_detail = config_.image_detail;
      }
    }
    r.tag = "intuition";
  }
  r.n = 1;
  r.temperature = config_.temperature;
  r.max_tokens = config_.max_tokens;
  // Every attempt is a new paid call with its own seed: a seeded server then answers a re-ask afresh.
  r.seed = st.seeds.Next(config_.sample_seed);
  std::vector<llm::ChatRequest> requests;
  requests.push_back(std::move(r));
  return requests;
}

LlmWait InstructNavPolicy::OnReplies(int, InstructNavSlot& st,
                                     const std::vector<std::optional<llm::ChatResponse>>& replies) {
  const std::optional<llm::ChatResponse>& reply = replies.front();
  PolicyEpisodeStats& stats = st.agent.stats;
  if (reply) CountLlmReply(*reply, &stats);
  // A failed request counts as a failed attempt, as the code's bare except around gpt_response does.
  const bool have_text = reply && reply->ok() && !reply->choices.empty();

  if (st.question == Question::kDcon) {
    st.info.dcon_requests += 1;
    std::optional<llm::DconAnswer> answer;
    if (have_text) {
      llm::DconParseOptions o;
      o.strip_spaces = config_.strip_spaces;
      o.tolerant = config_.tolerant_parse;
      Result<llm::DconAnswer> a = llm::ParseDconAnswer(reply->choices.front().content, o);
      if (a.ok()) answer = *a;
    }
    if (!answer && st.info.dcon_requests < config_.max_parse_attempts) return LlmWait::kQueued;
    if (!answer) {
      // SCR objnav_agent :239-240: {'Action': None, 'Landmark': None, 'Flag': False}.
      answer = llm::DconAnswer{"", "None", "None", false};
      st.info.dcon_fallback = true;
      stats.llm_fallbacks += 1;
    }
    st.answer = *answer;
    st.trajectory_summary = llm::AppendTrajectorySummary(st.trajectory_summary, st.answer);
    st.info.action = st.answer.action;
    st.info.landmark = st.answer.landmark;
    st.info.flag = st.answer.flag;
    st.info.trajectory_summary = st.trajectory_summary;
    if (config_.intuition && !st.panorama_url.empty()) {
      // query_gpt4v comes after query_chainon: its sub-instruction is the Action-Landmark just appended.
      st.question = Question::kIntuition;
      return LlmWait::kQueued;
    }
    return LlmWait::kReady;
  }

  st.info.intuition_requests += 1;
  int view = -1;
  if (have_text) {
    llm::IntuitionParseOptions o;
    o.tolerant = config_.tolerant_parse;
    Result<int> d = llm::ParseIntuitionAnswer(reply->choices.front().content, o);
    // temporary_pcd[d]: Python indexing, so -12..-1 count from the end. Any other number would raise
    // IndexError in the code (a crash); here it is an answer that did not parse.
    if (d.ok() && *d >= -kPanoramaViews && *d < kPanoramaViews) view = *d < 0 ? *d + kPanoramaViews : *d;
  }
  if (view < 0 && st.info.intuition_requests < config_.max_parse_attempts) return LlmWait::kQueued;
  if (view < 0) {
    // np.random.randint(0, 12), here from a stream keyed by the run, the episode and the plan.
    CounterRng rng(config_.sample_seed ^ HashString("instructnav/intuition-fallback"), st.seeds.episode_key,
                   st.plans_started);
    view = static_cast<int>(rng.UniformInt(kPanoramaViews));
    st.info.intuition_fallback = true;
    stats.llm_fallbacks += 1;
  }
  st.info.view = view;
  return LlmWait::kReady;
}

// ------------------------------------------------------------------------------------------------- stages

bool InstructNavPolicy::WantsRgb(int s) const {
  // MapSlot stores the coming frame as scan view rotation_count (the same test as there).
  const FpeAgentSlot& agent = slot(s).agent;
  return config_.intuition && agent.rotation_mode && agent.rotation_count < config_.fpe.scan_turns &&
         PanoramaLayout::Tiled(agent.rotation_count);
}

void InstructNavPolicy::MapSlot(int s, const BatchSimulator& sim, InstructNavSlot& st, InstructNavScratch& ts) {
  MapAgentFrame(config_.fpe, sim, s, &st.agent, &ts.agent);
  // The frame MapAgentFrame just mapped (the same fields it builds).
  const CameraIntrinsics ki = sim.intrinsics();
  FpeFrame frame;
  frame.depth_m = sim.depth(s);
  frame.instance_ids = sim.perceived_ids(s);
  frame.intrinsics = {sim.config().camera.width, sim.config().camera.height, ki.f_px, ki.cx, ki.cy};
  frame.camera = AgentCameraPose(st.agent, sim, s);
  // The next Act turns right at scan step rotation_count, storing this frame as that view first.
  int view = -1;
  if (st.agent.rotation_mode && st.agent.rotation_count < config_.fpe.scan_turns &&
      st.agent.rotation_count < kPanoramaViews) {
    view = st.agent.rotation_count;
    if (view == 0) ClearScanViews(&st.memory);
  }
  const uint8_t* rgb = (view >= 0 && config_.intuition && PanoramaLayout::Tiled(view)) ? sim.rgb(s) : nullptr;
  InavTimer t(&ts.profile, InavKernel::kObserve);
  ObserveFrame(config_.fpe.map, frame, st.agent.map, rgb, view, &ts.memory, &st.memory, &ts.agent.map);
}

void InstructNavPolicy::StartPlan(int s, const BatchSimulator& sim, InstructNavSlot& st, InstructNavScratch& ts) {
  FpeAgentSlot& agent = st.agent;
  const CameraIntrinsics ki = sim.intrinsics();
  st.intrinsics = {sim.config().camera.width, sim.config().camera.height, ki.f_px, ki.cx, ki.cy};
  st.plans_started += 1;
  st.info = InstructNavPlanInfo{};
  if (CollectNavigable(agent.map, &ts.agent.plan, &ts.agent.profile).size() == 0) {
    // Nothing navigable yet: the code would fail on an empty argmax before using any answer; FPE's
    // no-navigable plan (no target, no LLM call).
    FpePlanRequest req;
    req.failed_mode = agent.failed_mode;
    req.camera_x_m = agent.plan_camera.x_m;
    req.camera_y_m = agent.plan_camera.y_m;
    MakeFpePlan(config_.fpe.plan, agent.map, req, &ts.agent.plan, &ts.agent.profile, &agent.plan);
    ApplyFpePlan(config_.fpe, MadePlanValues(ts.agent.plan, agent.plan), &agent, &ts.agent);
    return;
  }
  st.observed = ObservedObjectNames(st.memory, *st.objects.category, *st.objects.names);
  st.panorama_url.clear();
  if (config_.intuition) {
    InavTimer t(&ts.profile, InavKernel::kPanorama);
    std::array<const uint8_t*, kPanoramaViews> views{};
    for (int i = 0; i < kPanoramaViews; ++i) {
      const auto& rgb = st.memory.view_rgb[static_cast<size_t>(i)];
      if (st.memory.view_captured[static_cast<size_t>(i)] && !rgb.empty()) views[static_cast<size_t>(i)] = rgb.data();
    }
    // Encoded here, in the parallel plan stage, so Pump only sends it.
    Result<std::string> url = PanoramaDataUrl(PanoramaLayout{sim.config().camera.width, sim.config().camera.height},
                                              views, config_.jpeg_quality);
    if (url.ok()) st.panorama_url = std::move(*url);
  }
  st.question = Question::kDcon;
  AwaitReplies(s);
}

void InstructNavPolicy::FinishPlan(int, InstructNavSlot& st, InstructNavScratch& ts) {
  FpeAgentSlot& agent = st.agent;
  const FpePlanParams& p = config_.fpe.plan;
  const FpeEpisodeMap& map = agent.map;
  FpePlanScratch* ps = &ts.agent.plan;
  FpeProfile* profile = &ts.agent.profile;
  FpePlanResult* r = &agent.plan;
  const k::Span<const int32_t> nav = CollectNavigable(map, ps, profile);
  const size_t n = nav.size();
  FpePlanMaps maps(p, map, nav, ps, profile);

  bool have_points = false;
  auto nav_points = [&]() -> k::Span<const k::Point3f> {
    if (!have_points) {
      have_points = true;
      ts.nav_points.resize(n);
      BN_KERNEL_CHECK(k::NavigablePoints3d(map.fine, map.NavView(), nav, ts.nav_points));
    }
    return ts.nav_points;
  };
  auto class_seeds = [&](const std::vector<std::string>& classes) {
    InavTimer t(&ts.profile, InavKernel::kLandmarkSeeds);
    EntityClassSeeds(st.memory, map, *st.objects.category, *st.objects.names, classes, &ts.seeds,
                     st.objects.true_labels);
  };
  const std::vector<std::string> landmark = {st.answer.landmark};

  // get_objnav_affordance_map(Action, Landmark, gpt4v_pcd, complete_flag, failure_mode) into ps->values;
  // returns the recorded action_map.any() (§8: False for the approach branch).
  auto affordance = [&](bool complete_flag, FpePlanKind* kind) -> bool {
    ps->values.resize(n);
    if (agent.failed_mode) {
      *kind = FpePlanKind::kFailure;
      maps.ExploreAction();
      maps.Blocked();
      BN_KERNEL_CHECK(
          k::FuseValueMaps({}, ps->action, {}, {}, ps->blocked, k::FusionParams::FailureMode(), ps->values));
      return k::AnyNonZero(ps->action);
    }
    if (complete_flag) {
      *kind = FpePlanKind::kApproach;
      class_seeds(landmark);
      maps.SemanticOf(ts.seeds, p.approach_radius_m);
      std::copy(ps->semantic.begin(), ps->semantic.end(), ps->values.begin());
      return false;
    }
    *kind = FpePlanKind::kNormal;
    // A (the DCoN's Action). The door map goes through the semantic scratch, so it comes before S.
    const ActionMap which = ActionMapOf(st.answer.action, config_.strip_spaces);
    switch (which) {
      case ActionMap::kExplore: maps.ExploreAction(); break;
      case ActionMap::kForward:
      case ActionMap::kLeft:
      case ActionMap::kRight:
      case ActionMap::kAround: {
        InavTimer t(&ts.profile, InavKernel::kViewAction);
        const k::ViewTurn turn = which == ActionMap::kForward ? k::ViewTurn::kForward
                                 : which == ActionMap::kLeft  ? k::ViewTurn::kLeft
                                 : which == ActionMap::kRight ? k::ViewTurn::kRight
                                                              : k::ViewTurn::kAround;
        k::ViewFrustumParams vf;
        vf.min_depth_m = config_.view_min_depth_m;
        vf.max_depth_m = config_.view_max_depth_m;
        ps->action.resize(n);
        BN_KERNEL_CHECK(k::ViewActionValueMap(nav_points(), st.intrinsics, agent.plan_camera, turn, vf,
                                              config_.view_action_radius_m, p.normalization, &ts.view, ps->action));
        break;
      }
      case ActionMap::kDoor:
        class_seeds(config_.door_classes);
        maps.SemanticOf(ts.seeds, config_.door_radius_m);
        ps->action.assign(ps->semantic.begin(), ps->semantic.end());
        break;
      case ActionMap::kNone: ps->action.assign(n, 0.f); break;
    }
    // S: the Landmark's entities within 1.5 m (2-D).
    class_seeds(landmark);
    maps.SemanticOf(ts.seeds, p.semantic_radius_m);
    // I: the chosen view's cloud within 0.1 m (3-D); zeros without the intuition call (the scrutinized code
    // passes an empty cloud and still divides by 4).
    ts.intuition.assign(n, 0.f);
    if (st.info.view >= 0) {
      InavTimer t(&ts.profile, InavKernel::kIntuitionMap);
      k::BuildPointTree(st.memory.view_clouds[static_cast<size_t>(st.info.view)], &ts.cloud);
      BN_KERNEL_CHECK(k::CloudProximityValueMap(nav_points(), ts.cloud, config_.intuition_radius_m, p.normalization,
                                                &ts.d_cloud, ts.intuition));
    }
    if (p.maps.trajectory) maps.Trajectory();
    if (p.maps.obstacle_mask) maps.Blocked();
    FpeTimer t(profile, FpeKernel::kFusion);
    return FuseNormalPlan(p, ps->semantic, ps->action, ps->trajectory, ts.intuition, ps->blocked, true, ps->values);
  };

  FpePlanKind kind = FpePlanKind::kNormal;
  r->found_goal = st.answer.flag;
  r->fell_back = false;
  r->non_empty_action_map = affordance(st.answer.flag, &kind);
  k::ValueArgmax best = k::ArgmaxFirst(ps->values);
  if (best.value == 0) {
    // objnav_agent :281-287: recompute with complete_flag = False (same failure flag) and forget the goal.
    r->fell_back = true;
    r->found_goal = false;
    if (kind == FpePlanKind::kApproach) {
      r->non_empty_action_map = affordance(false, &kind);
      best = k::ArgmaxFirst(ps->values);
    }
  }
  r->kind = kind;
  r->navigable_cells = n;
  r->frontier_points = maps.frontiers_computed() ? ps->frontier_points.size() : 0;
  FinishFpePlanPath(p, map, nav, ps->values, best, agent.plan_camera.x_m, agent.plan_camera.y_m, ps, profile, r);
  // The approach's seeds are the landmark entities' cells (class_seeds(landmark) was the last call).
  r->false_goal = kind == FpePlanKind::kApproach && r->found_goal &&
                  GoalIsFalseDetection(map.fine, ts.seeds, r->target, p.approach_radius_m);
  PlanValuesView views;
  views.nav_cells = nav;
  views.values = ps->values;
  if (kind != FpePlanKind::kApproach) views.action = ps->action;
  views.frontier_points = k::Span<const k::Point2d>(ps->frontier_points.data(), r->frontier_points);
  ApplyFpePlan(config_.fpe, views, &agent, &ts.agent);
}

std::string InstructNavPolicy::ExtraProfileJson() const {
  InavProfile inav;
  for (const auto& s : scratch_.all()) {
    for (size_t k = 0; k < inav.seconds.size(); ++k) {
      inav.seconds[k] += s->profile.seconds[k];
      inav.cpu_seconds[k] += s->profile.cpu_seconds[k];
      inav.calls[k] += s->profile.calls[k];
    }
  }
  std::string j = "\"instructnav\": {";
  for (size_t k = 0; k < inav.seconds.size(); ++k) {
    if (k) j += ", ";
    j += "\"" + std::string(InavKernelName(static_cast<InavKernel>(k))) +
         "\": {\"s\": " + std::to_string(inav.seconds[k]) + ", \"cpu_s\": " + std::to_string(inav.cpu_seconds[k]) +
         ", \"calls\": " + std::to_string(inav.calls[k]) + "}";
  }
  return j + "}";
}

}  // namespace bn
