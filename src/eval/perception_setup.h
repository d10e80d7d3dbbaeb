#pragma once
// Config keys (perception.*) and config -> detector model (src/perception/detector.h).
#include "src/core/status.h"
#include "src/perception/detector.h"

namespace bn {

class ConfigSchema;
class ConfigTree;

// perception.detector (gt | noisy) and the noisy model's parameters. A noisy parameter set while the
// detector is gt is an error naming both keys (it would silently do nothing).
void AddPerceptionConfigKeys(ConfigSchema& schema);

// True unless perception.detector is gt.
bool DetectorEnabled(const ConfigTree& config);

// The validated model of perception.*; errors name the config file and the key.
Result<perception::DetectorModel> DetectorModelFromConfig(const ConfigTree& config);

}  // namespace bn
