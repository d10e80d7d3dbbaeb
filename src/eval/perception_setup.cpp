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
  using perception::RecallCurve;
  static const KeyTable<P> keys =
      KeyTable<P>("PerceptionConfig")
          .OneOf(kDetectorKey, &P::detector, {"gt", "noisy"},
                 "what the policies see: the GT semantic frame (gt) or the noisy detector model of perception.*; "
                 "metrics always use the ground truth")
          .Number("perception.max_recall", Nested(&P::curve, &RecallCurve::max_recall), ConfigRange::Closed(0, 1),
                  "noisy: recall plateau for large, near instances")
          .Number("perception.area50_px", Nested(&P::curve, &RecallCurve::area50_px), ConfigRange::Closed(0, 1e8),
                  "noisy: instance pixel area at which recall is max_recall/2 (0 = recall does not depend on area)")
          .Number("perception.area_slope", Nested(&P::curve, &RecallCurve::area_slope), ConfigRange::OpenClosed(0, 100),
                  "noisy: logistic slope per e-fold of area")
          .Number("perception.distance_slope_per_m", Nested(&P::curve, &RecallCurve::distance_slope_per_m),
                  ConfigRange::Closed(0, 100),
                  "noisy: recall logit lost per metre of the instance's mean depth beyond distance_ref_m (0 = off)")
          .Number("perception.distance_ref_m", Nested(&P::curve, &RecallCurve::distance_ref_m),
                  ConfigRange::Closed(0, 1000), "noisy: depth where the distance term is 0")
          .TextList("perception.category_recall", &P::category_recall,
                    "noisy: per-category curves, e.g. ['plant: max_recall=0.6, area50_px=4000'] (unset keys: the "
                    "default curve)")
          .Number("perception.miss_persistence", &P::miss_persistence, ConfigRange::ClosedOpen(0, 1),
                  "noisy: lag-1 autocorrelation of an instance's misses (0 = independent frames; a miss run lasts "
                  "1/(recall*(1-p)) frames)")
          .Number("perception.frame_dropout", &P::frame_dropout, ConfigRange::Closed(0, 1),
                  "noisy: probability that a frame has no detections")
          .Number("perception.fp_object_rate", &P::fp_object_rate, ConfigRange::Closed(0, 1),
                  "noisy: probability that a visible object's region is labelled as another category (needs "
                  "perception.confusion)")
          .Number("perception.fp_surface_rate", &P::fp_surface_rate, ConfigRange::Closed(0, 1),
                  "noisy: the same for surface categories (near-image-wide false positives)")
          .Number("perception.fp_persistence", &P::fp_persistence, ConfigRange::ClosedOpen(0, 1),
                  "noisy: lag-1 autocorrelation of false positives")
          .Number("perception.fp_min_area_px", &P::fp_min_area_px, ConfigRange::Closed(0, 100000000),
                  "noisy: smaller regions are never relabelled")
          .TextList("perception.surface_categories", &P::surface_categories, "noisy: categories with the surface rate")
          .TextList("perception.confusion", &P::confusion,
                    "noisy: false-positive categories per source category, e.g. ['*: chair=1, bed=1', 'sofa: "
                    "chair=3']")
          .Number("perception.mask_radius_px", &P::mask_radius_px, ConfigRange::Closed(-32, 32),
                  "noisy: dilate (> 0) or erode (< 0) detected masks")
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
  perception::DetectorModel m;
  m.curves[0] = p.curve;
  const std::string file = ConfigFileName(c);
  Status s = ParseCategoryRecall(p.category_recall, &m);
  if (!s.ok()) return s.With(file + ": perception.category_recall (" + c.Origin("perception.category_recall") + ")");
  auto rows = perception::ParseConfusionRows(p.confusion);
  if (!rows.ok()) return rows.status().With(file + ": perception.confusion (" + c.Origin("perception.confusion") + ")");
  m.confusion = *rows;
  m.miss_persistence = p.miss_persistence;
  m.frame_dropout = p.frame_dropout;
  m.fp_object_rate = p.fp_object_rate;
  m.fp_surface_rate = p.fp_surface_rate;
  m.fp_persistence = p.fp_persistence;
  m.fp_min_area_px = p.fp_min_area_px;
  m.surface_categories = p.surface_categories;
  m.mask_radius_px = p.mask_radius_px;
  s = ValidateDetectorModel(&m);
  if (!s.ok()) return s.With(file);
  return m;
}

}  // namespace bn
