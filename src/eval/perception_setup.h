#pragma once
// Config keys (perception.*) and config -> detector model (src/perception/detector.h).
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/perception/detector.h"

namespace bn {

class ConfigTree;
template <class S>
class KeyTable;

// The perception.* keys as configured: the detector choice, the noisy model's parameters (declared by
// perception::DetectorModelKeys) and the category curves and confusion rows still as text
// (DetectorModelFromConfig parses them into the model and validates it).
struct PerceptionConfig {
  std::string detector = "gt";      // gt | noisy
  perception::DetectorModel model;  // curves[0], rates, persistences, surfaces, mask radius
  std::vector<std::string> category_recall;
  std::vector<std::string> confusion;
};

// perception.detector (gt | noisy) and the noisy model's parameters. A noisy parameter set while the detector
// is gt is an error naming both keys (it would silently do nothing).
const KeyTable<PerceptionConfig>& PerceptionConfigKeys();

// True unless perception.detector is gt.
bool DetectorEnabled(const ConfigTree& config);

// The validated model of perception.*; errors name the config file and the key.
Result<perception::DetectorModel> DetectorModelFromConfig(const ConfigTree& config);

}  // namespace bn
