#include "kernels/voxel_downsample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <vector>

namespace bn::kernels {
namespace {

TEST(VoxelDownsample, MeansPerOriginAlignedVoxelInFirstSeenOrder) {
  std::vector<Point3f> pts = {{0.01f, 0.01f, 0.01f}, {0.2f, 0.0f, 0.0f}, {0.03f, 0.04f, 0.02f}, {-0.01f, 0.0f, 0.0f}};
  std::vector<Point3f> out(4);
  std::size_t n = 0;
  VoxelScratch s;
  ASSERT_EQ(VoxelDownsample(pts, 0.05f, &s, out, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 3u);
  EXPECT_FLOAT_EQ(out[0].x, 0.02f);  // points 0 and 2
  EXPECT_FLOAT_EQ(out[0].y, 0.025f);
  EXPECT_FLOAT_EQ(out[1].x, 0.2f);
  EXPECT_FLOAT_EQ(out[2].x, -0.01f);  // floor(-0.2) = -1: its own voxel
}

TEST(VoxelDownsample, EqualsAMapBasedReferenceOnRandomClouds) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  VoxelScratch s;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Point3f> pts(1 + rng() % 5000);
    for (auto& p : pts) p = {u(rng), u(rng), u(rng) * 0.3f};
    std::map<std::tuple<long, long, long>, std::tuple<double, double, double, int>> ref;
    std::vector<std::tuple<long, long, long>> order;
    for (const auto& p : pts) {
      auto k = std::make_tuple(static_cast<long>(std::floor(p.x / 0.05f)), static_cast<long>(std::floor(p.y / 0.05f)),
                               static_cast<long>(std::floor(p.h / 0.05f)));
      auto it = ref.find(k);
      if (it == ref.end()) {
        order.push_back(k);
        it = ref.emplace(k, std::make_tuple(0.0, 0.0, 0.0, 0)).first;
      }
      std::get<0>(it->second) += p.x;
      std::get<1>(it->second) += p.y;
      std::get<2>(it->second) += p.h;
      std::get<3>(it->second) += 1;
    }
    std::vector<Point3f> out(pts.size());
    std::size_t n = 0;
    ASSERT_EQ(VoxelDownsample(pts, 0.05f, &s, out, &n), KernelStatus::kOk);
    ASSERT_EQ(n, order.size());
    for (std::size_t i = 0; i < n; ++i) {
      const auto& v = ref[order[i]];
      const double c = std::get<3>(v);
      ASSERT_EQ(out[i].x, static_cast<float>(std::get<0>(v) / c));
      ASSERT_EQ(out[i].y, static_cast<float>(std::get<1>(v) / c));
      ASSERT_EQ(out[i].h, static_cast<float>(std::get<2>(v) / c));
    }
  }
}

TEST(VoxelDownsample, RejectsANonPositiveVoxel) {
  std::vector<Point3f> pts(1), out(1);
  std::size_t n = 0;
  VoxelScratch s;
  EXPECT_EQ(VoxelDownsample(pts, 0.0f, &s, out, &n), KernelStatus::kInvalidArgument);
}

TEST(VoxelDownsample, ReportsATooSmallOutput) {
  std::vector<Point3f> pts = {{0, 0, 0}, {1, 1, 1}}, out(1);
  std::size_t n = 0;
  VoxelScratch s;
  EXPECT_EQ(VoxelDownsample(pts, 0.05f, &s, out, &n), KernelStatus::kBufferTooSmall);
}

}  // namespace
}  // namespace bn::kernels
