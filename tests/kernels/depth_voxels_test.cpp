#include "kernels/depth_voxels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/voxel_downsample.h"

namespace bn::kernels {
namespace {

// The reference: the materialised cloud and VoxelDownsample.
std::vector<Point3f> Reference(const std::vector<float>& depth, const PinholeIntrinsics& k, const MapCameraPose& pose,
                               const BackprojectParams& bp, float voxel_m) {
  std::vector<Point3f> pts(depth.size()), out(depth.size());
  std::vector<int32_t> idx(depth.size());
  std::size_t n = 0, nv = 0;
  EXPECT_EQ(BackprojectDepth(ConstGridView<float>(depth.data(), k.width_px, k.height_px), k, pose, bp, pts, idx, &n),
            KernelStatus::kOk);
  VoxelScratch s;
  EXPECT_EQ(VoxelDownsample(Span<const Point3f>(pts.data(), n), voxel_m, &s, out, &nv), KernelStatus::kOk);
  out.resize(nv);
  return out;
}

bool SameBits(const std::vector<Point3f>& a, const std::vector<Point3f>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Point3f)) == 0);
}

// A depth image of planes and blocks, like a room: piecewise smooth with edges, holes and out-of-range values.
std::vector<float> RandomDepth(std::mt19937& rng, int w, int h) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> d(static_cast<std::size_t>(w) * h);
  const float base = 0.3f + 4.0f * u(rng), gx = (u(rng) - 0.5f) * 0.02f, gy = (u(rng) - 0.5f) * 0.02f;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) d[static_cast<std::size_t>(r) * w + c] = base + gx * c + gy * r;
  }
  const int blocks = static_cast<int>(rng() % 12);
  for (int b = 0; b < blocks; ++b) {
    const int c0 = static_cast<int>(rng() % w), r0 = static_cast<int>(rng() % h);
    const int c1 = std::min(w, c0 + 1 + static_cast<int>(rng() % (w / 2 + 1)));
    const int r1 = std::min(h, r0 + 1 + static_cast<int>(rng() % (h / 2 + 1)));
    const float kind = u(rng);
    const float value = kind < 0.1f ? 0.0f : kind < 0.15f ? NAN : kind < 0.2f ? 9.0f : 0.2f + 5.0f * u(rng);
    for (int r = r0; r < r1; ++r) {
      for (int c = c0; c < c1; ++c) d[static_cast<std::size_t>(r) * w + c] = value + (u(rng) < 0.02f ? u(rng) : 0.0f);
    }
  }
  return d;
}

TEST(DepthVoxelMeans, EqualsBackprojectThenVoxelDownsampleBitForBitOnRandomFrames) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DepthVoxelScratch s;  // reused across frames, as in the map stage
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 8 + static_cast<int>(rng() % 200), h = 6 + static_cast<int>(rng() % 150);
    const PinholeIntrinsics k = HabitatPinhole(w, h, 40.0 + 80.0 * (u(rng) + 1.0) / 2.0);
    // Poses near the mapper origin (the zero planes cross the view) and far from it.
    const double scale = trial % 3 == 0 ? 0.05 : trial % 3 == 1 ? 3.0 : 40.0;
    const MapCameraPose pose{scale * u(rng), scale * u(rng), trial % 2 ? 0.0 : 0.3 * u(rng), M_PI * u(rng)};
    BackprojectParams bp;
    bp.pixel_stride = trial % 5 == 4 ? 3 : 1;
    const float voxel_m = trial % 7 == 6 ? 0.2f : trial % 11 == 10 ? 0.013f : 0.05f;
    const std::vector<float> depth = RandomDepth(rng, w, h);
    std::vector<Point3f> out(depth.size());
    std::size_t nv = 0, np = 0;
    ASSERT_EQ(
        DepthVoxelMeans(DepthFrame{ConstGridView<float>(depth.data(), w, h), k, pose, bp}, voxel_m, &s, out, &nv, &np),
        KernelStatus::kOk);
    out.resize(nv);
    const std::vector<Point3f> ref = Reference(depth, k, pose, bp, voxel_m);
    ASSERT_TRUE(SameBits(out, ref)) << "trial " << trial << ": " << nv << " vs " << ref.size() << " voxels";
  }
}

TEST(DepthVoxelMeans, RunsWiderThanThePrefixSumRangeStillMatch) {
  // A narrow field of view close to a wall: one 5 cm voxel spans about 300 columns, longer than the runs whose
  // sums come from the row's 32-bit running sums (128 columns), so those take the chunked sums.
  const int w = 640, h = 12;
  const PinholeIntrinsics k = HabitatPinhole(w, h, 20.0);
  std::vector<float> depth(static_cast<std::size_t>(w) * h, 0.31f);
  for (int c = 0; c < w; ++c) depth[static_cast<std::size_t>(5) * w + c] = 0.31f + 0.0001f * static_cast<float>(c % 7);
  for (double yaw : {0.0, 0.7, -2.1}) {
    const MapCameraPose pose{1.3, -0.6, 1.0, yaw};  // away from the zero planes: fixed-point sums
    DepthVoxelScratch s;
    std::vector<Point3f> out(depth.size());
    std::size_t nv = 0;
    ASSERT_EQ(DepthVoxelMeans(DepthFrame{ConstGridView<float>(depth.data(), w, h), k, pose, {}}, 0.05f, &s, out, &nv,
                              nullptr),
              KernelStatus::kOk);
    out.resize(nv);
    EXPECT_LT(nv, 40u);  // a few voxels per row: the runs are long
    EXPECT_TRUE(SameBits(out, Reference(depth, k, pose, BackprojectParams{}, 0.05f))) << "yaw " << yaw;
  }
}

TEST(DepthVoxelMeans, FarFromTheOriginTheMeansStillMatch) {
  // 50,000 km out: beyond the fixed-point range (and where the 21-bit keys wrap), every voxel is summed in
  // double, as the reference does.
  std::mt19937 rng(3);
  const PinholeIntrinsics k = HabitatPinhole(64, 48, 79.0);
  const std::vector<float> depth = RandomDepth(rng, 64, 48);
  const MapCameraPose pose{5e7, -2e7, 1.0, 0.4};
  DepthVoxelScratch s;
  std::vector<Point3f> out(depth.size());
  std::size_t nv = 0;
  ASSERT_EQ(DepthVoxelMeans(DepthFrame{ConstGridView<float>(depth.data(), 64, 48), k, pose, {}}, 0.05f, &s, out, &nv,
                            nullptr),
            KernelStatus::kOk);
  out.resize(nv);
  EXPECT_TRUE(SameBits(out, Reference(depth, k, pose, BackprojectParams{}, 0.05f)));
}

TEST(DepthVoxelMeans, CountsValidPixelsAndRejectsBadArguments) {
  const PinholeIntrinsics k = HabitatPinhole(4, 2, 90.0);
  std::vector<float> depth = {1.0f, 1.0f, 0.0f, 7.0f, 1.0f, NAN, 2.0f, 2.0f};
  DepthVoxelScratch s;
  std::vector<Point3f> out(8);
  std::size_t nv = 0, np = 0;
  const DepthFrame frame{ConstGridView<float>(depth.data(), 4, 2), k, MapCameraPose{}, {}};
  ASSERT_EQ(DepthVoxelMeans(frame, 0.05f, &s, out, &nv, &np), KernelStatus::kOk);
  EXPECT_EQ(np, 5u);
  EXPECT_GE(nv, 1u);
  std::vector<Point3f> one(1);
  EXPECT_EQ(DepthVoxelMeans(frame, 0.05f, &s, one, &nv, &np), KernelStatus::kBufferTooSmall);
  EXPECT_EQ(DepthVoxelMeans(frame, 0.0f, &s, out, &nv, &np), KernelStatus::kInvalidArgument);
  DepthFrame bad = frame;
  bad.pose.x_m = NAN;
  EXPECT_EQ(DepthVoxelMeans(bad, 0.05f, &s, out, &nv, &np), KernelStatus::kInvalidArgument);
  bad = frame;
  bad.depth_m = ConstGridView<float>(depth.data(), 2, 4);
  EXPECT_EQ(DepthVoxelMeans(bad, 0.05f, &s, out, &nv, &np), KernelStatus::kInvalidArgument);
}

}  // namespace
}  // namespace bn::kernels
