// The policies' config keys (policy.* and map.*), each declared once over the settings struct it fills. The
// policy files hold only behaviour; this file, with SimConfigKeys (batch_simulator.cpp), is what a reader
// changes to add a policy key. `batchnav config keys --section policy` prints them.
#include "src/core/config_keys.h"
#include "src/llm/prompts.h"
#include "src/sim/fpe_agent.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"
#include "src/sim/instructnav_policy.h"
#include "src/sim/shf_policy.h"

namespace bn {

const KeyTable<FpeMapParams>& FpeMapParamsKeys() {
  // The per-episode map (seed-code-facts §2-§4).
  static const KeyTable<FpeMapParams> keys =
      KeyTable<FpeMapParams>("FpeMapParams")
          .Number("map.resolution_m", &FpeMapParams::resolution_m, ConfigRange::OpenClosed(0, 1),
                  "fine map cell and per-frame voxel size (the seed's --mapper_resolution)")
          .Number("map.grid_resolution_m", &FpeMapParams::grid_resolution_m, ConfigRange::OpenClosed(0, 5),
                  "frontier/planning grid cell and per-frame navigable voxel (the seed's --path_resolution)")
          .Number("map.margin_m", &FpeMapParams::margin_m, ConfigRange::Closed(0, 100),
                  "fine grid margin around the scene's mesh bounds")
          .Number("map.max_extent_m", &FpeMapParams::max_extent_m, ConfigRange::Closed(1, 10000),
                  "largest fine grid side; a bigger scene gets a window of this size around the start")
          .Number("map.pixel_stride", &FpeMapParams::pixel_stride, ConfigRange::Closed(1, 64),
                  "back-project every n-th row and column (1 = every pixel, the seed)")
          .Choice("map.height_bands", &FpeMapParams::bands,
                  {{"scrutinized", kernels::HeightBands::Scrutinized()},
                   {"instructnav", kernels::HeightBands::InstructNavOriginal()}},
                  "navigable height thresholds: the paper's code (seeds < floor+0.4, band < floor+0.3) or original "
                  "InstructNav")
          .Number("map.object_min_area_fraction",
                  Nested(&FpeMapParams::object_rule, &kernels::SeenObjectRule::min_area_fraction),
                  ConfigRange::Closed(0, 1), "a GT instance counts in a frame above this fraction of the image ...")
          .Number("map.object_min_points",
                  Nested(&FpeMapParams::object_rule, &kernels::SeenObjectRule::min_valid_points),
                  ConfigRange::Closed(1, 100000000), "... and with at least this many valid-depth pixels")
          .Flag("map.track_target_only", &FpeMapParams::track_target_only,
                "only goal-class instances enter the object memory (the seed's --track_target_only; FPE acts the "
                "same either way)")
          .TextList("map.ignored_categories", &FpeMapParams::ignored_categories, "GT categories the perception ignores")
          .Require([](const ConfigValues& c) -> std::string {
            if (c.get<double>("map.grid_resolution_m") >= c.get<double>("map.resolution_m")) return "";
            return "map.grid_resolution_m (" + c.ValueText("map.grid_resolution_m") + ", " +
                   c.Origin("map.grid_resolution_m") + ") must be >= map.resolution_m (" +
                   c.ValueText("map.resolution_m") + ", " + c.Origin("map.resolution_m") + ")";
          });
  return keys;
}

const KeyTable<FpePlanParams>& FpePlanParamsKeys() {
  // The FPE plan (seed-code-facts §5-§6).
  static const KeyTable<FpePlanParams> keys =
      KeyTable<FpePlanParams>("FpePlanParams")
          .Also("map.grid_resolution_m", &FpePlanParams::grid_resolution_m, FpeMapParamsKeys())
          .Choice("policy.frontier", &FpePlanParams::frontier,
                  {{"code", kernels::FrontierRule::kCodeOuterContour},
                   {"paper", kernels::FrontierRule::kPaperExploredUnknown}},
                  "frontiers: outer contour of the navigable blobs minus dilated obstacles (code) or explored/unknown "
                  "boundary (paper)")
          .Choice("policy.normalization", &FpePlanParams::normalization,
                  {{"code", kernels::Normalization::kCodeMinMax}, {"paper", kernels::Normalization::kPaperMax}},
                  "distance normalisation: (d-min)/(max-min+1e-6) (code) or d/max (paper)")
          .Choice("policy.fusion", &FpePlanParams::fusion,
                  {{"code", FpeFusion::kCodeMean3}, {"paper", FpeFusion::kPaperSum}},
                  "value fusion: (S+A+H)/3 clipped to [0.1, 1] and masked (code) or the sum A+H, masked (paper)")
          .Flag("policy.value_maps.semantic", Nested(&FpePlanParams::maps, &ValueMapSwitches::semantic),
                "normal plans fuse the semantic map S (off: S contributes nothing)")
          .Flag("policy.value_maps.action", Nested(&FpePlanParams::maps, &ValueMapSwitches::action),
                "normal plans fuse the action map A (off: no action preference, an empty AVM)")
          .Flag("policy.value_maps.trajectory", Nested(&FpePlanParams::maps, &ValueMapSwitches::trajectory),
                "normal plans fuse the trajectory map H (off with policy.name: shf = LFG as the paper describes it)")
          .Flag("policy.value_maps.intuition", Nested(&FpePlanParams::maps, &ValueMapSwitches::intuition),
                "InstructNav-GT's normal plans fuse the intuition map I")
          .Flag("policy.value_maps.obstacle_mask", Nested(&FpePlanParams::maps, &ValueMapSwitches::obstacle_mask),
                "normal plans zero V where the obstacle mask is set")
          .Flag("policy.value_maps.clip", Nested(&FpePlanParams::maps, &ValueMapSwitches::clip),
                "normal plans clip V to [0.1, 1] (policy.fusion: code)")
          .Choice("policy.value_maps.divisor", Nested(&FpePlanParams::maps, &ValueMapSwitches::active_divisor),
                  {{"code", false}, {"active", true}},
                  "V = sum / 3 (4 with the intuition map), as the code, or / the number of maps switched on")
          .Number("policy.r_fpe_m", &FpePlanParams::r_fpe_m, ConfigRange::OpenClosed(0, 100),
                  "FPE action map radius r_FPE")
          .Number("policy.semantic_radius_m", &FpePlanParams::semantic_radius_m, ConfigRange::OpenClosed(0, 100),
                  "semantic map radius of a normal plan")
          .Number("policy.approach_radius_m", &FpePlanParams::approach_radius_m, ConfigRange::OpenClosed(0, 100),
                  "semantic map radius of the approach plan")
          .Number("policy.obstacle_clearance_m",
                  Nested(&FpePlanParams::obstacle, &kernels::ObstacleMaskParams::clearance_m),
                  ConfigRange::OpenClosed(0, 10), "obstacle mask: 3-D clearance")
          .Choice("policy.astar_heuristic", Nested(&FpePlanParams::astar, &kernels::AStarParams::heuristic),
                  {{"octile_min_weight", kernels::AStarHeuristic::kOctileTimesMinWeight},
                   {"octile_node_weight", kernels::AStarHeuristic::kOctileTimesNodeWeight},
                   {"octile", kernels::AStarHeuristic::kOctile},
                   {"zero", kernels::AStarHeuristic::kZero}},
                  "A* heuristic (python-pathfinding 1.0.x: octile x min walkable weight)");
  return keys;
}

const KeyTable<FpeConfig>& FpeConfigKeys() {
  // The state machine and controller (seed-code-facts §7).
  static const KeyTable<FpeConfig> keys =
      KeyTable<FpeConfig>("FpeConfig")
          .Include(&FpeConfig::map, FpeMapParamsKeys())
          .Include(&FpeConfig::plan, FpePlanParamsKeys())
          .Number("policy.scan_turns", &FpeConfig::scan_turns, ConfigRange::Closed(0, 1000),
                  "right turns before the first plan (a replan turns one more)")
          .Number("policy.replan_distance_m", &FpeConfig::replan_distance_m, ConfigRange::OpenClosed(0, 1000),
                  "replan after moving this far from the last plan")
          .Number("policy.waypoint_advance_m", &FpeConfig::waypoint_advance_m, ConfigRange::OpenClosed(0, 100),
                  "advance the waypoint inside this distance")
          .Number("policy.goal_radius_m", &FpeConfig::follower_goal_radius_m, ConfigRange::OpenClosed(0, 100),
                  "the controller's STOP radius around the waypoint")
          .Choice("policy.controller", &FpeConfig::controller,
                  {{"gt_follower", FpeController::kGtFollower}, {"map", FpeController::kMap}},
                  "low-level control: habitat's greedy follower on the GT navmesh (the code; privileged) or A* on the "
                  "own map")
          .Number("policy.heading_tolerance_deg", &FpeConfig::heading_tolerance_deg, ConfigRange::Open(0, 180),
                  "map controller: move forward within this heading error")
          .Number("policy.max_collisions_per_plan", &FpeConfig::max_collisions_per_plan,
                  ConfigRange::Closed(0, 1000000), "map controller: more collisions since a plan = failure")
          .Number("policy.bump_radius_m", &FpeConfig::bump_radius_m, ConfigRange::Closed(0, 5),
                  "map controller: obstacle disc marked at a collision");
  return keys;
}

const KeyTable<ShfConfig>& ShfConfigKeys() {
  static const KeyTable<ShfConfig> keys =
      KeyTable<ShfConfig>("ShfConfig")
          .Number("policy.k", &ShfConfig::k, ConfigRange::Closed(1, 128),
                  "SHF/LFG: samples per polarity (positive and negative prompt)")
          .Number("policy.temperature", &ShfConfig::temperature, ConfigRange::Closed(0, 2),
                  "SHF/LFG: sampling temperature")
          .Number("policy.r_shf_m", &ShfConfig::r_shf_m, ConfigRange::OpenClosed(0, 100),
                  "SHF/LFG 'LLM' action map radius r_SHF")
          .Number("policy.cluster_eps_m", &ShfConfig::cluster_eps_m, ConfigRange::OpenClosed(0, 100),
                  "SHF/LFG: DBSCAN eps of the frontier clusters")
          .Choice("policy.rescale", &ShfConfig::rescale,
                  {{"code", ShfRescale::kCodeMinMax}, {"paper", ShfRescale::kPaperAlpha}},
                  "cluster scores: min-max of (n+ - n-)/k over clusters (code) or alpha = (H + k)/2k, A = min(1, sum) "
                  "(paper)")
          .Choice("policy.parse", &ShfConfig::tolerant_parse, LlmReplyParserNames(),
                  "SHF reply parser: the code's (needs 'reasoning: ', plain 'answer:') or tolerant (markdown, stray "
                  "words)")
          .Also("sim.seed", &ShfConfig::sample_seed, SimConfigKeys());
  return keys;
}

const KeyTable<InstructNavConfig>& InstructNavConfigKeys() {
  static const KeyTable<InstructNavConfig> keys =
      KeyTable<InstructNavConfig>("InstructNavConfig")
          .Flag("policy.intuition", &InstructNavConfig::intuition,
                "InstructNav-GT: the GPT-4V intuition call with the scan panorama (InstructNav); false: the "
                "scrutinized code, where it is commented out (I = 0, the fusion still divides by 4)")
          .Flag("policy.strip_spaces", &InstructNavConfig::strip_spaces,
                "InstructNav-GT: remove every space of the DCoN reply before parsing (the code: 'Move Forward' -> "
                "'MoveForward' selects no action map); false keeps spaces and matches 'Move Forward' to Move_Forward")
          .Number("policy.max_parse_attempts", &InstructNavConfig::max_parse_attempts, ConfigRange::Closed(1, 100),
                  "InstructNav-GT: requests per DCoN / intuition question before the fallback (the code: 10)")
          .Number("policy.max_tokens", &InstructNavConfig::max_tokens, ConfigRange::Closed(1, 1000000),
                  "InstructNav-GT: max_tokens of both calls (the code: 1000)")
          .Number("policy.jpeg_quality", &InstructNavConfig::jpeg_quality, ConfigRange::Closed(1, 100),
                  "InstructNav-GT: panorama JPEG quality (cv2.imencode: 95)")
          .Choice("policy.image_detail", &InstructNavConfig::image_detail,
                  {{"none", ""}, {"low", "low"}, {"high", "high"}, {"auto", "auto"}},
                  "InstructNav-GT: image_url.detail of the panorama (none = omitted, as the code)")
          .Also("policy.temperature", &InstructNavConfig::temperature, ShfConfigKeys())
          .Also("policy.parse", &InstructNavConfig::tolerant_parse, LlmReplyParserNames())
          .Also("sim.seed", &InstructNavConfig::sample_seed, SimConfigKeys());
  return keys;
}

}  // namespace bn
