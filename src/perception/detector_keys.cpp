#include "src/core/config_keys.h"
#include "src/perception/detector.h"

namespace bn::perception {

const KeyTable<RecallCurve>& RecallCurveKeys() {
  using C = RecallCurve;
  static const KeyTable<C> keys =
      KeyTable<C>("RecallCurve")
          .Number("perception.max_recall", &C::max_recall, ConfigRange::Closed(0, 1),
                  "noisy: recall plateau for large, near instances")
          .Number("perception.area50_px", &C::area50_px, ConfigRange::Closed(0, 1e8),
                  "noisy: instance pixel area at which recall is max_recall/2 (0 = recall does not depend on area)")
          .Number("perception.area_slope", &C::area_slope, ConfigRange::OpenClosed(0, 100),
                  "noisy: logistic slope per e-fold of area")
          .Number("perception.distance_slope_per_m", &C::distance_slope_per_m, ConfigRange::Closed(0, 100),
                  "noisy: recall logit lost per metre of the instance's mean depth beyond distance_ref_m (0 = off)")
          .Number("perception.distance_ref_m", &C::distance_ref_m, ConfigRange::Closed(0, 1000),
                  "noisy: depth where the distance term is 0");
  return keys;
}

const KeyTable<DetectorModel>& DetectorModelKeys() {
  using M = DetectorModel;
  // ValidateDetectorModel checks that the default curve exists before the table reads it.
  auto default_curve = [](auto& m) -> auto& { return m.curves[0]; };
  static const KeyTable<M> keys =
      KeyTable<M>("DetectorModel")
          .Include(default_curve, RecallCurveKeys())
          .Number("perception.miss_persistence", &M::miss_persistence, ConfigRange::ClosedOpen(0, 1),
                  "noisy: lag-1 autocorrelation of an instance's misses (0 = independent frames; a miss run lasts "
                  "1/(recall*(1-p)) frames)")
          .Number("perception.frame_dropout", &M::frame_dropout, ConfigRange::Closed(0, 1),
                  "noisy: probability that a frame has no detections")
          .Number("perception.fp_object_rate", &M::fp_object_rate, ConfigRange::Closed(0, 1),
                  "noisy: probability that a visible object's region is labelled as another category (needs "
                  "perception.confusion)")
          .Number("perception.fp_surface_rate", &M::fp_surface_rate, ConfigRange::Closed(0, 1),
                  "noisy: the same for surface categories (near-image-wide false positives)")
          .Number("perception.fp_persistence", &M::fp_persistence, ConfigRange::ClosedOpen(0, 1),
                  "noisy: lag-1 autocorrelation of false positives")
          .Number("perception.fp_min_area_px", &M::fp_min_area_px, ConfigRange::Closed(0, 100000000),
                  "noisy: smaller regions are never relabelled")
          .TextList("perception.surface_categories", &M::surface_categories, "noisy: categories with the surface rate")
          .Number("perception.mask_radius_px", &M::mask_radius_px, ConfigRange::Closed(-32, 32),
                  "noisy: dilate (> 0) or erode (< 0) detected masks");
  return keys;
}

}  // namespace bn::perception
