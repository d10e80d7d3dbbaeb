#pragma once
// A detector model between the ground-truth semantic sensor and the policies (issue 14, paper §5 and
// Appendix A). No detector runs here: the model turns the GT instance frame into the frame a detector would
// have produced, with the failure modes the paper shows for GLEE and ordinary ones:
//
//   * per-instance recall, a logistic function of the instance's pixel area (and optionally its mean depth),
//     with per-category curves;
//   * misses that persist: a two-state Markov chain per instance whose stationary miss probability is
//     1 - recall and whose lag-1 autocorrelation is `miss_persistence` (a miss run lasts
//     1 / (recall * (1 - miss_persistence)) frames on average; 0 = an independent draw per frame);
//   * whole-frame dropout (no detections at all);
//   * false positives: the visible region of another instance (or of a surface such as a wall: the
//     near-image-wide ones) labelled as a category drawn once per (episode, instance) from a confusion
//     table, again as a two-state chain (stationary rate, autocorrelation `fp_persistence`);
//   * mask dilation (> 0) or erosion (< 0) by a pixel radius.
//
// Labels of the detected frame: -1 nothing; id in [0, n) the real instance id (the detector got it right);
// n + id a false positive on instance id's region. A false positive keeps one label for the whole episode,
// so a policy's object memory sees a persistent hallucination as one (wrong) object, as the seed's entity
// merging would. `DetectorEpisode::label_category` gives every label's category.
//
// Every draw comes from Philox keyed by (seed, episode key, step, instance): results do not depend on
// threads, batch size or episode order. The caller owns all state (DetectorEpisode per slot) and scratch;
// nothing here is shared or global. Depends on src/core only.
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/config_keys.h"
#include "src/core/status.h"

namespace bn::perception {

// Recall of one instance in one frame:
//   logit  = area_slope * ln(area_px / area50_px) - distance_slope_per_m * (mean_depth_m - distance_ref_m)
//   recall = max_recall * sigmoid(logit)
// The area term is left out when area50_px == 0 and the distance term when distance_slope_per_m == 0; with
// both out, recall = max_recall exactly (so max_recall 1 never misses).
struct RecallCurve {
  double max_recall = 1.0;          // plateau for large, near instances, [0, 1]
  double area50_px = 0;             // area (pixels, at the sensor's resolution) where recall is max_recall / 2
  double area_slope = 2.0;          // logit per e-fold of area
  double distance_slope_per_m = 0;  // logit lost per metre of mean depth beyond distance_ref_m
  double distance_ref_m = 0;
};

double Recall(const RecallCurve& curve, double area_px, double mean_depth_m);

// One row of the confusion table: a false positive on an instance of category `source` ("*" = any category
// without its own row) gets one of `targets` with probability proportional to `weights`; the source's own
// category is never drawn.
struct ConfusionRow {
  std::string source;
  std::vector<std::string> targets;
  std::vector<double> weights;
};

struct DetectorModel {
  std::vector<RecallCurve> curves{RecallCurve{}};  // [0] every category without an override
  std::vector<std::string> curve_categories;       // curves[i + 1] applies to curve_categories[i]
  double miss_persistence = 0;  // lag-1 autocorrelation of an instance's misses, [0, 1) (0 = independent frames)
  double frame_dropout = 0;     // probability that a frame has no detections at all
  double fp_object_rate = 0;    // stationary probability that a visible object's region is a false positive
  double fp_surface_rate = 0;   // the same for surface categories (near-image-wide false positives)
  double fp_persistence = 0;    // lag-1 autocorrelation of an instance's false positives, [0, 1)
  int32_t fp_min_area_px = 0;   // regions smaller than this are never relabelled
  std::vector<std::string> surface_categories = {"wall", "floor", "ceiling"};
  std::vector<ConfusionRow> confusion;  // empty: no false positives whatever the rates
  int32_t mask_radius_px = 0;           // > 0 dilates every detected mask, < 0 erodes it (square neighbourhood)
  bool need_depth = false;              // set by Validate: some curve uses the distance term

  // True when the model can never change a frame: the detected frame equals the GT one (ids outside the
  // object table become -1).
  bool Identity() const;
};

// The perception.* keys of the model, declared once (detector_keys.cpp): the config loader, the schema, the
// key reference and ValidateDetectorModel read these ranges. RecallCurveKeys declares the default curve's
// perception.max_recall ... distance_ref_m; a category_recall row names the same keys without "perception.".
// DetectorModelKeys holds curves[0] to them, plus the persistence, dropout, false-positive and mask keys.
const KeyTable<RecallCurve>& RecallCurveKeys();
const KeyTable<DetectorModel>& DetectorModelKeys();

// Checks ranges (the key tables above) and table shapes once, at load; DetectFrame trusts a validated model.
// Sets need_depth.
Status ValidateDetectorModel(DetectorModel* model);

// Parsers for the config's string-list forms (errors say which entry is wrong):
//   category recall rows: "plant: max_recall=0.6, area50_px=4000"  (keys of RecallCurve; unset keys keep
//                         the default curve's value)
//   confusion rows:       "*: chair=1, bed=1, sofa=0.5"  or  "sofa: chair=3, bed=1"
Status ParseCategoryRecall(const std::vector<std::string>& rows, DetectorModel* model);
Result<std::vector<ConfusionRow>> ParseConfusionRows(const std::vector<std::string>& rows);

// Per-instance Markov state; last_step = -1 until the instance is first visible.
struct DetectorTrack {
  int32_t last_step = -1;      // the last step the instance was visible (had GT pixels)
  uint8_t missed = 0;          // the miss chain's state at last_step
  uint8_t false_positive = 0;  // the false-positive chain's state at last_step
};

// What the detector knows of one episode, built by BeginDetectorEpisode at reset and owned by the caller.
struct DetectorEpisode {
  uint64_t seed = 0, episode_key = 0;
  int32_t num_instances = 0;                // n: the scene's object table size
  std::vector<uint16_t> curve;              // [n] index into DetectorModel::curves
  std::vector<uint8_t> fp_class;            // [n] 0 never a false positive, 1 object rate, 2 surface rate
  std::vector<int32_t> label_category;      // [2n] label -> index into category_names, -1 none
  std::vector<uint8_t> foreground;          // [2n] 1 for labels the mask morphology grows or shrinks (every
                                            // false positive, every true label except surface categories)
  std::vector<std::string> category_names;  // the scene's names, then confusion targets the scene lacks
  std::vector<DetectorTrack> track;         // [n]
  int64_t false_positive_frames = 0;        // frames with at least one false-positive label
  int64_t dropout_frames = 0;
  int64_t missed_instance_frames = 0;  // (instance, frame) pairs visible but not detected

  bool IsFalseLabel(int32_t label) const { return label >= num_instances && label < 2 * num_instances; }
};

// object_category: [n] scene instance id -> index into category_names (-1 none), as SceneResources holds it.
// Draws each instance's false-positive category from the confusion table (keyed by the episode), resolves
// curves and surface classes by category name, and clears the tracks. Reuses `episode`'s buffers.
void BeginDetectorEpisode(const DetectorModel& model, uint64_t seed, uint64_t episode_key,
                          const std::vector<int32_t>& object_category, const std::vector<std::string>& category_names,
                          DetectorEpisode* episode);

struct DetectorFrame {
  const int32_t* gt_ids = nullptr;  // [H][W] GT instance id, -1 none
  const float* depth_m = nullptr;   // [H][W] metres, 0 invalid; read only when the model's need_depth (every
                                    // 4th row: an instance's mean depth is that of its valid pixels there)
  int32_t width = 0, height = 0;
};

struct DetectFrameStats {
  int32_t visible = 0, detected = 0, missed = 0, false_positives = 0;
  bool dropout = false;
};

// Per-thread scratch (grows on first use).
struct DetectorScratch {
  std::vector<int32_t> area_px;   // [n] this frame's GT pixels per instance
  std::vector<double> depth_sum;  // [n] valid depth sum per instance on the sampled rows (need_depth only)
  std::vector<int32_t> depth_px;  // [n] valid depth pixels per instance on the sampled rows
  std::vector<int32_t> lut;       // [n + 1] GT id -> detected label ([n] = -1 for ids outside the table)
  std::vector<int32_t> fg_lut;    // [n + 1] GT id -> detected label where it is foreground, else -1
  std::vector<int32_t> visible;   // ids with area > 0
  struct Run {
    int32_t id, length;  // a row's run of equal GT ids, in image order
  };
  std::vector<Run> runs;
  std::vector<int32_t> morph;   // [2][H][W] foreground and row-pass images of the mask morphology
  std::vector<uint8_t> row_fg;  // [H] rows with a foreground pixel
};

// One frame at `step` (the episode's step count when the frame was rendered; 0 after reset): writes the
// detected labels into out_labels [H][W] and advances the episode's tracks. out_labels must not alias gt_ids.
void DetectFrame(const DetectorModel& model, const DetectorFrame& frame, int32_t step, DetectorEpisode* episode,
                 DetectorScratch* scratch, int32_t* out_labels, DetectFrameStats* stats = nullptr);

// The dilation / erosion step alone (exposed for tests): labels [H][W] in place. Foreground labels are those
// with foreground[label] != 0 (label in [0, num_labels)); everything else (-1, true detections of surfaces)
// is background. Dilation (radius > 0) gives a background pixel the foreground label of the nearest row of
// its (2r+1)^2 square that has one (up before down), in that row the nearest column (left before right);
// erosion (radius < 0) clears (-1) a foreground pixel unless its whole square inside the image has its label.
void MorphLabels(int32_t radius_px, int32_t width, int32_t height, const uint8_t* foreground, int32_t num_labels,
                 int32_t* labels, std::vector<int32_t>* scratch);

}  // namespace bn::perception
