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

// The perception.* keys as configured: the detector choice and the noisy model's parameters, with the category
// curves and the confusion rows still as text (DetectorModelFromConfig parses and validates them).
struct PerceptionConfig {
  std::string detector = "gt";    // gt | noisy
  perception::RecallCurve curve;  // the default recall curve
  std::vector<std::string> category_recall;
  double miss_persistence = 0, frame_dropout = 0;
  double fp_object_rate = 0, fp_surface_rate = 0, fp_persistence = 0;
  int32_t fp_min_area_px = 0;
  std::vector<std::string> surface_categories = {"wall", "floor", "ceiling"};
  std::vector<std::string> confusion;
  int32_t mask_radius_px = 0;
};

// perception.detector (gt | noisy) and the noisy model's parameters. A noisy parameter set while the detector
// is gt is an error naming both keys (it would silently do nothing).
const KeyTable<PerceptionConfig>& PerceptionConfigKeys();

// True unless perception.detector is gt.
bool DetectorEnabled(const ConfigTree& config);

// The validated model of perception.*; errors name the config file and the key.
Result<perception::DetectorModel> DetectorModelFromConfig(const ConfigTree& config);

}  // namespace bn
