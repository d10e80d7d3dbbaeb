#pragma once
// From a resolved config (configs/*.yaml + --set) to the evaluator's options and the policy: the one place
// the CLI and the Python bindings turn config keys into a run. The keys themselves are declared next to the
// structs they fill (KeyTable, src/core/config_keys.h); what is left here is what a table cannot say: which
// policy a name builds, RGB for InstructNav-GT, LFG = SHF without the fusion, llm.prices_path found in the repo,
// and each struct's own validation with the config file named.
#include <memory>
#include <string>

#include "src/core/status.h"
#include "src/eval/config.h"
#include "src/eval/evaluator.h"
#include "src/sim/instructnav_policy.h"
#include "src/sim/shf_policy.h"

namespace bn {

// policy.name, eval.batch, eval.threads and the tables of EvalOptions' members: dataset.*, sim.* with camera.*,
// navmesh.*.
const KeyTable<EvalOptions>& EvalOptionsKeys();

// SimConfig from camera.*, sim.*.
Result<SimConfig> SimConfigFromConfig(const ConfigTree& config);
// FpeConfig from map.* and FPE's policy.* keys.
Result<FpeConfig> FpeConfigFromConfig(const ConfigTree& config);
// The SHF (or, for policy.name = lfg, LFG) config: `fpe` (FpeConfigFromConfig of the same tree), SHF's keys and
// the llm.* client.
Result<ShfConfig> ShfConfigFromConfig(const ConfigTree& config, const FpeConfig& fpe);
// The InstructNav-GT config: `fpe`, its keys and the llm.* client.
Result<InstructNavConfig> InstructNavConfigFromConfig(const ConfigTree& config, const FpeConfig& fpe);
// The llm.* keys as the client config of every LLM policy (llm.prices_path resolved in the repo), checked.
Result<llm::LlmClientConfig> LlmClientConfigFromConfig(const ConfigTree& config);

// The built-in policy named by policy.name for `num_slots` slots.
Result<std::unique_ptr<Policy>> MakePolicyFromConfig(const ConfigTree& config, const SimConfig& sim, int num_slots);
// Everything RunEvaluation needs; out_dir defaults to results/<config name>.
Result<EvalOptions> EvalOptionsFromConfig(const ConfigTree& config);

}  // namespace bn
