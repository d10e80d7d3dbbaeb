#pragma once
// Config keys and config -> ShfConfig for the SHF / LFG policies (src/sim/shf_policy.h).
#include "src/core/status.h"
#include "src/sim/shf_policy.h"

namespace bn {

class ConfigSchema;
class ConfigTree;

// policy.k, policy.temperature, policy.r_shf_m, policy.cluster_eps_m, policy.rescale, policy.parse and the
// llm.* client keys.
void AddShfConfigKeys(ConfigSchema& schema);

// The SHF (or, for policy.name = lfg, LFG) config: FPE's map/plan/controller keys plus the keys above.
// `fpe` is FPE's config from the same tree. Errors name the config file and key.
Result<ShfConfig> ShfConfigFromConfig(const ConfigTree& config, const FpeConfig& fpe);

// The llm.* keys as the client config of every LLM policy (llm.prices_path resolved in the repo), checked.
// Errors name the config file and key.
Result<llm::LlmClientConfig> LlmClientConfigFromConfig(const ConfigTree& config);

}  // namespace bn
