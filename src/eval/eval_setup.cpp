#include "src/eval/eval_setup.h"

#include "src/eval/config.h"
#include "src/eval/instructnav_setup.h"
#include "src/eval/perception_setup.h"
#include "src/eval/shf_setup.h"
#include "src/sim/fpe_policy.h"

namespace bn {

Result<SimConfig> SimConfigFromConfig(const ConfigTree& c) {
  SimConfig sim;
  sim.camera.width = c.get<int>("camera.width");
  sim.camera.height = c.get<int>("camera.height");
  sim.camera.hfov_deg = c.get<float>("camera.hfov_deg");
  sim.camera.height_m = c.get<float>("camera.height_m");
  sim.camera.min_depth_m = c.get<float>("camera.min_depth_m");
  sim.camera.max_depth_m = c.get<float>("camera.max_depth_m");
  sim.max_steps = c.get<int>("sim.max_steps");
  sim.dynamics.forward_step_m = c.get<float>("sim.forward_step_m");
  sim.dynamics.turn_angle_deg = c.get<float>("sim.turn_angle_deg");
  sim.success_distance_m = c.get<float>("sim.success_distance_m");
  const std::string policy = c.get<std::string>("policy.name");
  sim.rgb = policy == "instructnav_gt";
  sim.seed = static_cast<uint64_t>(c.get<int64_t>("sim.seed"));
  // Oracle and random read no semantics: they run without a detector whatever perception.* says.
  if (DetectorEnabled(c) && policy != "oracle" && policy != "random") {
    BN_ASSIGN_OR_RETURN(perception::DetectorModel model, DetectorModelFromConfig(c));
    sim.detector = std::move(model);
  }
  Status status = ValidateSimConfig(sim);
  if (!status.ok()) return status.With(c.source_file().empty() ? "config" : c.source_file());
  return sim;
}

namespace {

// policy.* / map.* -> FpeConfig (the keys of AddFpeConfigKeys).
Result<FpeConfig> FpeConfigFromConfig(const ConfigTree& c) {
  FpeConfig f;
  f.map.resolution_m = c.get<double>("map.resolution_m");
  f.map.grid_resolution_m = c.get<double>("map.grid_resolution_m");
  f.map.margin_m = c.get<double>("map.margin_m");
  f.map.max_extent_m = c.get<double>("map.max_extent_m");
  f.map.pixel_stride = c.get<int>("map.pixel_stride");
  f.map.bands = c.get<std::string>("map.height_bands") == "instructnav" ? kernels::HeightBands::InstructNavOriginal()
                                                                         : kernels::HeightBands::Scrutinized();
  f.map.object_rule.min_area_fraction = c.get<double>("map.object_min_area_fraction");
  f.map.object_rule.min_valid_points = c.get<int>("map.object_min_points");
  f.map.ignored_categories = c.get<std::vector<std::string>>("map.ignored_categories");
  f.map.track_target_only = c.get<bool>("map.track_target_only");
  f.plan.grid_resolution_m = f.map.grid_resolution_m;
  f.plan.frontier = c.get<std::string>("policy.frontier") == "paper" ? kernels::FrontierRule::kPaperExploredUnknown
                                                                     : kernels::FrontierRule::kCodeOuterContour;
  f.plan.normalization = c.get<std::string>("policy.normalization") == "paper" ? kernels::Normalization::kPaperMax
                                                                               : kernels::Normalization::kCodeMinMax;
  f.plan.fusion = c.get<std::string>("policy.fusion") == "paper" ? FpeFusion::kPaperSum : FpeFusion::kCodeMean3;
  f.plan.maps.semantic = c.get<bool>("policy.value_maps.semantic");
  f.plan.maps.action = c.get<bool>("policy.value_maps.action");
  f.plan.maps.trajectory = c.get<bool>("policy.value_maps.trajectory");
  f.plan.maps.intuition = c.get<bool>("policy.value_maps.intuition");
  f.plan.maps.obstacle_mask = c.get<bool>("policy.value_maps.obstacle_mask");
  f.plan.maps.clip = c.get<bool>("policy.value_maps.clip");
  f.plan.maps.active_divisor = c.get<std::string>("policy.value_maps.divisor") == "active";
  f.plan.r_fpe_m = c.get<float>("policy.r_fpe_m");
  f.plan.semantic_radius_m = c.get<float>("policy.semantic_radius_m");
  f.plan.approach_radius_m = c.get<float>("policy.approach_radius_m");
  f.plan.obstacle.clearance_m = c.get<float>("policy.obstacle_clearance_m");
  const std::string h = c.get<std::string>("policy.astar_heuristic");
  f.plan.astar.heuristic = h == "octile_node_weight" ? kernels::AStarHeuristic::kOctileTimesNodeWeight
                           : h == "octile"           ? kernels::AStarHeuristic::kOctile
                           : h == "zero"             ? kernels::AStarHeuristic::kZero
                                                     : kernels::AStarHeuristic::kOctileTimesMinWeight;
  f.scan_turns = c.get<int>("policy.scan_turns");
  f.replan_distance_m = c.get<double>("policy.replan_distance_m");
  f.waypoint_advance_m = c.get<double>("policy.waypoint_advance_m");
  f.follower_goal_radius_m = c.get<float>("policy.goal_radius_m");
  f.controller = c.get<std::string>("policy.controller") == "map" ? FpeController::kMap : FpeController::kGtFollower;
  f.heading_tolerance_deg = c.get<double>("policy.heading_tolerance_deg");
  f.max_collisions_per_plan = c.get<int>("policy.max_collisions_per_plan");
  f.bump_radius_m = c.get<double>("policy.bump_radius_m");
  Status status = ValidateFpeConfig(f);
  if (!status.ok()) return status.With(c.source_file().empty() ? "config" : c.source_file());
  return f;
}

}  // namespace

Result<std::unique_ptr<Policy>> MakePolicyFromConfig(const ConfigTree& c, const SimConfig& sim, int num_slots) {
  const std::string name = c.get<std::string>("policy.name");
  const uint64_t seed = static_cast<uint64_t>(c.get<int64_t>("sim.seed"));
  if (name == "oracle") return MakeOraclePolicy(num_slots);
  if (name == "random") return MakeRandomPolicy(num_slots, seed);
  if (name == "fpe") {
    BN_ASSIGN_OR_RETURN(FpeConfig fpe, FpeConfigFromConfig(c));
    return MakeFpePolicy(num_slots, fpe);
  }
  if (name == "shf" || name == "lfg") {
    BN_ASSIGN_OR_RETURN(FpeConfig fpe, FpeConfigFromConfig(c));
    BN_ASSIGN_OR_RETURN(ShfConfig shf, ShfConfigFromConfig(c, fpe));
    BN_ASSIGN_OR_RETURN(std::unique_ptr<ShfPolicy> policy, ShfPolicy::Create(num_slots, shf));
    return std::unique_ptr<Policy>(std::move(policy));
  }
  if (name == "instructnav_gt") {
    BN_ASSIGN_OR_RETURN(FpeConfig fpe, FpeConfigFromConfig(c));
    BN_ASSIGN_OR_RETURN(InstructNavConfig inav, InstructNavConfigFromConfig(c, fpe));
    BN_ASSIGN_OR_RETURN(std::unique_ptr<InstructNavPolicy> policy, InstructNavPolicy::Create(num_slots, inav));
    return std::unique_ptr<Policy>(std::move(policy));
  }
  return InvalidArgument("policy.name: '" + name + "' is not available in this build yet (" +
                         c.Origin("policy.name") + ")");
}

Result<EvalOptions> EvalOptionsFromConfig(const ConfigTree& c) {
  EvalOptions o;
  o.method = c.get<std::string>("policy.name");
  const DatasetPaths paths = ResolveDatasetPaths(c);
  o.split_file = paths.split_file;
  o.scenes_dir = paths.scenes_dir;
  o.episodes_per_scene = c.get<int64_t>("dataset.episodes_per_scene");
  o.allow_outside_paths = c.get<bool>("dataset.allow_outside_paths");
  o.batch = c.get<int>("eval.batch");
  o.threads = c.get<int>("eval.threads");
  o.out_dir = "results/" + c.name();
  BN_ASSIGN_OR_RETURN(o.sim, SimConfigFromConfig(c));
  o.navmesh.cell_size_m = c.get<float>("navmesh.cell_size_m");
  o.navmesh.cell_height_m = c.get<float>("navmesh.cell_height_m");
  o.navmesh.agent_radius_m = c.get<float>("navmesh.agent_radius_m");
  o.navmesh.agent_height_m = c.get<float>("navmesh.agent_height_m");
  o.navmesh.agent_max_climb_m = c.get<float>("navmesh.agent_max_climb_m");
  o.navmesh.agent_max_slope_deg = c.get<float>("navmesh.agent_max_slope_deg");
  o.resolved_config_json = c.ToJson(-1);
  // The policy is built inside the run, for the batch size the run settles on.
  const ConfigTree config = c;
  const SimConfig sim = o.sim;
  o.make_policy = [config, sim](int num_slots) { return MakePolicyFromConfig(config, sim, num_slots); };
  return o;
}

}  // namespace bn
