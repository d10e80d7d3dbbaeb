#include "kernels/dbscan.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace bn::kernels {
namespace {

// sklearn.cluster._dbscan_inner.dbscan_inner over brute-force radius neighbourhoods (<= eps).
std::vector<int32_t> BruteForceDbscan(const std::vector<Point2d>& p, double eps, int min_samples) {
  const int n = static_cast<int>(p.size());
  std::vector<std::vector<int>> nb(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double dx = p[i].x - p[j].x, dy = p[i].y - p[j].y;
      if (dx * dx + dy * dy <= eps * eps) nb[i].push_back(j);
    }
  }
  std::vector<uint8_t> core(n);
  for (int i = 0; i < n; ++i) core[i] = static_cast<int>(nb[i].size()) >= min_samples;
  std::vector<int32_t> labels(n, -1);
  int label = 0;
  std::vector<int> stack;
  for (int i0 = 0; i0 < n; ++i0) {
    if (labels[i0] != -1 || !core[i0]) continue;
    int i = i0;
    while (true) {
      if (labels[i] == -1) {
        labels[i] = label;
        if (core[i]) {
          for (int j : nb[i]) {
            if (labels[j] == -1) stack.push_back(j);
          }
        }
      }
      if (stack.empty()) break;
      i = stack.back();
      stack.pop_back();
    }
    ++label;
  }
  return labels;
}

std::vector<int32_t> Cluster(const std::vector<Point2d>& p, double eps, int min_samples, int32_t* k = nullptr) {
  std::vector<int32_t> labels(p.size(), -7);
  DbscanScratch scratch;
  int32_t clusters = 0;
  EXPECT_EQ(Dbscan2d(p, eps, min_samples, &scratch, labels, &clusters), KernelStatus::kOk);
  if (k) *k = clusters;
  return labels;
}

TEST(Dbscan2d, LabelsFollowTheFirstPointOfEachCluster) {
  // Input order: B, A, B, C, A -> labels 0 (B), 1 (A), 0, 2 (C), 1.
  std::vector<Point2d> p = {{10, 0}, {0, 0}, {10.5, 0}, {20, 0}, {0.9, 0}};
  int32_t k = 0;
  const std::vector<int32_t> l = Cluster(p, 1.0, 1, &k);
  EXPECT_EQ(k, 3);
  EXPECT_EQ(l, (std::vector<int32_t>{0, 1, 0, 2, 1}));
}

TEST(Dbscan2d, PairsAtExactlyEpsAreNeighbours) {
  // A 3-4-5 triangle on a 0.2 m lattice: 1.0 m apart exactly in binary? (0.6, 0.8) is not exact in
  // binary, so use points on a power-of-two lattice where it is: (0, 0), (0.75, 1.0) -> 1.25, eps 1.25.
  std::vector<Point2d> p = {{0, 0}, {0.75, 1.0}, {3.0, 0}};
  const std::vector<int32_t> l = Cluster(p, 1.25, 1);
  EXPECT_EQ(l, (std::vector<int32_t>{0, 0, 1}));
}

TEST(Dbscan2d, ChainsTransitivelyWithMinSamplesOne) {
  std::vector<Point2d> p;
  for (int i = 0; i < 50; ++i) p.push_back({0.2 * i, 0.0});  // 10 m long, 0.2 m spacing
  p.push_back({0.0, 5.0});
  int32_t k = 0;
  const std::vector<int32_t> l = Cluster(p, 1.0, 1, &k);
  EXPECT_EQ(k, 2);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(l[i], 0);
  EXPECT_EQ(l[50], 1);
}

TEST(Dbscan2d, BorderPointsJoinTheLowestNumberedClusterAndIsolatedPointsAreNoise) {
  // Two groups of 4 (cores with min_samples 4) and a point 0.95 m from a core of each but with only 3
  // neighbours itself: a border point of both, given to cluster 0 (group B, listed first).
  std::vector<Point2d> p = {{2.2, 0},  {2.3, 0}, {2.4, 0}, {2.5, 0},  // B -> 0
                            {0.0, 0},  {0.1, 0}, {0.2, 0}, {0.3, 0},  // A -> 1
                            {1.25, 0}, {9, 9}};
  const std::vector<int32_t> l = Cluster(p, 1.0, 4);
  EXPECT_EQ(l, (std::vector<int32_t>{0, 0, 0, 0, 1, 1, 1, 1, 0, -1}));
  EXPECT_EQ(l, BruteForceDbscan(p, 1.0, 4));
}

TEST(Dbscan2d, EqualsBruteForceOnRandomPointSets) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 400);
    const double extent = 2.0 + (rng() % 300) / 10.0;
    const int min_samples = trial % 3 == 0 ? 1 : 1 + static_cast<int>(rng() % 6);
    std::uniform_real_distribution<double> u(-extent / 2, extent / 2);
    std::vector<Point2d> p(n);
    const bool lattice = trial % 4 == 1;  // frontier-like points on the 0.2 m lattice, many at exactly 1.0 m
    for (auto& q : p) {
      q = lattice ? Point2d{0.2 * std::floor(u(rng) / 0.2) + 0.37, 0.2 * std::floor(u(rng) / 0.2) - 1.13}
                  : Point2d{u(rng), u(rng)};
    }
    ASSERT_EQ(Cluster(p, 1.0, min_samples), BruteForceDbscan(p, 1.0, min_samples)) << "trial " << trial;
  }
}

TEST(Dbscan2d, EmptyInputHasNoClusters) {
  std::vector<Point2d> p;
  int32_t k = -1;
  EXPECT_TRUE(Cluster(p, 1.0, 1, &k).empty());
  EXPECT_EQ(k, 0);
}

TEST(Dbscan2d, RejectsANonPositiveEps) {
  std::vector<Point2d> p = {{0, 0}};
  std::vector<int32_t> l(1);
  DbscanScratch s;
  EXPECT_EQ(Dbscan2d(p, 0.0, 1, &s, l, nullptr), KernelStatus::kInvalidArgument);
}

TEST(Dbscan2d, RejectsAZeroMinSamples) {
  std::vector<Point2d> p = {{0, 0}};
  std::vector<int32_t> l(1);
  DbscanScratch s;
  EXPECT_EQ(Dbscan2d(p, 1.0, 0, &s, l, nullptr), KernelStatus::kInvalidArgument);
}

TEST(Dbscan2d, RejectsALabelSpanOfAnotherLength) {
  std::vector<Point2d> p = {{0, 0}, {1, 1}};
  std::vector<int32_t> l(1);
  DbscanScratch s;
  EXPECT_EQ(Dbscan2d(p, 1.0, 1, &s, l, nullptr), KernelStatus::kInvalidArgument);
}

}  // namespace
}  // namespace bn::kernels
