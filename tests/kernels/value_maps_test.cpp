#include "kernels/value_maps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bn::kernels {
namespace {

constexpr float kInf = kInfiniteDistance;

TEST(NormalizeDistances, SeedMinMaxAddsOneMicrometre) {
  std::vector<float> d = {1.0f, 2.0f, 4.0f}, out(3);
  NormalizeDistances(d, Normalization::kCodeMinMax, out);
  EXPECT_FLOAT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], 1.0f / 3.000001f);
  EXPECT_FLOAT_EQ(out[2], 3.0f / 3.000001f);
  EXPECT_LT(out[2], 1.0f);
}

TEST(NormalizeDistances, PaperDividesByTheMaximum) {
  std::vector<float> d = {1.0f, 2.0f, 4.0f}, out(3);
  NormalizeDistances(d, Normalization::kPaperMax, out);
  EXPECT_FLOAT_EQ(out[0], 0.25f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
}

TEST(ProximityValueMap, FrontierMapKeepsPointsWithinTheRadius) {
  // A = 1 - d / (2 + 1e-6) where d <= 0.2.
  std::vector<float> d = {0.0f, 0.1f, 0.2f, 0.2001f, 2.0f}, a(5);
  ProximityValueMap(d, 0.2f, Normalization::kCodeMinMax, a);
  EXPECT_FLOAT_EQ(a[0], 1.0f);
  EXPECT_NEAR(a[1], 0.95f, 1e-6);
  EXPECT_NEAR(a[2], 0.90f, 1e-6);
  EXPECT_EQ(a[3], 0.0f);
  EXPECT_EQ(a[4], 0.0f);
}

TEST(ProximityValueMap, MinimumDistanceGetsOneEvenWhenNonZero) {
  std::vector<float> d = {0.15f, 0.3f, 1.15f}, a(3);
  ProximityValueMap(d, 0.2f, Normalization::kCodeMinMax, a);
  EXPECT_FLOAT_EQ(a[0], 1.0f);
  EXPECT_EQ(a[1], 0.0f);
}

TEST(ProximityValueMap, EmptySourceGivesZeros) {
  std::vector<float> d = {kInf, kInf}, a = {5.0f, 5.0f};
  ProximityValueMap(d, 1.5f, Normalization::kCodeMinMax, a);
  EXPECT_EQ(a, (std::vector<float>{0.0f, 0.0f}));
}

TEST(TrajectoryValueMap, FarFromVisitedIsOne) {
  std::vector<float> d = {0.88f, 1.88f, 2.88f}, h(3);
  TrajectoryValueMap(d, Normalization::kCodeMinMax, h);
  EXPECT_FLOAT_EQ(h[0], 0.0f);
  EXPECT_NEAR(h[1], 0.5f, 1e-6);
  EXPECT_NEAR(h[2], 1.0f, 1e-6);
  std::vector<float> none = {kInf}, z(1);
  TrajectoryValueMap(none, Normalization::kCodeMinMax, z);
  EXPECT_EQ(z[0], 0.0f);
}

TEST(FuseValueMaps, FpeMeanOfThreeClippedAndMasked) {
  std::vector<float> s = {0, 0, 0}, a = {0.9f, 0.0f, 0.0f}, h = {0.3f, 0.6f, 0.0f}, v(3);
  std::vector<uint8_t> blocked = {0, 0, 1};
  ASSERT_EQ(FuseValueMaps(s, a, h, {}, blocked, FusionParams::CodeMean3(), v), KernelStatus::kOk);
  EXPECT_NEAR(v[0], 0.4f, 1e-6);
  EXPECT_NEAR(v[1], 0.2f, 1e-6);
  EXPECT_EQ(v[2], 0.0f);
  // Unmasked, the last point would be clipped up to 0.1.
  std::vector<uint8_t> none = {0, 0, 0};
  ASSERT_EQ(FuseValueMaps(s, a, h, {}, none, FusionParams::CodeMean3(), v), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(v[2], 0.1f);
}

TEST(FuseValueMaps, ModesOfTheSeedAndThePaper) {
  std::vector<float> a = {0.9f, 0.05f}, h = {0.3f, 0.6f}, v(2);
  std::vector<uint8_t> blocked = {0, 1};
  ASSERT_EQ(FuseValueMaps({}, a, {}, {}, {}, FusionParams::ActionOnly(), v), KernelStatus::kOk);
  EXPECT_EQ(v, a);
  ASSERT_EQ(FuseValueMaps({}, a, {}, {}, blocked, FusionParams::FailureMode(), v), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(v[0], 0.9f);
  EXPECT_EQ(v[1], 0.0f);
  std::vector<uint8_t> free = {0, 0};
  ASSERT_EQ(FuseValueMaps({}, a, {}, {}, free, FusionParams::FailureMode(), v), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(v[1], 0.1f);  // clipped up
  ASSERT_EQ(FuseValueMaps({}, a, h, {}, free, FusionParams::PaperSum(), v), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(v[0], 1.2f);  // no clip
  std::vector<float> i = {0.4f, 0.4f};
  ASSERT_EQ(FuseValueMaps({}, a, h, i, free, FusionParams::CodeMean4(), v), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(v[0], (0.9f + 0.4f + 0.3f) / 4.0f);
}

TEST(FuseValueMaps, RejectsMapsOfAnotherLength) {
  std::vector<float> a = {0.9f, 0.05f}, h = {0.3f}, v(2);
  std::vector<uint8_t> blocked = {0, 0};
  EXPECT_EQ(FuseValueMaps({}, a, h, {}, blocked, FusionParams::CodeMean3(), v), KernelStatus::kInvalidArgument);
}

TEST(FuseValueMaps, RejectsAMissingMaskWhenMasking) {
  std::vector<float> a = {0.9f, 0.05f}, v(2);
  EXPECT_EQ(FuseValueMaps({}, a, {}, {}, {}, FusionParams::CodeMean3(), v), KernelStatus::kInvalidArgument);
}

TEST(ArgmaxFirst, TakesTheFirstOfEqualMaxima) {
  std::vector<float> v = {0.5f, 0.7f, 0.7f, 0.1f};
  const ValueArgmax m = ArgmaxFirst(v);
  EXPECT_EQ(m.index, 1);
  EXPECT_FLOAT_EQ(m.value, 0.7f);
  std::vector<float> zeros = {0.0f, 0.0f};
  EXPECT_EQ(ArgmaxFirst(zeros).index, 0);
  EXPECT_EQ(ArgmaxFirst(zeros).value, 0.0f);  // the seed's fallback trigger
  EXPECT_EQ(ArgmaxFirst(Span<const float>()).index, -1);
}

TEST(EmptyActionMap, CountsApproachPlansAsEmpty) {
  std::vector<float> a = {0.0f, 0.3f}, z = {0.0f, 0.0f};
  EXPECT_TRUE(AnyNonZero(a));
  EXPECT_FALSE(AnyNonZero(z));
  EXPECT_TRUE(PlanRecordsNonEmptyActionMap(false, a));
  EXPECT_FALSE(PlanRecordsNonEmptyActionMap(true, a));
  EXPECT_FALSE(PlanRecordsNonEmptyActionMap(false, z));
}

TEST(GatherDistancesWithHeight, AddsTheHeightToTheNearestSeed) {
  const int w = 6, h = 6;
  std::vector<float> d2(w * h, kInf), seed_h(w * h, NAN), nav_h(w * h, NAN);
  std::vector<int32_t> nearest(w * h, -1);
  d2[4 * w + 3] = 25.0f;
  nearest[4 * w + 3] = 0;
  seed_h[0] = 0.0f;
  nav_h[4 * w + 3] = -0.88f;
  std::vector<int32_t> cells = {4 * w + 3};
  std::vector<float> out(1);
  GatherDistancesWithHeight(ConstGridView<float>(d2.data(), w, h), ConstGridView<int32_t>(nearest.data(), w, h),
                            ConstGridView<float>(seed_h.data(), w, h), ConstGridView<float>(nav_h.data(), w, h), 0.05,
                            cells, out);
  EXPECT_NEAR(out[0], std::sqrt(0.25 * 0.25 + 0.88 * 0.88), 1e-6);
  GatherPlanarDistances(ConstGridView<float>(d2.data(), w, h), 0.05, cells, out);
  EXPECT_NEAR(out[0], 0.25f, 1e-7);
}

// A 20 x 1 strip of fine cells with navigable points at floor height and one obstacle column.
struct Strip {
  int w = 20;
  std::vector<float> obst = std::vector<float>(20, kInf), nav = std::vector<float>(20, NAN);
  std::vector<int32_t> cells;
  void Nav(int x, float h = -0.88f) {
    nav[x] = h;
    cells.push_back(x);
  }
  std::vector<uint8_t> Mask(ObstacleMaskParams p = {}) {
    std::vector<uint8_t> blocked(cells.size(), 9);
    ObstacleMaskScratch s;
    EXPECT_EQ(ObstacleMask(ConstGridView<float>(obst.data(), w, 1), ConstGridView<float>(nav.data(), w, 1), 0.05, cells,
                           p, &s, blocked),
              KernelStatus::kOk);
    return blocked;
  }
};

TEST(ObstacleMask, ThreeDimensionalClearanceAgainstTheLowestObstacle) {
  Strip st;
  st.obst[10] = -0.7f;  // 0.18 m above the navigable points
  for (int x = 4; x <= 9; ++x) st.Nav(x);
  // Horizontal 0.15 m: sqrt(0.15^2 + 0.18^2) = 0.234 < 0.25; 0.20 m: 0.269.
  EXPECT_EQ(st.Mask(), (std::vector<uint8_t>{0, 0, 0, 1, 1, 1}));
  ObstacleMaskParams flat;
  flat.use_height = false;  // 2-D: 0.2 < 0.25 is blocked, 0.25 is not
  EXPECT_EQ(st.Mask(flat), (std::vector<uint8_t>{0, 0, 1, 1, 1, 1}));
}

TEST(ObstacleMask, NavigablePointsAboveTheLowestObstacleAreLevelWithIt) {
  Strip st;
  st.obst[10] = -0.7f;
  st.Nav(6, -0.6f);  // above -0.7: vertical distance 0 -> 0.2 m horizontal < 0.25
  EXPECT_EQ(st.Mask(), (std::vector<uint8_t>{1}));
}

TEST(ObstacleMask, WithNothingWithinTheClearanceTheNearestPointsAreStillZeroed) {
  Strip st;
  st.obst[10] = -0.7f;
  st.Nav(0);
  st.Nav(3);
  st.Nav(17);  // 7 cells away like cell 3: a tie, both zeroed
  EXPECT_EQ(st.Mask(), (std::vector<uint8_t>{0, 1, 1}));
}

TEST(ObstacleMask, NoObstacleMasksEverything) {
  Strip st;
  st.Nav(1);
  st.Nav(2);
  EXPECT_EQ(st.Mask(), (std::vector<uint8_t>{1, 1}));
}

TEST(ObstacleMask, EqualsBruteForceOnRandomGrids) {
  std::mt19937 rng(17);
  ObstacleMaskScratch scratch;
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 40), h = 5 + static_cast<int>(rng() % 40);
    std::vector<float> obst(w * h, kInf), nav(w * h, NAN);
    std::vector<int32_t> cells;
    std::uniform_real_distribution<float> u(0, 1);
    const float p_obst = trial % 4 == 0 ? 0.002f : 0.05f * u(rng);
    for (int i = 0; i < w * h; ++i) {
      const float r = u(rng);
      if (r < p_obst)
        obst[i] = -0.7f + 1.4f * u(rng);
      else if (r < 0.7f) {
        nav[i] = -0.95f + 0.4f * u(rng);
        cells.push_back(i);
      }
    }
    std::vector<uint8_t> got(cells.size());
    ASSERT_EQ(ObstacleMask(ConstGridView<float>(obst.data(), w, h), ConstGridView<float>(nav.data(), w, h), 0.05, cells,
                           {}, &scratch, got),
              KernelStatus::kOk);
    // Brute force over every obstacle column.
    std::vector<float> d3(cells.size(), kInf);
    bool any_obst = false;
    for (float z : obst) any_obst |= std::isfinite(z);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const int x = cells[i] % w, y = cells[i] / w;
      double best = INFINITY;
      for (int j = 0; j < w * h; ++j) {
        if (!std::isfinite(obst[j])) continue;
        const double dx = (j % w - x) * 0.05, dy = (j / w - y) * 0.05;
        const double dh = std::max(0.0, static_cast<double>(obst[j]) - nav[cells[i]]);
        best = std::min(best, dx * dx + dy * dy + dh * dh);
      }
      d3[i] = static_cast<float>(std::sqrt(best));
    }
    float mn = kInf;
    for (float v : d3) mn = std::min(mn, v);
    std::vector<uint8_t> ref(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) ref[i] = !any_obst || d3[i] < 0.25f || d3[i] == mn;
    ASSERT_EQ(got, ref) << "trial " << trial;
  }
}

TEST(ObstacleMask, RejectsAMaskOfAnotherLength) {
  Strip st;
  st.Nav(1);
  std::vector<uint8_t> blocked(2);
  ObstacleMaskScratch s;
  EXPECT_EQ(ObstacleMask(ConstGridView<float>(st.obst.data(), 20, 1), ConstGridView<float>(st.nav.data(), 20, 1), 0.05,
                         st.cells, {}, &s, blocked),
            KernelStatus::kInvalidArgument);
}

TEST(ClusterScoreActionMap, LaterClustersOverwriteWithinTheRadius) {
  const int w = 10, h = 5;
  std::vector<int32_t> clusters(w * h, -1);
  clusters[2 * w + 2] = 0;
  clusters[2 * w + 4] = 1;
  std::vector<float> scores = {0.3f, 0.9f};
  std::vector<int32_t> cells = {2 * w + 3, 2 * w + 0, 2 * w + 6, 2 * w + 7};
  std::vector<float> out(4);
  ASSERT_EQ(ClusterScoreActionMap(ConstGridView<int32_t>(clusters.data(), w, h), 0.05, cells, scores, 0.1f, out),
            KernelStatus::kOk);
  EXPECT_EQ(out, (std::vector<float>{0.9f, 0.3f, 0.9f, 0.0f}));
}

}  // namespace
}  // namespace bn::kernels
