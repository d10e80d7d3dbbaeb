#include "src/eval/eval_setup.h"

#include "src/eval/config.h"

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
  Status status = ValidateSimConfig(sim);
  if (!status.ok()) return status.With(c.source_file().empty() ? "config" : c.source_file());
  return sim;
}

Result<std::unique_ptr<Policy>> MakePolicyFromConfig(const ConfigTree& c, const SimConfig& sim, int num_slots) {
  const std::string name = c.get<std::string>("policy.name");
  const uint64_t seed = static_cast<uint64_t>(c.get<int64_t>("sim.seed"));
  if (name == "oracle") return MakeOraclePolicy(num_slots);
  if (name == "random") return MakeRandomPolicy(num_slots, seed);
  return InvalidArgument("policy.name: '" + name + "' is not available in this build yet (" +
                         c.Origin("policy.name") + ")");
}

Result<EvalOptions> EvalOptionsFromConfig(const ConfigTree& c) {
  EvalOptions o;
  o.method = c.get<std::string>("policy.name");
  const DatasetPaths paths = ResolveDatasetPaths(c);
  o.split_file = paths.split_file;
  o.scenes_dir = paths.scenes_dir;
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
