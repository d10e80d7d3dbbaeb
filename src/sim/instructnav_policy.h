#pragma once
// InstructNav-GT: InstructNav's ObjectNav agent (Dynamic Chain-of-Navigation + multi-sourced value maps)
// with ground-truth semantics, as the paper's code runs it (instructnav-scrutinized --agent default
// --gt_semantics) on FPE's shared agent (map, 12-turn scan / 13-turn replans, waypoint follower;
// src/sim/fpe_agent.h). seed-code-facts §5, §5.1, §5.4, §7.
//
// Every plan (normal, approach and failure alike, as make_plan always asks first):
//  1. DCoN: the CHAINON prompt with the goal ("Find the <potted_plant>."), the trajectory summary and every
//     entity's class; the reply is parsed as the code does (spaces stripped, the first {...} as a Python
//     dict with Action / Landmark / Flag). A reply that does not parse is asked again, up to
//     max_parse_attempts requests; then {Action: None, Landmark: None, Flag: False}. The summary grows by
//     "Action-Landmark".
//  2. Intuition (policy.intuition, on by default as in InstructNav; the scrutinized code has this call
//     commented out, which `intuition: false` reproduces: I = 0, the fusion still divides by 4): the
//     2 x 3 "Direction i" panorama of the scan's odd views as a JPEG data URL, the goal and the last
//     Action-Landmark; "Judgement: Direction d" picks view d, whose point cloud makes the intuition map.
//     Unparsable replies are asked again up to max_parse_attempts times, then a random view in [0, 12)
//     (CounterRng keyed by the run seed, episode and plan; never a global RNG).
//  3. The value maps (get_objnav_affordance_map):
//     * failure mode (after a controller error): V = clip(A_explore, 0.1, 1), obstacles masked;
//     * Flag (complete_flag): V = S(Landmark, 0.1 m), the approach; the DCoN's Landmark, not the goal;
//     * else V = (S(Landmark, 1.5 m) + A(Action) + I + H) / 4, clip [0.1, 1], obstacles masked, with
//       A: 'Explore' = FPE's frontier map, 'Move_Forward' / 'Turn_Left' / 'Turn_Right' / 'Turn_Around' =
//       the view-frustum maps (kernels/view_maps.h), 'Enter' / 'Exit' = S(door classes, 0.1 m), anything
//       else (e.g. 'Approach', 'MoveForward') = zeros.
//     max V == 0 recomputes without complete_flag and forgets the goal (objnav_agent :281-287). Then p*,
//     the costmap, A* and the waypoint (FinishFpePlanPath). found_goal = the Flag.
// The requests go through the LlmClient; the slot is frozen while its plan waits and the plan finishes in
// its next Act, so episodes never depend on latency, threads or batching.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/llm/client.h"
#include "src/sim/fpe_agent.h"
#include "src/sim/llm_policy_support.h"
#include "src/sim/map_policy.h"
#include "src/sim/policy.h"

namespace bn {

struct InstructNavConfig {
  FpeConfig fpe;                      // map, trajectory map, obstacle mask, A*, state machine, controller
  bool intuition = true;              // the GPT-4V call (InstructNav); false: the scrutinized code (I = 0)
  bool strip_spaces = true;           // the code: every space of the DCoN reply removed before parsing
  bool tolerant_parse = false;        // prompts.h's tolerant DCoN and intuition parsers
  int max_parse_attempts = 10;        // requests per question before the fallback (the code's range(10))
  double temperature = 1.0;           // the code sends none (the API default is 1)
  int max_tokens = 1000;              // the code's max_tokens for both calls
  int jpeg_quality = 95;              // cv2.imencode's default
  std::string image_detail;           // image_url.detail: "" (omitted, the code), "low", "high" or "auto"
  float view_action_radius_m = 0.1f;  // Move/Turn action maps: zero beyond this 3-D distance to F
  double view_min_depth_m = 1.5, view_max_depth_m = 2.5;  // F: depth in (1.5, 2.5) m
  float intuition_radius_m = 0.1f;                        // I: zero beyond this 3-D distance to the chosen view's cloud
  float door_radius_m = 0.1f;                             // Enter / Exit: semantic map of the door classes
  std::vector<std::string> door_classes = {"doorway", "door", "entrance", "exit"};
  uint64_t sample_seed = 0;  // request seeds and the intuition fallback (the run's sim.seed)
  llm::LlmClientConfig llm;
};

// The FPE config, the InstructNav keys (InstructNavConfigKeys().Check: ranges, image_detail's names, the
// temperature and seed as ShfConfig / SimConfig declare them), the rules across structs (intuition needs a
// 12-view scan) and the map radii no key sets, then the LLM client. Errors name the key.
Status ValidateInstructNavConfig(const InstructNavConfig& config);

template <class S>
class KeyTable;
// InstructNav-GT's own policy.* keys; policy.temperature and policy.parse (declared by ShfConfigKeys()) and
// sim.seed fill its members too. FPE's keys are FpeConfigKeys(), the client's llm::LlmClientConfigKeys().
const KeyTable<InstructNavConfig>& InstructNavConfigKeys();

// What the last plan of a slot was made from (tests and tools).
struct InstructNavPlanInfo {
  std::string action, landmark;  // the DCoN answer used ("None" after the fallback)
  bool flag = false;
  bool dcon_fallback = false;  // no reply parsed within max_parse_attempts
  int dcon_requests = 0;       // requests this plan's DCoN question took
  int view = -1;               // the intuition view used, -1 without the intuition call
  bool intuition_fallback = false;
  int intuition_requests = 0;
  std::string trajectory_summary;  // after this plan
};

struct InstructNavSlot;
struct InstructNavScratch;

class InstructNavPolicy final : public MapPolicy<InstructNavSlot, InstructNavScratch> {
 public:
  std::string name() const override { return "instructnav_gt"; }
  // Only the frames that become panorama tiles (odd scan views, intuition on) need colour.
  bool WantsRgb(int slot) const override;
  const InstructNavPlanInfo& LastPlanInfo(int slot) const;
  const FpePlanResult& LastPlan(int slot) const;

  // Checks the config and creates the LLM client (loads the price table); errors name the key or file.
  static Result<std::unique_ptr<InstructNavPolicy>> Create(int num_slots, const InstructNavConfig& config) {
    return MakeLlmMapPolicy<InstructNavPolicy>(num_slots, config, ValidateInstructNavConfig(config));
  }
  InstructNavPolicy(int num_slots, const InstructNavConfig& config,
                    std::unique_ptr<llm::LlmClient> client);  // (use Create)
  ~InstructNavPolicy() override;

 private:
  void ResetSlot(int s, const BatchSimulator& sim, InstructNavSlot& slot) override;
  // The shared map, then the frame's entities, and the scan view it is (RGB tile and point cloud).
  void MapSlot(int s, const BatchSimulator& sim, InstructNavSlot& slot, InstructNavScratch& scratch) override;
  // Every plan asks the DCoN first (and then the intuition); only a map without navigable cells plans at once.
  void StartPlan(int s, const BatchSimulator& sim, InstructNavSlot& slot, InstructNavScratch& scratch) override;
  // The DCoN or the intuition request of the plan's current phase.
  std::vector<llm::ChatRequest> Requests(int s, InstructNavSlot& slot) override;
  // Parses the reply: ask again, move on to the intuition, or ready.
  LlmWait OnReplies(int s, InstructNavSlot& slot,
                    const std::vector<std::optional<llm::ChatResponse>>& replies) override;
  // get_objnav_affordance_map from the answers, p*, A*.
  void FinishPlan(int s, InstructNavSlot& slot, InstructNavScratch& scratch) override;
  std::string ExtraProfileJson() const override;

  InstructNavConfig config_;
};

}  // namespace bn
