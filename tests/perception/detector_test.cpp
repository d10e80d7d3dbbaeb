#include "src/perception/detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bn::perception {
namespace {

// A frame of axis-aligned rectangles, one per instance (background -1).
struct Frame {
  int32_t w = 0, h = 0;
  std::vector<int32_t> ids;
  std::vector<float> depth;
  Frame(int32_t width, int32_t height)
      : w(width),
        h(height),
        ids(static_cast<size_t>(width * height), -1),
        depth(static_cast<size_t>(width * height), 2.0f) {}
  void Rect(int32_t id, int32_t x0, int32_t y0, int32_t rw, int32_t rh, float d = 2.0f) {
    for (int32_t y = y0; y < y0 + rh; ++y) {
      for (int32_t x = x0; x < x0 + rw; ++x) {
        ids[static_cast<size_t>(y * w + x)] = id;
        depth[static_cast<size_t>(y * w + x)] = d;
      }
    }
  }
  DetectorFrame View() const { return {ids.data(), depth.data(), w, h}; }
};

// Random blocky labels (runs of ids, -1 and out-of-range ids included), the shape of a semantic frame.
std::vector<int32_t> BlockyLabels(int32_t w, int32_t h, int32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<int32_t> out(static_cast<size_t>(w * h));
  for (int32_t by = 0; by < h; by += 4) {
    for (int32_t bx = 0; bx < w; bx += 3) {
      const int32_t v = static_cast<int32_t>(rng() % static_cast<uint32_t>(n + 3)) - 1;  // -1 .. n+1
      for (int32_t y = by; y < std::min(h, by + 4); ++y) {
        for (int32_t x = bx; x < std::min(w, bx + 3); ++x) out[static_cast<size_t>(y * w + x)] = v;
      }
    }
  }
  return out;
}

DetectorModel Validated(DetectorModel m) {
  EXPECT_TRUE(ValidateDetectorModel(&m).ok());
  return m;
}

TEST(Detector, DefaultModelIsIdentity) {
  DetectorModel m = Validated(DetectorModel{});
  EXPECT_TRUE(m.Identity());
  const int32_t w = 37, h = 23, n = 9;
  std::vector<int32_t> category(n, 0);
  DetectorEpisode e;
  BeginDetectorEpisode(m, 1, 2, category, {"chair"}, &e);
  DetectorScratch s;
  for (int step = 0; step < 5; ++step) {
    const std::vector<int32_t> in = BlockyLabels(w, h, n, 10 + step);
    std::vector<int32_t> out(in.size(), 7);
    std::vector<float> depth(in.size(), 1.0f);
    DetectFrameStats st;
    DetectFrame(m, {in.data(), depth.data(), w, h}, step, &e, &s, out.data(), &st);
    for (size_t p = 0; p < in.size(); ++p) ASSERT_EQ(out[p], (in[p] >= 0 && in[p] < n) ? in[p] : -1) << p;
    EXPECT_EQ(st.missed, 0);
    EXPECT_EQ(st.false_positives, 0);
    EXPECT_EQ(st.detected, st.visible);
  }
}

TEST(Detector, RecallCurveShape) {
  RecallCurve c;
  c.max_recall = 0.8;
  c.area50_px = 1000;
  c.area_slope = 2;
  EXPECT_NEAR(Recall(c, 1000, 0), 0.4, 1e-12);
  EXPECT_NEAR(Recall(c, 1000 * std::exp(1.0), 0), 0.8 / (1 + std::exp(-2.0)), 1e-12);
  EXPECT_EQ(Recall(c, 0, 0), 0);
  c.area50_px = 0;
  EXPECT_EQ(Recall(c, 5, 0), 0.8);
  c.distance_slope_per_m = 1;
  c.distance_ref_m = 2;
  EXPECT_NEAR(Recall(c, 5, 2), 0.4, 1e-12);
  EXPECT_LT(Recall(c, 5, 4), Recall(c, 5, 1));
}

// Measured recall per area over many frames and instances vs the configured curve, within 4 binomial
// standard deviations; with persistence the marginal recall is the same and miss runs are longer.
void CheckRecallVsArea(double persistence) {
  DetectorModel m;
  m.curves[0].max_recall = 0.9;
  m.curves[0].area50_px = 400;
  m.curves[0].area_slope = 1.5;
  m.miss_persistence = persistence;
  m = Validated(m);
  const int32_t sides[] = {8, 14, 20, 28, 40};  // areas 64 .. 1600 px
  const int32_t per_side = 6, n = 5 * per_side;
  Frame f(6 * 44, 5 * 44);
  for (int32_t k = 0; k < 5; ++k) {
    for (int32_t j = 0; j < per_side; ++j) f.Rect(k * per_side + j, j * 44, k * 44, sides[k], sides[k]);
  }
  std::vector<int32_t> category(n, 0);
  DetectorScratch s;
  std::vector<int32_t> out(f.ids.size());
  std::vector<int64_t> hits(5, 0), trials(5, 0), miss_runs(5, 0), miss_frames(5, 0);
  const int episodes = 40, steps = 100;
  for (int ep = 0; ep < episodes; ++ep) {
    DetectorEpisode e;
    BeginDetectorEpisode(m, 3, 1000 + ep, category, {"chair"}, &e);
    std::vector<uint8_t> prev_missed(n, 0);
    for (int step = 0; step < steps; ++step) {
      DetectFrame(m, f.View(), step, &e, &s, out.data());
      for (int32_t id = 0; id < n; ++id) {
        const int32_t k = id / per_side;
        const int32_t x = (id % per_side) * 44, y = k * 44;
        const bool hit = out[static_cast<size_t>(y * f.w + x)] == id;
        hits[k] += hit;
        trials[k] += 1;
        if (!hit) {
          ++miss_frames[k];
          if (!prev_missed[id]) ++miss_runs[k];
        }
        prev_missed[id] = hit ? 0 : 1;
      }
    }
  }
  for (int k = 0; k < 5; ++k) {
    const double expected = Recall(m.curves[0], sides[k] * sides[k], 2.0);
    const double measured = static_cast<double>(hits[k]) / trials[k];
    // Persistence shrinks the effective sample: inflate the binomial variance by (1 + rho) / (1 - rho).
    const double sd = std::sqrt(expected * (1 - expected) / trials[k] * (1 + persistence) / (1 - persistence));
    EXPECT_NEAR(measured, expected, 4 * sd + 1e-3) << "side " << sides[k];
    // Mean miss run, where runs are short enough for episode starts and ends not to cut many.
    const double expected_run = 1.0 / (expected * (1 - persistence));
    if (expected_run < steps / 20.0) {
      const double mean_run = static_cast<double>(miss_frames[k]) / miss_runs[k];
      EXPECT_NEAR(mean_run, expected_run, 0.15 * expected_run) << "side " << sides[k];
    }
  }
}

TEST(Detector, MeasuredRecallFollowsTheLogisticCurve) { CheckRecallVsArea(0.0); }
TEST(Detector, PersistentMissesKeepTheMarginalRecall) { CheckRecallVsArea(0.7); }

TEST(Detector, DistanceLowersRecall) {
  DetectorModel m;
  m.curves[0].distance_slope_per_m = 2;
  m.curves[0].distance_ref_m = 2;
  m = Validated(m);
  EXPECT_TRUE(m.need_depth);
  Frame f(64, 32);
  f.Rect(0, 0, 0, 32, 32, 1.0f);   // near: recall sigmoid(2) = 0.88
  f.Rect(1, 32, 0, 32, 32, 4.0f);  // far: sigmoid(-4) = 0.018
  DetectorScratch s;
  std::vector<int32_t> out(f.ids.size());
  int near = 0, far = 0;
  for (int ep = 0; ep < 400; ++ep) {
    DetectorEpisode e;
    BeginDetectorEpisode(m, 9, ep, {0, 0}, {"chair"}, &e);
    DetectFrame(m, f.View(), 0, &e, &s, out.data());
    near += out[0] == 0;
    far += out[32] == 1;
  }
  EXPECT_NEAR(near / 400.0, 1 / (1 + std::exp(-2.0)), 0.07);
  EXPECT_NEAR(far / 400.0, 1 / (1 + std::exp(4.0)), 0.03);
}

TEST(Detector, CategoryCurvesOverrideTheDefault) {
  DetectorModel m;
  ASSERT_TRUE(ParseCategoryRecall({"plant: max_recall=0"}, &m).ok());
  m = Validated(m);
  Frame f(20, 10);
  f.Rect(0, 0, 0, 10, 10);   // chair
  f.Rect(1, 10, 0, 10, 10);  // plant
  DetectorEpisode e;
  BeginDetectorEpisode(m, 1, 1, {0, 1}, {"chair", "plant"}, &e);
  DetectorScratch s;
  std::vector<int32_t> out(f.ids.size());
  for (int step = 0; step < 20; ++step) {
    DetectFrame(m, f.View(), step, &e, &s, out.data());
    EXPECT_EQ(out[0], 0);
    EXPECT_EQ(out[10], -1);
  }
}

TEST(Detector, FalsePositiveAndDropoutRates) {
  DetectorModel m;
  m.fp_object_rate = 0.1;
  m.fp_surface_rate = 0.3;
  m.frame_dropout = 0.2;
  m.fp_min_area_px = 50;
  auto rows = ParseConfusionRows({"*: bed=1", "sofa: chair=1"});
  ASSERT_TRUE(rows.ok());
  m.confusion = *rows;
  m = Validated(m);
  // 0 wall (surface), 1 chair (object), 2 bed (its only target is itself: never a false positive),
  // 3 sofa (-> chair), 4 a chair too small to be relabelled.
  const std::vector<std::string> names = {"wall", "chair", "bed", "sofa"};
  const std::vector<int32_t> category = {0, 1, 2, 3, 1};
  Frame f(50, 20);
  f.Rect(0, 0, 0, 10, 10);
  f.Rect(1, 10, 0, 10, 10);
  f.Rect(2, 20, 0, 10, 10);
  f.Rect(3, 30, 0, 10, 10);
  f.Rect(4, 40, 0, 7, 7);
  DetectorScratch s;
  std::vector<int32_t> out(f.ids.size());
  int64_t frames = 0, dropouts = 0, fp[5] = {0, 0, 0, 0, 0}, live = 0;
  const int32_t n = 5;
  for (int ep = 0; ep < 50; ++ep) {
    DetectorEpisode e;
    BeginDetectorEpisode(m, 5, 77 + ep, category, names, &e);
    // The false-positive categories: bed for the wall and the chairs, chair for the sofa, none for the bed.
    ASSERT_EQ(e.category_names, names);
    EXPECT_EQ(e.label_category[n + 0], 2);
    EXPECT_EQ(e.label_category[n + 1], 2);
    EXPECT_EQ(e.label_category[n + 2], -1);
    EXPECT_EQ(e.label_category[n + 3], 1);
    EXPECT_EQ(e.fp_class[0], 2);
    EXPECT_EQ(e.fp_class[1], 1);
    EXPECT_EQ(e.fp_class[2], 0);
    for (int step = 0; step < 100; ++step) {
      DetectFrameStats st;
      DetectFrame(m, f.View(), step, &e, &s, out.data(), &st);
      ++frames;
      bool all_empty = true;
      for (int32_t v : out) all_empty = all_empty && v == -1;
      EXPECT_EQ(st.dropout, all_empty);
      if (st.dropout) {
        ++dropouts;
        continue;
      }
      ++live;
      for (int32_t id = 0; id < n; ++id) {
        const int32_t label = out[static_cast<size_t>(id * 10)];
        ASSERT_TRUE(label == id || label == n + id) << label;
        fp[id] += label == n + id;
      }
    }
  }
  const double sd_drop = std::sqrt(0.2 * 0.8 / frames);
  EXPECT_NEAR(static_cast<double>(dropouts) / frames, 0.2, 4 * sd_drop);
  auto rate = [&](int id) { return static_cast<double>(fp[id]) / live; };
  EXPECT_NEAR(rate(0), 0.3, 4 * std::sqrt(0.3 * 0.7 / live));
  EXPECT_NEAR(rate(1), 0.1, 4 * std::sqrt(0.1 * 0.9 / live));
  EXPECT_NEAR(rate(3), 0.1, 4 * std::sqrt(0.1 * 0.9 / live));
  EXPECT_EQ(fp[2], 0);
  EXPECT_EQ(fp[4], 0);
}

TEST(Detector, ConfusionDrawFollowsTheWeights) {
  DetectorModel m;
  m.fp_object_rate = 0.5;
  auto rows = ParseConfusionRows({"*: bed=3, sofa=1, lamp=0"});
  ASSERT_TRUE(rows.ok());
  m.confusion = *rows;
  m = Validated(m);
  const int32_t n = 4000;
  std::vector<int32_t> category(n, 0);
  DetectorEpisode e;
  BeginDetectorEpisode(m, 1, 2, category, {"chair"}, &e);
  // Targets missing from the scene are appended to the names, in table order.
  ASSERT_EQ(e.category_names, (std::vector<std::string>{"chair", "bed", "sofa", "lamp"}));
  int bed = 0;
  for (int32_t id = 0; id < n; ++id) {
    const int32_t c = e.label_category[static_cast<size_t>(n + id)];
    ASSERT_TRUE(c == 1 || c == 2);
    bed += c == 1;
  }
  EXPECT_NEAR(bed / static_cast<double>(n), 0.75, 4 * std::sqrt(0.75 * 0.25 / n));
}

// Draws are keyed by (seed, episode, step, instance): processing episodes interleaved or one after another,
// with different scratch, gives the same frames; another seed gives other frames.
TEST(Detector, ResultsDoNotDependOnProcessingOrder) {
  DetectorModel m;
  m.curves[0].max_recall = 0.7;
  m.curves[0].area50_px = 30;
  m.miss_persistence = 0.5;
  m.fp_object_rate = 0.2;
  m.fp_persistence = 0.5;
  m.frame_dropout = 0.1;
  m.confusion = *ParseConfusionRows({"*: bed=1, sofa=1"});
  m.mask_radius_px = 1;
  m = Validated(m);
  const int32_t w = 40, h = 30, n = 12;
  std::vector<int32_t> category(n, 0);
  std::vector<std::vector<int32_t>> frames;
  for (int t = 0; t < 30; ++t) frames.push_back(BlockyLabels(w, h, n, 100 + t));
  std::vector<float> depth(static_cast<size_t>(w * h), 2.0f);
  auto run = [&](uint64_t seed, bool interleaved) {
    std::vector<std::vector<int32_t>> out(2 * frames.size(), std::vector<int32_t>(w * h));
    DetectorEpisode e[2];
    DetectorScratch s[2];
    for (int k = 0; k < 2; ++k) BeginDetectorEpisode(m, seed, 50 + k, category, {"chair"}, &e[k]);
    if (interleaved) {
      for (size_t t = 0; t < frames.size(); ++t) {
        for (int k = 1; k >= 0; --k) {
          DetectFrame(m, {frames[t].data(), depth.data(), w, h}, static_cast<int32_t>(t), &e[k], &s[t % 2],
                      out[k * frames.size() + t].data());
        }
      }
    } else {
      for (int k = 0; k < 2; ++k) {
        for (size_t t = 0; t < frames.size(); ++t) {
          DetectFrame(m, {frames[t].data(), depth.data(), w, h}, static_cast<int32_t>(t), &e[k], &s[0],
                      out[k * frames.size() + t].data());
        }
      }
    }
    return out;
  };
  const auto a = run(4, true), b = run(4, false), c = run(5, false);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// Brute force over the (2r+1)^2 square. Dilation: a background pixel takes the foreground label of the
// nearest row that has one (up before down), in that row the nearest column (left before right). Erosion:
// a foreground pixel is kept only when the whole clipped square has its label.
std::vector<int32_t> ReferenceMorph(const std::vector<int32_t>& in, int32_t w, int32_t h, int32_t radius,
                                    const std::vector<uint8_t>& foreground) {
  std::vector<int32_t> out = in;
  const int32_t r = std::abs(radius);
  auto at = [&](int32_t x, int32_t y) { return in[static_cast<size_t>(y * w + x)]; };
  auto fg = [&](int32_t v) { return v >= 0 && v < static_cast<int32_t>(foreground.size()) && foreground[v] != 0; };
  for (int32_t y = 0; y < h; ++y) {
    for (int32_t x = 0; x < w; ++x) {
      int32_t& o = out[static_cast<size_t>(y * w + x)];
      if (radius > 0) {
        if (fg(o)) continue;
        auto row_pick = [&](int32_t yy) {
          if (fg(at(x, yy))) return at(x, yy);
          for (int32_t d = 1; d <= r; ++d) {
            if (x - d >= 0 && fg(at(x - d, yy))) return at(x - d, yy);
            if (x + d < w && fg(at(x + d, yy))) return at(x + d, yy);
          }
          return -1;
        };
        for (int32_t d = 0; d <= r; ++d) {
          if (y - d >= 0 && row_pick(y - d) >= 0) {
            o = row_pick(y - d);
            break;
          }
          if (y + d < h && row_pick(y + d) >= 0) {
            o = row_pick(y + d);
            break;
          }
        }
      } else {
        if (!fg(o)) continue;
        for (int32_t yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
          for (int32_t xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
            if (at(xx, yy) != at(x, y)) o = -1;
          }
        }
      }
    }
  }
  return out;
}

TEST(MorphLabels, MatchesBruteForce) {
  std::vector<int32_t> scratch;
  const std::vector<uint8_t> foreground = {0, 1, 1, 1, 1};  // label 0 is a surface: background
  for (int32_t radius : {1, 2, 3, -1, -2, -3}) {
    for (uint32_t seed = 0; seed < 4; ++seed) {
      const int32_t w = 31 + static_cast<int32_t>(seed), h = 17 + 2 * static_cast<int32_t>(seed);
      std::vector<int32_t> labels = BlockyLabels(w, h, 5, seed * 7 + 1);
      for (int32_t& v : labels) v = v > 4 ? -1 : v;
      const std::vector<int32_t> expected = ReferenceMorph(labels, w, h, radius, foreground);
      MorphLabels(radius, w, h, foreground.data(), 5, labels.data(), &scratch);
      EXPECT_EQ(labels, expected) << "radius " << radius << " seed " << seed;
    }
  }
}

TEST(MorphLabels, DilationGrowsAndErosionShrinksASquare) {
  const int32_t w = 20, h = 20;
  std::vector<int32_t> labels(w * h, 0), scratch;  // a wall (label 0, background) behind label 3
  for (int32_t y = 5; y < 15; ++y) {
    for (int32_t x = 5; x < 15; ++x) labels[static_cast<size_t>(y * w + x)] = 3;
  }
  const std::vector<uint8_t> foreground = {0, 1, 1, 1};
  auto count = [&](int32_t v) { return std::count(labels.begin(), labels.end(), v); };
  const std::vector<int32_t> copy = labels;
  MorphLabels(2, w, h, foreground.data(), 4, labels.data(), &scratch);
  EXPECT_EQ(count(3), 14 * 14);
  EXPECT_EQ(count(0), w * h - 14 * 14);
  labels = copy;
  MorphLabels(-2, w, h, foreground.data(), 4, labels.data(), &scratch);
  EXPECT_EQ(count(3), 6 * 6);
  EXPECT_EQ(count(-1), 10 * 10 - 6 * 6);  // the eroded rim, not the wall
}

TEST(DetectorConfig, ParsersNameTheBadEntry) {
  DetectorModel m;
  EXPECT_TRUE(ParseCategoryRecall({"plant: max_recall=0.5, area50_px=4000", "tv_monitor: area_slope=3"}, &m).ok());
  ASSERT_EQ(m.curves.size(), 3u);
  EXPECT_EQ(m.curves[1].max_recall, 0.5);
  EXPECT_EQ(m.curves[1].area50_px, 4000);
  EXPECT_EQ(m.curves[2].area_slope, 3);
  EXPECT_EQ(m.curves[2].max_recall, 1.0);  // unset keys keep the default curve's
  Status bad = ParseCategoryRecall({"plant: max_recall=0.5", "sofa max_recall=1"}, &m);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("entry 2"), std::string::npos) << bad.message();
  bad = ParseCategoryRecall({"plant: recall=0.5"}, &m);
  EXPECT_NE(bad.message().find("unknown key 'recall'"), std::string::npos) << bad.message();
  bad = ParseCategoryRecall({"plant: max_recall=2"}, &m);
  EXPECT_NE(bad.message().find("max_recall = 2 is out of range: must be in [0, 1]"), std::string::npos)
      << bad.message();
  bad = ParseCategoryRecall({"plant: area_slope=0"}, &m);  // the range perception.area_slope declares
  EXPECT_NE(bad.message().find("area_slope = 0 is out of range"), std::string::npos) << bad.message();
  bad = ParseCategoryRecall({"plant: max_recall=0.5", "plant: area50_px=1"}, &m);
  EXPECT_NE(bad.message().find("two rows"), std::string::npos) << bad.message();

  EXPECT_TRUE(ParseConfusionRows({"*: chair=1, bed=2"}).ok());
  EXPECT_NE(ParseConfusionRows({"*: chair=x"}).status().message().find("weight 'x'"), std::string::npos);
  EXPECT_NE(ParseConfusionRows({"*: chair=0"}).status().message().find("sum to 0"), std::string::npos);
  EXPECT_NE(ParseConfusionRows({"*: chair=1", "*: bed=1"}).status().message().find("entry 2"), std::string::npos);
  EXPECT_NE(ParseConfusionRows({": chair=1"}).status().message().find("empty"), std::string::npos);

  DetectorModel v;
  v.frame_dropout = 1.5;
  EXPECT_NE(ValidateDetectorModel(&v).message().find("frame_dropout"), std::string::npos);
  v = DetectorModel{};
  v.miss_persistence = 1.0;
  EXPECT_NE(ValidateDetectorModel(&v).message().find("perception.miss_persistence = 1 is out of range"),
            std::string::npos)
      << ValidateDetectorModel(&v).message();
  // A model built in code is held to the perception.* declarations (DetectorModelKeys), curves included.
  v = DetectorModel{};
  v.mask_radius_px = 40;
  EXPECT_NE(ValidateDetectorModel(&v).message().find("perception.mask_radius_px = 40"), std::string::npos);
  v = DetectorModel{};
  v.curves[0].max_recall = 1.5;
  EXPECT_NE(ValidateDetectorModel(&v).message().find("perception.max_recall = 1.5"), std::string::npos);
  v = DetectorModel{};
  v.curves.push_back(RecallCurve{});
  v.curve_categories.push_back("plant");
  v.curves[1].distance_ref_m = -1;
  EXPECT_NE(ValidateDetectorModel(&v).message().find("recall of 'plant': distance_ref_m = -1"), std::string::npos)
      << ValidateDetectorModel(&v).message();
}

}  // namespace
}  // namespace bn::perception
