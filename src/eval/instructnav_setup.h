#pragma once
// Config keys and config -> InstructNavConfig for the InstructNav-GT policy (src/sim/instructnav_policy.h).
#include "src/eval/shf_setup.h"
#include "src/sim/instructnav_policy.h"

namespace bn {

// policy.intuition, policy.strip_spaces, policy.max_parse_attempts, policy.max_tokens, policy.jpeg_quality,
// policy.image_detail. InstructNav-GT also reads policy.temperature, policy.parse and the llm.* keys, which
// AddShfConfigKeys registers (LlmClientConfigFromConfig reads the llm.* keys).
void AddInstructNavConfigKeys(ConfigSchema& schema);

// FPE's map/plan/controller keys (`fpe`, from the same tree) plus the keys above. Errors name the config
// file and key.
Result<InstructNavConfig> InstructNavConfigFromConfig(const ConfigTree& config, const FpeConfig& fpe);

}  // namespace bn
