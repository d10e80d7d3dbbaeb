#include "src/perception/detector.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string_view>

#include "src/core/rng.h"

namespace bn::perception {

namespace {

// Philox key tags: the detector's draws are independent of every other stream keyed by the same
// (seed, episode, step), e.g. the random policy's.
constexpr uint32_t kKeyTag0 = 0x64657465u, kKeyTag1 = 0x63746f72u;  // "detector"
constexpr uint32_t kFrameCounter = 0xFFFFFFFFu;                     // instance slot of the per-frame (dropout) draw
constexpr uint32_t kEpisodeCounter = 0xFFFFFFFFu;                   // step slot of the per-episode (confusion) draws
constexpr int32_t kDepthRowStride = 4;                              // rows sampled for an instance's mean depth
constexpr std::string_view kKeyPrefix = "perception.";              // a category_recall row's keys drop it

// A perception.* key as a category_recall row names it: "perception.max_recall" -> "max_recall".
std::string_view RowKey(std::string_view path) {
  return path.substr(0, kKeyPrefix.size()) == kKeyPrefix ? path.substr(kKeyPrefix.size()) : path;
}

std::array<uint32_t, 4> Draw(uint64_t seed, uint64_t episode_key, uint32_t step, uint32_t instance) {
  return Philox4x32({instance, step, static_cast<uint32_t>(episode_key), static_cast<uint32_t>(episode_key >> 32)},
                    {static_cast<uint32_t>(seed) ^ kKeyTag0, static_cast<uint32_t>(seed >> 32) ^ kKeyTag1});
}

// Uniform in (0, 1) from one word.
double Unit(uint32_t w) { return (static_cast<double>(w) + 0.5) * (1.0 / 4294967296.0); }

// One step of a two-state chain for state X with stationary probability pi and lag-1 autocorrelation rho
// in [0, 1): enter X with pi * (1 - rho), stay in it with pi + rho * (1 - pi). pi stays stationary for any
// rho, rho = 0 is an independent draw per frame, and a run of X lasts 1 / ((1 - pi) (1 - rho)) frames on
// average. `fresh` (not visible in the previous frame): draw from pi.
bool ChainStep(bool fresh, bool in_x, double pi, double rho, double u) {
  if (pi <= 0) return false;
  if (pi >= 1) return true;
  if (fresh) return u < pi;
  return in_x ? u < pi + rho * (1.0 - pi) : u < pi * (1.0 - rho);
}

bool Contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// "name: k=v, k=v" -> name and the pairs; false when malformed.
bool SplitRow(const std::string& row, std::string* name, std::vector<std::pair<std::string, std::string>>* pairs,
              std::string* why) {
  const size_t colon = row.find(':');
  if (colon == std::string::npos) {
    *why = "expected 'name: key=value, ...'";
    return false;
  }
  *name = Trim(row.substr(0, colon));
  if (name->empty()) {
    *why = "the name before ':' is empty";
    return false;
  }
  pairs->clear();
  std::string rest = row.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const size_t comma = rest.find(',', start);
    const std::string item = Trim(rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (!item.empty()) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos || Trim(item.substr(0, eq)).empty() || Trim(item.substr(eq + 1)).empty()) {
        *why = "'" + item + "' is not key=value";
        return false;
      }
      pairs->push_back({Trim(item.substr(0, eq)), Trim(item.substr(eq + 1))});
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (pairs->empty()) {
    *why = "no key=value after ':'";
    return false;
  }
  return true;
}

bool ParseNumber(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// A curve against the perception.* declarations, the key named as a category_recall row names it
// ("max_recall = 2 is out of range: must be in [0, 1]").
std::string CheckCurve(const RecallCurve& c) { return std::string(RowKey(RecallCurveKeys().Check(c))); }

// MorphLabels on a precomputed foreground image F (the label where it is foreground, else -1; overwritten)
// with scratch T of the same size. row_fg[y] != 0 where row y of F holds some foreground pixel.
void MorphForeground(int32_t radius, int32_t w, int32_t h, const uint8_t* row_fg, int32_t* F, int32_t* T, int32_t* L) {
  const int32_t r = std::abs(radius);
  if (radius > 0) {
    // Dilation: a background pixel takes the foreground label of the nearest row of its (2r+1)^2 square
    // that has one (up before down), within that row the nearest column (left before right). Every pass is
    // a plain loop over a row (shifted reads), so it vectorises; rows without foreground in reach are skipped.
    for (int32_t y = 0; y < h; ++y) {
      if (!row_fg[y]) continue;
      const int32_t* f = F + static_cast<size_t>(y) * w;
      int32_t* t = T + static_cast<size_t>(y) * w;
      std::copy(f, f + w, t);
      for (int32_t d = 1; d <= r; ++d) {
        for (int32_t x = 0; x < w; ++x) {
          const int32_t left = x - d >= 0 ? f[x - d] : -1;
          const int32_t right = x + d < w ? f[x + d] : -1;
          if (t[x] < 0) t[x] = left >= 0 ? left : right;
        }
      }
    }
    for (int32_t y = 0; y < h; ++y) {
      int32_t* row = L + static_cast<size_t>(y) * w;
      int32_t* f = F + static_cast<size_t>(y) * w;  // a taken pixel becomes >= 0 here, so farther rows skip it
      for (int32_t d = 0; d <= r; ++d) {
        for (int32_t sign : {-1, 1}) {
          if (d == 0 && sign == 1) continue;
          const int32_t yy = y + sign * d;
          if (yy < 0 || yy >= h || !row_fg[yy]) continue;  // T of a row without foreground is all -1
          const int32_t* t = T + static_cast<size_t>(yy) * w;
          for (int32_t x = 0; x < w; ++x) {
            if (f[x] < 0 && t[x] >= 0) {
              row[x] = t[x];
              f[x] = t[x];
            }
          }
        }
      }
    }
    return;
  }
  // Erosion: a foreground pixel keeps its label only when every pixel of its (2r+1)^2 square inside the
  // image has the same label (the image border does not erode); background pixels are left alone. T = the
  // label where the row window is uniform (else -1); then the column window of T must be uniform too.
  for (int32_t y = 0; y < h; ++y) {
    const int32_t* row = L + static_cast<size_t>(y) * w;
    int32_t* t = T + static_cast<size_t>(y) * w;
    int32_t a = 0;
    while (a < w) {
      int32_t b = a + 1;
      while (b < w && row[b] == row[a]) ++b;
      for (int32_t x = a; x < b; ++x) t[x] = ((a == 0 || x - r >= a) && (b == w || x + r < b)) ? row[a] : -1;
      a = b;
    }
  }
  for (int32_t y = 0; y < h; ++y) {
    int32_t* row = L + static_cast<size_t>(y) * w;
    const int32_t* f = F + static_cast<size_t>(y) * w;
    for (int32_t yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
      const int32_t* t = T + static_cast<size_t>(yy) * w;
      for (int32_t x = 0; x < w; ++x) {
        if (f[x] >= 0 && t[x] != f[x]) row[x] = -1;
      }
    }
  }
}

}  // namespace

double Recall(const RecallCurve& c, double area_px, double mean_depth_m) {
  const bool area_term = c.area50_px > 0, distance_term = c.distance_slope_per_m > 0;
  if (!area_term && !distance_term) return c.max_recall;
  double logit = 0;
  if (area_term) {
    if (area_px <= 0) return 0;
    logit += c.area_slope * std::log(area_px / c.area50_px);
  }
  if (distance_term) logit -= c.distance_slope_per_m * (mean_depth_m - c.distance_ref_m);
  return c.max_recall / (1.0 + std::exp(-logit));
}

bool DetectorModel::Identity() const {
  for (const RecallCurve& c : curves) {
    if (c.max_recall < 1 || c.area50_px > 0 || c.distance_slope_per_m > 0) return false;
  }
  const bool fp = !confusion.empty() && (fp_object_rate > 0 || fp_surface_rate > 0);
  return !fp && frame_dropout <= 0 && mask_radius_px == 0;
}

Status ValidateDetectorModel(DetectorModel* m) {
  if (m->curves.empty()) return InvalidArgument("detector model: no default recall curve");
  if (m->curve_categories.size() + 1 != m->curves.size()) {
    return InvalidArgument("detector model: curves and curve categories disagree in length");
  }
  if (m->curves.size() > std::numeric_limits<uint16_t>::max())
    return InvalidArgument("detector model: too many curves");
  if (std::string why = DetectorModelKeys().Check(*m); !why.empty()) return InvalidArgument("detector model: " + why);
  m->need_depth = m->curves[0].distance_slope_per_m > 0;
  for (size_t i = 1; i < m->curves.size(); ++i) {
    const std::string why = CheckCurve(m->curves[i]);
    if (!why.empty()) return InvalidArgument("detector model: recall of '" + m->curve_categories[i - 1] + "': " + why);
    m->need_depth = m->need_depth || m->curves[i].distance_slope_per_m > 0;
  }
  for (const ConfusionRow& r : m->confusion) {
    if (r.targets.empty() || r.targets.size() != r.weights.size()) {
      return InvalidArgument("detector model: confusion row '" + r.source + "' has no targets or mismatched weights");
    }
    double total = 0;
    for (double w : r.weights) {
      if (!(w >= 0) || !std::isfinite(w))
        return InvalidArgument("detector model: confusion row '" + r.source + "': weights must be >= 0");
      total += w;
    }
    if (!(total > 0)) return InvalidArgument("detector model: confusion row '" + r.source + "': weights sum to 0");
  }
  return Status::Ok();
}

Status ParseCategoryRecall(const std::vector<std::string>& rows, DetectorModel* m) {
  m->curves.resize(1);
  m->curve_categories.clear();
  for (size_t i = 0; i < rows.size(); ++i) {
    std::string name, why;
    std::vector<std::pair<std::string, std::string>> pairs;
    const std::string where = "entry " + std::to_string(i + 1) + " '" + rows[i] + "': ";
    if (!SplitRow(rows[i], &name, &pairs, &why)) return InvalidArgument(where + why);
    if (Contains(m->curve_categories, name)) return InvalidArgument(where + "category '" + name + "' has two rows");
    RecallCurve c = m->curves[0];
    const auto& curve_keys = RecallCurveKeys().entries();
    for (const auto& pair : pairs) {
      const std::string& key = pair.first;  // a named reference: C++17 lambdas cannot capture a structured binding
      const std::string& text = pair.second;
      auto entry =
          std::find_if(curve_keys.begin(), curve_keys.end(), [&](const auto& e) { return RowKey(e.key.path) == key; });
      if (entry == curve_keys.end()) {
        std::string names;
        for (const auto& e : curve_keys) names += (names.empty() ? "" : ", ") + std::string(RowKey(e.key.path));
        return InvalidArgument(where + "unknown key '" + key + "' (" + names + ")");
      }
      double v = 0;
      if (!ParseNumber(text, &v)) return InvalidArgument(where + "'" + text + "' is not a number");
      entry->read(ConfigValue(v), c);
    }
    if (std::string bad = CheckCurve(c); !bad.empty()) return InvalidArgument(where + bad);
    m->curve_categories.push_back(name);
    m->curves.push_back(c);
  }
  return Status::Ok();
}

Result<std::vector<ConfusionRow>> ParseConfusionRows(const std::vector<std::string>& rows) {
  std::vector<ConfusionRow> out;
  for (size_t i = 0; i < rows.size(); ++i) {
    std::string name, why;
    std::vector<std::pair<std::string, std::string>> pairs;
    const std::string where = "entry " + std::to_string(i + 1) + " '" + rows[i] + "': ";
    if (!SplitRow(rows[i], &name, &pairs, &why)) return InvalidArgument(where + why);
    for (const ConfusionRow& r : out) {
      if (r.source == name) return InvalidArgument(where + "source '" + name + "' has two rows");
    }
    ConfusionRow row;
    row.source = name;
    double total = 0;
    for (const auto& [target, text] : pairs) {
      double w = 0;
      if (!ParseNumber(text, &w) || w < 0) return InvalidArgument(where + "weight '" + text + "' is not a number >= 0");
      if (Contains(row.targets, target)) return InvalidArgument(where + "target '" + target + "' appears twice");
      row.targets.push_back(target);
      row.weights.push_back(w);
      total += w;
    }
    if (!(total > 0)) return InvalidArgument(where + "the weights sum to 0");
    out.push_back(std::move(row));
  }
  return out;
}

void BeginDetectorEpisode(const DetectorModel& m, uint64_t seed, uint64_t episode_key,
                          const std::vector<int32_t>& object_category, const std::vector<std::string>& names,
                          DetectorEpisode* e) {
  const int32_t n = static_cast<int32_t>(object_category.size());
  e->seed = seed;
  e->episode_key = episode_key;
  e->num_instances = n;
  e->category_names = names;
  e->false_positive_frames = e->dropout_frames = e->missed_instance_frames = 0;
  auto name_index = [&](const std::string& name) {
    auto it = std::find(e->category_names.begin(), e->category_names.end(), name);
    if (it != e->category_names.end()) return static_cast<int32_t>(it - e->category_names.begin());
    e->category_names.push_back(name);
    return static_cast<int32_t>(e->category_names.size() - 1);
  };
  // Confusion targets the scene lacks get names after the scene's, in table order (not in draw order).
  for (const ConfusionRow& r : m.confusion) {
    for (const std::string& t : r.targets) name_index(t);
  }
  // Per scene category: its curve, surface class and confusion row (resolved once, not per instance).
  const ConfusionRow* default_row = nullptr;
  for (const ConfusionRow& r : m.confusion) {
    if (r.source == "*") default_row = &r;
  }
  std::vector<uint16_t> category_curve(names.size(), 0);
  std::vector<uint8_t> category_surface(names.size(), 0);
  std::vector<const ConfusionRow*> category_row(names.size(), default_row);
  for (size_t c = 0; c < names.size(); ++c) {
    for (size_t k = 0; k < m.curve_categories.size(); ++k) {
      if (m.curve_categories[k] == names[c]) category_curve[c] = static_cast<uint16_t>(k + 1);
    }
    category_surface[c] = Contains(m.surface_categories, names[c]) ? 1 : 0;
    for (const ConfusionRow& r : m.confusion) {
      if (r.source == names[c]) category_row[c] = &r;
    }
  }
  e->curve.assign(static_cast<size_t>(n), 0);
  e->fp_class.assign(static_cast<size_t>(n), 0);
  e->label_category.assign(static_cast<size_t>(2 * n), -1);
  e->foreground.assign(static_cast<size_t>(2 * n), 1);
  e->track.assign(static_cast<size_t>(n), DetectorTrack{});
  const bool fp_possible = m.fp_object_rate > 0 || m.fp_surface_rate > 0;
  for (int32_t id = 0; id < n; ++id) {
    const int32_t c = object_category[static_cast<size_t>(id)];
    const bool known = c >= 0 && static_cast<size_t>(c) < names.size();
    e->label_category[static_cast<size_t>(id)] = known ? c : -1;
    if (known) e->curve[static_cast<size_t>(id)] = category_curve[static_cast<size_t>(c)];
    if (known && category_surface[static_cast<size_t>(c)]) e->foreground[static_cast<size_t>(id)] = 0;
    const ConfusionRow* row = known ? category_row[static_cast<size_t>(c)] : default_row;
    if (!fp_possible || !row) continue;
    // The instance's false-positive category: a weighted draw over the row's targets except its own.
    double total = 0;
    for (size_t t = 0; t < row->targets.size(); ++t) {
      if (!(known && row->targets[t] == names[static_cast<size_t>(c)])) total += row->weights[t];
    }
    if (!(total > 0)) continue;
    const double u = Unit(Draw(seed, episode_key, kEpisodeCounter, static_cast<uint32_t>(id))[0]) * total;
    double acc = 0;
    size_t pick = row->targets.size();
    for (size_t t = 0; t < row->targets.size(); ++t) {
      if (known && row->targets[t] == names[static_cast<size_t>(c)]) continue;
      acc += row->weights[t];
      pick = t;
      if (u < acc) break;
    }
    e->label_category[static_cast<size_t>(n + id)] = name_index(row->targets[pick]);  // already present
    const bool surface = known && category_surface[static_cast<size_t>(c)];
    e->fp_class[static_cast<size_t>(id)] = surface ? 2 : 1;
  }
}

void DetectFrame(const DetectorModel& m, const DetectorFrame& f, int32_t step, DetectorEpisode* e, DetectorScratch* s,
                 int32_t* out, DetectFrameStats* stats) {
  const uint32_t n = static_cast<uint32_t>(e->num_instances);
  const size_t pixels = static_cast<size_t>(f.width) * static_cast<size_t>(f.height);
  if (s->area_px.size() < n) s->area_px.resize(n, 0);
  // The tables have a sentinel entry n (-1) for every id outside the object table, so pass 2 is a plain
  // gather that vectorises.
  s->lut.resize(n + 1);
  s->lut[n] = -1;
  const bool depth = m.need_depth && f.depth_m;
  if (depth && s->depth_sum.size() < n) {
    s->depth_sum.resize(n, 0);
    s->depth_px.resize(n, 0);
  }
  // Pass 1: the frame's runs of equal ids (row by row; pass 2 fills them), each instance's area, and its
  // depth on every kDepthRowStride-th row (a mean depth needs no more; summing every pixel would cost more
  // than the rest of the frame).
  s->visible.clear();
  s->runs.clear();
  for (int32_t y = 0; y < f.height; ++y) {
    const int32_t* ids = f.gt_ids + static_cast<size_t>(y) * f.width;
    const size_t row_begin = s->runs.size();
    int32_t x = 0;
    while (x < f.width) {
      const int32_t id = ids[x];
      const int32_t start = x;
      while (x < f.width && ids[x] == id) ++x;
      s->runs.push_back({id, x - start});
      if (static_cast<uint32_t>(id) < n) {
        if (s->area_px[static_cast<size_t>(id)] == 0) s->visible.push_back(id);
        s->area_px[static_cast<size_t>(id)] += x - start;
      }
    }
    if (!depth || y % kDepthRowStride != 0) continue;
    const float* d = f.depth_m + static_cast<size_t>(y) * f.width;
    int32_t pos = 0;
    for (size_t r = row_begin; r < s->runs.size(); ++r) {
      const DetectorScratch::Run run = s->runs[r];
      if (static_cast<uint32_t>(run.id) < n) {
        float sum = 0;
        int32_t valid = 0;
        for (int32_t k = pos; k < pos + run.length; ++k) {
          valid += d[k] > 0;
          sum += d[k] > 0 ? d[k] : 0.0f;
        }
        s->depth_sum[static_cast<size_t>(run.id)] += sum;
        s->depth_px[static_cast<size_t>(run.id)] += valid;
      }
      pos += run.length;
    }
  }

  // Per visible instance: advance its chains with this frame's draws and pick its label.
  DetectFrameStats st;
  const bool dropout = m.frame_dropout > 0 && Unit(Draw(e->seed, e->episode_key, static_cast<uint32_t>(step),
                                                        kFrameCounter)[0]) < m.frame_dropout;
  bool any_fp = false, any_change = false;
  for (int32_t id : s->visible) {
    const size_t i = static_cast<size_t>(id);
    const int32_t area = s->area_px[i];
    // No depth sample (an instance under 4 rows tall, or all invalid): the curve's reference depth (neutral).
    const RecallCurve& curve = m.curves[e->curve[i]];
    const double mean_depth = depth && s->depth_px[i] > 0 ? s->depth_sum[i] / s->depth_px[i] : curve.distance_ref_m;
    const auto words = Draw(e->seed, e->episode_key, static_cast<uint32_t>(step), static_cast<uint32_t>(id));
    DetectorTrack& t = e->track[i];
    const bool fresh = t.last_step < 0 || t.last_step != step - 1;
    const double recall = Recall(curve, area, mean_depth);
    const bool missed = ChainStep(fresh, t.missed, 1.0 - recall, m.miss_persistence, Unit(words[0]));
    double fp_rate = 0;
    if (e->fp_class[i] != 0 && area >= m.fp_min_area_px)
      fp_rate = e->fp_class[i] == 2 ? m.fp_surface_rate : m.fp_object_rate;
    const bool fp = ChainStep(fresh, t.false_positive, fp_rate, m.fp_persistence, Unit(words[1]));
    t.last_step = step;
    t.missed = missed ? 1 : 0;
    t.false_positive = fp ? 1 : 0;
    int32_t label = id;
    if (fp) {
      label = static_cast<int32_t>(n) + id;
    } else if (missed) {
      label = -1;
    }
    if (dropout) label = -1;
    s->lut[i] = label;
    any_change = any_change || label != id;
    ++st.visible;
    if (missed) ++st.missed;
    if (!dropout) {
      if (fp) {
        ++st.false_positives;
        any_fp = true;
      } else if (!missed) {
        ++st.detected;
      }
    }
  }
  st.dropout = dropout;
  e->missed_instance_frames += st.missed;
  if (dropout) ++e->dropout_frames;
  if (any_fp && !dropout) ++e->false_positive_frames;

  // Pass 2: each run filled with its label (ids outside the object table become -1); with mask morphology
  // also the foreground image (the label where it is a foreground label, else -1).
  const bool morph = !dropout && m.mask_radius_px != 0;
  int32_t* lut = s->lut.data();
  if (!any_change) {
    for (int32_t id : s->visible) lut[id] = id;
  }
  if (dropout) {
    std::fill(out, out + pixels, -1);
  } else {
    int32_t* F = nullptr;
    int32_t* fg_lut = nullptr;
    if (morph) {
      s->morph.resize(2 * pixels);
      F = s->morph.data();
      s->fg_lut.resize(n + 1);
      fg_lut = s->fg_lut.data();
      fg_lut[n] = -1;
      for (int32_t id : s->visible)
        fg_lut[id] = lut[id] >= 0 && e->foreground[static_cast<size_t>(lut[id])] ? lut[id] : -1;
    }
    if (morph) s->row_fg.assign(static_cast<size_t>(f.height), 0);
    size_t pos = 0;
    for (const DetectorScratch::Run& run : s->runs) {
      const uint32_t id = std::min(static_cast<uint32_t>(run.id), n);
      std::fill_n(out + pos, run.length, lut[id]);
      if (morph) {
        std::fill_n(F + pos, run.length, fg_lut[id]);
        if (fg_lut[id] >= 0) s->row_fg[pos / static_cast<size_t>(f.width)] = 1;
      }
      pos += static_cast<size_t>(run.length);
    }
    if (morph) MorphForeground(m.mask_radius_px, f.width, f.height, s->row_fg.data(), F, F + pixels, out);
  }
  for (int32_t id : s->visible) {
    s->area_px[static_cast<size_t>(id)] = 0;
    if (depth) {
      s->depth_sum[static_cast<size_t>(id)] = 0;
      s->depth_px[static_cast<size_t>(id)] = 0;
    }
  }
  if (stats) *stats = st;
}

void MorphLabels(int32_t radius, int32_t w, int32_t h, const uint8_t* foreground, int32_t num_labels, int32_t* L,
                 std::vector<int32_t>* scratch) {
  if (radius == 0 || w <= 0 || h <= 0) return;
  const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
  scratch->resize(2 * pixels);
  int32_t* F = scratch->data();
  std::vector<uint8_t> row_fg(static_cast<size_t>(h), 0);
  for (size_t p = 0; p < pixels; ++p) {
    F[p] = L[p] >= 0 && L[p] < num_labels && foreground[L[p]] ? L[p] : -1;
    if (F[p] >= 0) row_fg[p / static_cast<size_t>(w)] = 1;
  }
  MorphForeground(radius, w, h, row_fg.data(), F, F + pixels, L);
}

}  // namespace bn::perception
