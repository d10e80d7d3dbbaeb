#include "kernels/distance_transform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bn::kernels {
namespace {

std::vector<float> BruteForceEdt(const std::vector<uint8_t>& seeds, int w, int h) {
  std::vector<float> d(w * h, kInfiniteDistance);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int sy = 0; sy < h; ++sy) {
        for (int sx = 0; sx < w; ++sx) {
          if (!seeds[sy * w + sx]) continue;
          const float v = static_cast<float>((x - sx) * (x - sx) + (y - sy) * (y - sy));
          d[y * w + x] = std::min(d[y * w + x], v);
        }
      }
    }
  }
  return d;
}

TEST(EuclideanDistanceTransform, EqualsBruteForceOnRandomGrids) {
  std::mt19937 rng(5);
  EdtScratch scratch;
  for (int trial = 0; trial < 120; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 45), h = 1 + static_cast<int>(rng() % 45);
    const double density = trial % 5 == 0 ? 0.002 : (rng() % 100) / 200.0;
    std::vector<uint8_t> seeds(w * h);
    std::uniform_real_distribution<double> u(0, 1);
    for (auto& s : seeds) s = u(rng) < density;
    std::vector<float> d2(w * h);
    std::vector<int32_t> nearest(w * h);
    ASSERT_EQ(EuclideanDistanceTransform(ConstGridView<uint8_t>(seeds.data(), w, h), &scratch,
                                         GridView<float>(d2.data(), w, h), GridView<int32_t>(nearest.data(), w, h)),
              KernelStatus::kOk);
    const std::vector<float> ref = BruteForceEdt(seeds, w, h);
    ASSERT_EQ(d2, ref) << "trial " << trial << " " << w << "x" << h;
    for (int i = 0; i < w * h; ++i) {
      if (!std::isfinite(ref[i])) {
        ASSERT_EQ(nearest[i], -1);
        continue;
      }
      const int s = nearest[i];
      ASSERT_TRUE(s >= 0 && seeds[s]) << i;
      const int dx = i % w - s % w, dy = i / w - s / w;
      ASSERT_EQ(static_cast<float>(dx * dx + dy * dy), ref[i]);
    }
  }
}

// The transform of a 4 x 3 grid without seeds into `d2` (12 cells) viewed as out_w x out_h.
KernelStatus EdtWithoutSeeds(std::vector<float>& d2, int out_w, int out_h) {
  std::vector<uint8_t> seeds(12, 0);
  EdtScratch scratch;
  return EuclideanDistanceTransform(ConstGridView<uint8_t>(seeds.data(), 4, 3), &scratch,
                                    GridView<float>(d2.data(), out_w, out_h), {});
}

TEST(EuclideanDistanceTransform, NoSeedsGivesInfinity) {
  std::vector<float> d2(12, 0);
  ASSERT_EQ(EdtWithoutSeeds(d2, 4, 3), KernelStatus::kOk);
  for (float v : d2) EXPECT_TRUE(std::isinf(v));
}

TEST(EuclideanDistanceTransform, RejectsAnOutputOfAnotherShape) {
  std::vector<float> d2(12, 0);
  EXPECT_EQ(EdtWithoutSeeds(d2, 3, 4), KernelStatus::kInvalidArgument);
}

std::vector<float> BruteForceNearest(const std::vector<Point2d>& q, const std::vector<Point2d>& s, double cutoff) {
  std::vector<float> out(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    double best = INFINITY;
    for (const Point2d& p : s) {
      const double dx = q[i].x - p.x, dy = q[i].y - p.y;
      best = std::min(best, dx * dx + dy * dy);
    }
    out[i] = best <= cutoff * cutoff ? static_cast<float>(std::sqrt(best)) : kInfiniteDistance;
  }
  return out;
}

TEST(NearestPointDistance2d, EqualsBruteForceOnRandomPointSets) {
  std::mt19937 rng(9);
  PointSetScratch scratch;
  for (int trial = 0; trial < 150; ++trial) {
    std::uniform_real_distribution<double> u(-10, 10);
    const int ns = static_cast<int>(rng() % 300), nq = 1 + static_cast<int>(rng() % 300);
    std::vector<Point2d> s(ns), q(nq);
    const bool line = trial % 7 == 0;  // degenerate source layout
    for (auto& p : s) p = line ? Point2d{u(rng), 1.5} : Point2d{u(rng) * 0.3 + 2, u(rng) * 0.3};
    for (auto& p : q) p = Point2d{u(rng) * 1.5, u(rng) * 1.5};  // many queries outside the sources' box
    const double cutoff = trial % 3 == 0 ? INFINITY : 0.5 + (rng() % 50) / 10.0;
    std::vector<float> out(nq);
    ASSERT_EQ(NearestPointDistance2d(q, s, cutoff, &scratch, out), KernelStatus::kOk);
    ASSERT_EQ(out, BruteForceNearest(q, s, cutoff)) << "trial " << trial;
  }
}

TEST(NearestPointDistance2d, RejectsAnOutputOfAnotherLength) {
  std::vector<Point2d> q(3), s(2);
  std::vector<float> out(2);
  PointSetScratch scratch;
  EXPECT_EQ(NearestPointDistance2d(q, s, INFINITY, &scratch, out), KernelStatus::kInvalidArgument);
}

// What the seed computes (cdist from each navigable point to the source points) equals the EDT on the grid
// when the sources are cell centres of that grid.
TEST(EuclideanDistanceTransform, TimesResolutionEqualsPointSetDistanceToCellCentres) {
  const GridGeometry g{-3.2, 1.15, 0.05, 70, 50};
  std::mt19937 rng(13);
  std::vector<uint8_t> seeds(g.cell_count(), 0);
  std::vector<Point2d> centres;
  for (int i = 0; i < 60; ++i) {
    const int x = static_cast<int>(rng() % g.width), y = static_cast<int>(rng() % g.height);
    if (seeds[y * g.width + x]) continue;
    seeds[y * g.width + x] = 1;
    centres.push_back({g.CenterX(x), g.CenterY(y)});
  }
  std::vector<float> d2(g.cell_count());
  EdtScratch es;
  ASSERT_EQ(EuclideanDistanceTransform(ConstGridView<uint8_t>(seeds.data(), g.width, g.height), &es,
                                       GridView<float>(d2.data(), g.width, g.height), {}),
            KernelStatus::kOk);
  std::vector<Point2d> queries;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) queries.push_back({g.CenterX(x), g.CenterY(y)});
  }
  std::vector<float> nn(queries.size());
  PointSetScratch ps;
  ASSERT_EQ(NearestPointDistance2d(queries, centres, INFINITY, &ps, nn), KernelStatus::kOk);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    EXPECT_NEAR(std::sqrt(d2[i]) * g.resolution_m, nn[i], 1e-5) << i;
  }
}

}  // namespace
}  // namespace bn::kernels
