#include "src/eval/eval_setup.h"

#include "src/core/config_keys.h"
#include "src/core/repo_paths.h"
#include "src/eval/config.h"
#include "src/eval/perception_setup.h"
#include "src/sim/fpe_policy.h"

namespace bn {

namespace {

// What errors name as the file.
std::string ConfigFileName(const ConfigTree& c) { return c.source_file().empty() ? "config" : c.source_file(); }

}  // namespace

const KeyTable<EvalOptions>& EvalOptionsKeys() {
  static const KeyTable<EvalOptions> keys =
      KeyTable<EvalOptions>("EvalOptions")
          .Include(&EvalOptions::dataset, DatasetConfigKeys())
          .Include(&EvalOptions::sim, SimConfigKeys())
          .Include(&EvalOptions::navmesh, NavMeshSettingsKeys())
          .Include(&EvalOptions::scenes, SceneSetupKeys())
          .OneOf("policy.name", &EvalOptions::method, {"fpe", "shf", "lfg", "instructnav_gt", "oracle", "random"},
                 "which policy drives the agent")
          .Number("eval.batch", &EvalOptions::batch, ConfigRange::Closed(1, 65536), "episodes in flight at once")
          .Number("eval.threads", &EvalOptions::threads, ConfigRange::Closed(0, 4096),
                  "worker threads; 0 = all hardware threads");
  return keys;
}

Result<SimConfig> SimConfigFromConfig(const ConfigTree& c) {
  SimConfig sim;
  SimConfigKeys().Read(c, &sim);
  const std::string policy = c.get<std::string>("policy.name");
  sim.rgb = policy == "instructnav_gt";
  // Oracle and random read no semantics: they run without a detector whatever perception.* says.
  if (DetectorEnabled(c) && policy != "oracle" && policy != "random") {
    BN_ASSIGN_OR_RETURN(perception::DetectorModel model, DetectorModelFromConfig(c));
    sim.detector = std::move(model);
  }
  Status status = ValidateSimConfig(sim);
  if (!status.ok()) return status.With(ConfigFileName(c));
  return sim;
}

Result<FpeConfig> FpeConfigFromConfig(const ConfigTree& c) {
  FpeConfig f;
  FpeConfigKeys().Read(c, &f);
  Status status = ValidateFpeConfig(f);
  if (!status.ok()) return status.With(ConfigFileName(c));
  return f;
}

Result<llm::LlmClientConfig> LlmClientConfigFromConfig(const ConfigTree& c) {
  llm::LlmClientConfig llm;
  llm::LlmClientConfigKeys().Read(c, &llm);
  llm.prices_path = FindRepoFile(llm.prices_path);
  Status status = llm::ValidateLlmClientConfig(llm);
  if (!status.ok()) return status.With(ConfigFileName(c));
  return llm;
}

namespace {

// An LLM policy's config: its own keys, the FPE config it builds on and the client's llm.* keys, checked by
// `validate` once `adjust` has set what the keys do not (errors name the config file).
template <class C, class Adjust>
Result<C> LlmPolicyConfigFromConfig(const ConfigTree& c, const FpeConfig& fpe, const KeyTable<C>& keys,
                                    Status (*validate)(const C&), Adjust adjust) {
  C f;
  keys.Read(c, &f);
  f.fpe = fpe;
  adjust(f);
  BN_ASSIGN_OR_RETURN(f.llm, LlmClientConfigFromConfig(c));
  Status status = validate(f);
  if (!status.ok()) return status.With(ConfigFileName(c));
  return f;
}

}  // namespace

Result<ShfConfig> ShfConfigFromConfig(const ConfigTree& c, const FpeConfig& fpe) {
  const bool action_only = c.get<std::string>("policy.name") == "lfg";
  return LlmPolicyConfigFromConfig(c, fpe, ShfConfigKeys(), ValidateShfConfig,
                                   [action_only](ShfConfig& f) { f.action_only = action_only; });
}

Result<InstructNavConfig> InstructNavConfigFromConfig(const ConfigTree& c, const FpeConfig& fpe) {
  return LlmPolicyConfigFromConfig(c, fpe, InstructNavConfigKeys(), ValidateInstructNavConfig,
                                   [](InstructNavConfig&) {});
}

Result<std::unique_ptr<Policy>> MakePolicyFromConfig(const ConfigTree& c, const SimConfig& sim, int num_slots) {
  const std::string name = c.get<std::string>("policy.name");
  if (name == "oracle") return MakeOraclePolicy(num_slots);
  if (name == "random") return MakeRandomPolicy(num_slots, static_cast<uint64_t>(c.get<int64_t>("sim.seed")));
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
  return InvalidArgument("policy.name: '" + name + "' is not available in this build yet (" + c.Origin("policy.name") +
                         ")");
}

Result<EvalOptions> EvalOptionsFromConfig(const ConfigTree& c) {
  EvalOptions o;
  EvalOptionsKeys().Read(c, &o);
  const DatasetPaths paths = ResolveDatasetPaths(o.dataset);
  o.split_file = paths.split_file;
  o.scenes_dir = paths.scenes_dir;
  o.episodes_per_scene = o.dataset.episodes_per_scene;
  o.allow_outside_paths = o.dataset.allow_outside_paths;
  o.out_dir = "results/" + c.name();
  BN_ASSIGN_OR_RETURN(o.sim, SimConfigFromConfig(c));
  for (const char* key : {"scene.up", "scene.scale", "scene.remove", "navmesh.non_walkable"}) {
    if (c.Origin(key) != "default") o.scenes.explicit_keys.push_back(key);
  }
  o.resolved_config_json = c.ToJson(-1);
  // The policy is built inside the run, for the batch size the run settles on.
  const ConfigTree config = c;
  const SimConfig sim = o.sim;
  o.make_policy = [config, sim](int num_slots) { return MakePolicyFromConfig(config, sim, num_slots); };
  return o;
}

}  // namespace bn
