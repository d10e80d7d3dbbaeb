#include "src/eval/perception_setup.h"

#include <string>

#include "src/eval/config.h"

namespace bn {

namespace {

std::string ConfigFileName(const ConfigTree& c) { return c.source_file().empty() ? "config" : c.source_file(); }

// The noisy model's keys: with perception.detector = gt each must keep its default.
const char* const kModelKeys[] = {
    "perception.max_recall",       "perception.area50_px",       "perception.area_slope",
    "perception.distance_slope_per_m", "perception.distance_ref_m", "perception.category_recall",
    "perception.miss_persistence", "perception.frame_dropout",   "perception.fp_object_rate",
    "perception.fp_surface_rate",  "perception.fp_persistence",  "perception.fp_min_area_px",
    "perception.surface_categories", "perception.confusion",      "perception.mask_radius_px"};

}  // namespace

void AddPerceptionConfigKeys(ConfigSchema& s) {
  s.Enum("perception.detector", "gt", {"gt", "noisy"},
         "what the policies see: the GT semantic frame (gt) or the noisy detector model of perception.*; "
         "metrics always use the ground truth");
  s.Double("perception.max_recall", 1.0, ConfigRange::Closed(0, 1), "noisy: recall plateau for large, near instances");
  s.Double("perception.area50_px", 0, ConfigRange::Closed(0, 1e8),
           "noisy: instance pixel area at which recall is max_recall/2 (0 = recall does not depend on area)");
  s.Double("perception.area_slope", 2.0, ConfigRange::OpenClosed(0, 100), "noisy: logistic slope per e-fold of area");
  s.Double("perception.distance_slope_per_m", 0, ConfigRange::Closed(0, 100),
           "noisy: recall logit lost per metre of the instance's mean depth beyond distance_ref_m (0 = off)");
  s.Double("perception.distance_ref_m", 0, ConfigRange::Closed(0, 1000), "noisy: depth where the distance term is 0");
  s.StringList("perception.category_recall", {},
               "noisy: per-category curves, e.g. ['plant: max_recall=0.6, area50_px=4000'] (unset keys: the default curve)");
  s.Double("perception.miss_persistence", 0, ConfigRange::ClosedOpen(0, 1),
           "noisy: lag-1 autocorrelation of an instance's misses (0 = independent frames; a miss run lasts "
           "1/(recall*(1-p)) frames)");
  s.Double("perception.frame_dropout", 0, ConfigRange::Closed(0, 1), "noisy: probability that a frame has no detections");
  s.Double("perception.fp_object_rate", 0, ConfigRange::Closed(0, 1),
           "noisy: probability that a visible object's region is labelled as another category (needs perception.confusion)");
  s.Double("perception.fp_surface_rate", 0, ConfigRange::Closed(0, 1),
           "noisy: the same for surface categories (near-image-wide false positives)");
  s.Double("perception.fp_persistence", 0, ConfigRange::ClosedOpen(0, 1), "noisy: lag-1 autocorrelation of false positives");
  s.Int("perception.fp_min_area_px", 0, ConfigRange::Closed(0, 100000000), "noisy: smaller regions are never relabelled");
  s.StringList("perception.surface_categories", {"wall", "floor", "ceiling"}, "noisy: categories with the surface rate");
  s.StringList("perception.confusion", {},
               "noisy: false-positive categories per source category, e.g. ['*: chair=1, bed=1', 'sofa: chair=3']");
  s.Int("perception.mask_radius_px", 0, ConfigRange::Closed(-32, 32), "noisy: dilate (> 0) or erode (< 0) detected masks");
  s.Check([](const ConfigTree& c) -> std::string {
    if (c.get<std::string>("perception.detector") == "gt") {
      for (const char* key : kModelKeys) {
        if (c.Origin(key) != "default") {
          return std::string(key) + " (" + c.Origin(key) + ") has no effect with perception.detector = gt (" +
                 c.Origin("perception.detector") + "): set perception.detector: noisy";
        }
      }
      return "";
    }
    perception::DetectorModel m;
    Status s = ParseCategoryRecall(c.get<std::vector<std::string>>("perception.category_recall"), &m);
    if (!s.ok()) return "perception.category_recall (" + c.Origin("perception.category_recall") + "): " + s.message();
    auto rows = perception::ParseConfusionRows(c.get<std::vector<std::string>>("perception.confusion"));
    if (!rows.ok()) return "perception.confusion (" + c.Origin("perception.confusion") + "): " + rows.status().message();
    return "";
  });
}

bool DetectorEnabled(const ConfigTree& c) { return c.get<std::string>("perception.detector") != "gt"; }

Result<perception::DetectorModel> DetectorModelFromConfig(const ConfigTree& c) {
  perception::DetectorModel m;
  perception::RecallCurve& base = m.curves[0];
  base.max_recall = c.get<double>("perception.max_recall");
  base.area50_px = c.get<double>("perception.area50_px");
  base.area_slope = c.get<double>("perception.area_slope");
  base.distance_slope_per_m = c.get<double>("perception.distance_slope_per_m");
  base.distance_ref_m = c.get<double>("perception.distance_ref_m");
  const std::string file = ConfigFileName(c);
  Status s = ParseCategoryRecall(c.get<std::vector<std::string>>("perception.category_recall"), &m);
  if (!s.ok()) return s.With(file + ": perception.category_recall (" + c.Origin("perception.category_recall") + ")");
  auto rows = perception::ParseConfusionRows(c.get<std::vector<std::string>>("perception.confusion"));
  if (!rows.ok()) return rows.status().With(file + ": perception.confusion (" + c.Origin("perception.confusion") + ")");
  m.confusion = *rows;
  m.miss_persistence = c.get<double>("perception.miss_persistence");
  m.frame_dropout = c.get<double>("perception.frame_dropout");
  m.fp_object_rate = c.get<double>("perception.fp_object_rate");
  m.fp_surface_rate = c.get<double>("perception.fp_surface_rate");
  m.fp_persistence = c.get<double>("perception.fp_persistence");
  m.fp_min_area_px = c.get<int32_t>("perception.fp_min_area_px");
  m.surface_categories = c.get<std::vector<std::string>>("perception.surface_categories");
  m.mask_radius_px = c.get<int32_t>("perception.mask_radius_px");
  s = ValidateDetectorModel(&m);
  if (!s.ok()) return s.With(file);
  return m;
}

}  // namespace bn
