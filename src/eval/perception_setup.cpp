#include "src/eval/perception_setup.h"

#include <string>

#include "src/core/config_keys.h"
#include "src/eval/config.h"

namespace bn {

namespace {

std::string ConfigFileName(const ConfigTree& c) { return c.source_file().empty() ? "config" : c.source_file(); }

constexpr const char* kDetectorKey = "perception.detector";

}  // namespace

const KeyTable<PerceptionConfig>& PerceptionConfigKeys() {
  using P = PerceptionConfig;
  static const KeyTable<P> keys =
      KeyTable<P>("PerceptionConfig")
          .OneOf(kDetectorKey, &P::detector, {"gt", "noisy"},
                 "what the policies see: the GT semantic frame (gt) or the noisy detector model of perception.*; "
                 "metrics always use the ground truth")
          .Include(&P::model, perception::DetectorModelKeys())
          .TextList("perception.category_recall", &P::category_recall,
                    "noisy: per-category curves, e.g. ['plant: max_recall=0.6, area50_px=4000'] (unset keys: the "
                    "default curve)")
          .TextList("perception.confusion", &P::confusion,
                    "noisy: false-positive categories per source category, e.g. ['*: chair=1, bed=1', 'sofa: "
                    "chair=3']")
          .Require([](const ConfigValues& c) -> std::string {
            if (c.get<std::string>(kDetectorKey) == "gt") {
              // Every other key of this table is a parameter of the noisy model.
              for (const auto& entry : PerceptionConfigKeys().entries()) {
                const std::string& key = entry.key.path;
                if (key != kDetectorKey && c.Origin(key) != "default") {
                  return key + " (" + c.Origin(key) + ") has no effect with perception.detector = gt (" +
                         c.Origin(kDetectorKey) + "): set perception.detector: noisy";
                }
              }
              return "";
            }
            perception::DetectorModel m;
            Status s = ParseCategoryRecall(c.get<std::vector<std::string>>("perception.category_recall"), &m);
            if (!s.ok()) {
              return "perception.category_recall (" + c.Origin("perception.category_recall") + "): " + s.message();
            }
            auto rows = perception::ParseConfusionRows(c.get<std::vector<std::string>>("perception.confusion"));
            if (!rows.ok()) {
              return "perception.confusion (" + c.Origin("perception.confusion") + "): " + rows.status().message();
            }
            return "";
          });
  return keys;
}

bool DetectorEnabled(const ConfigTree& c) { return c.get<std::string>(kDetectorKey) != "gt"; }

Result<perception::DetectorModel> DetectorModelFromConfig(const ConfigTree& c) {
  PerceptionConfig p;
  PerceptionConfigKeys().Read(c, &p);
  perception::DetectorModel m = std::move(p.model);
  const std::string file = ConfigFileName(c);
  Status s = ParseCategoryRecall(p.category_recall, &m);
  if (!s.ok()) return s.With(file + ": perception.category_recall (" + c.Origin("perception.category_recall") + ")");
  auto rows = perception::ParseConfusionRows(p.confusion);
  if (!rows.ok()) return rows.status().With(file + ": perception.confusion (" + c.Origin("perception.confusion") + ")");
  m.confusion = *rows;
  s = ValidateDetectorModel(&m);
  if (!s.ok()) return s.With(file);
  return m;
}

}  // namespace bn
