#pragma once
// From a resolved config (configs/*.yaml + --set) to the evaluator's options and the policy: the one place
// the CLI and the Python bindings turn config keys into a run.
#include <memory>
#include <string>

#include "src/core/status.h"
#include "src/eval/config.h"
#include "src/eval/evaluator.h"

namespace bn {

// SimConfig from camera.*, sim.*.
Result<SimConfig> SimConfigFromConfig(const ConfigTree& config);
// The built-in policy named by policy.name for `num_slots` slots.
Result<std::unique_ptr<Policy>> MakePolicyFromConfig(const ConfigTree& config, const SimConfig& sim, int num_slots);
// Everything RunEvaluation needs; out_dir defaults to results/<config name>.
Result<EvalOptions> EvalOptionsFromConfig(const ConfigTree& config);

}  // namespace bn
