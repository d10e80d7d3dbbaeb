#include "kernels/depth_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace bn::kernels {
namespace {

TEST(HabitatPinhole, MatchesTheSeedIntrinsics) {
  const PinholeIntrinsics k = HabitatPinhole(640, 480, 79.0);
  EXPECT_NEAR(k.focal_px, 320.0 / std::tan(39.5 * M_PI / 180.0), 1e-3);
  EXPECT_NEAR(k.focal_px, 388.19, 0.01);
  EXPECT_FLOAT_EQ(k.cx_px, 319.5f);
  EXPECT_FLOAT_EQ(k.cy_px, 239.5f);
}

struct Frame {
  PinholeIntrinsics k;
  std::vector<float> depth;
  ConstGridView<float> view() const { return ConstGridView<float>(depth.data(), k.width_px, k.height_px); }
};

Frame MakeFrame(int w, int h, float hfov, float d) {
  Frame f;
  f.k = HabitatPinhole(w, h, hfov);
  f.depth.assign(static_cast<std::size_t>(w) * h, d);
  return f;
}

TEST(BackprojectDepth, OpticalAxisPointLiesAheadOfTheCamera) {
  // 3x3 image: the centre pixel (r=1, c=1) is on the optical axis (cx = cy = 1).
  Frame f = MakeFrame(3, 3, 90.0f, 0.0f);
  f.depth[4] = 2.0f;
  std::vector<Point3f> pts(9);
  std::vector<int32_t> idx(9);
  std::size_t n = 0;
  MapCameraPose pose{1.0, -2.0, 0.0, 0.0};
  ASSERT_EQ(BackprojectDepth(f.view(), f.k, pose, {}, pts, idx, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(idx[0], 4);
  // Yaw 0 looks along Habitat -Z = mapper -y.
  EXPECT_FLOAT_EQ(pts[0].x, 1.0f);
  EXPECT_FLOAT_EQ(pts[0].y, -4.0f);
  EXPECT_FLOAT_EQ(pts[0].h, 0.0f);
}

TEST(BackprojectDepth, YawTurnsLeftAndImageRowsGoDown) {
  Frame f = MakeFrame(3, 3, 90.0f, 0.0f);  // f = 1.5 px, c = (1, 1)
  f.depth[0 * 3 + 2] = 3.0f;               // top-right pixel: right of and above the axis
  std::vector<Point3f> pts(9);
  std::size_t n = 0;
  const double yaw = M_PI / 2;  // facing Habitat -X = mapper -x
  ASSERT_EQ(BackprojectDepth(f.view(), f.k, MapCameraPose{0, 0, 0.5, yaw}, {}, pts, {}, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 1u);
  const float xc = (2 - 1) * 3.0f / 1.5f;            // 2 m to the right
  const float yc = ((3 - 1 - 0) - 1) * 3.0f / 1.5f;  // 2 m up
  // A camera facing Habitat -X has its right along Habitat -Z = mapper -y: x = -d, y = -xc.
  EXPECT_NEAR(pts[0].x, -3.0f, 1e-5);
  EXPECT_NEAR(pts[0].y, -xc, 1e-5);
  EXPECT_NEAR(pts[0].h, 0.5f + yc, 1e-6);
}

TEST(BackprojectDepth, AppliesTheSeedValidRange) {
  Frame f = MakeFrame(6, 1, 90.0f, 0.0f);
  f.depth = {0.09f, 0.1f, 4.9f, 4.9001f, std::numeric_limits<float>::quiet_NaN(), 0.0f};
  std::vector<Point3f> pts(6);
  std::vector<int32_t> idx(6);
  std::size_t n = 0;
  ASSERT_EQ(BackprojectDepth(f.view(), f.k, {}, {}, pts, idx, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 2u);
  EXPECT_EQ(idx[0], 1);
  EXPECT_EQ(idx[1], 2);
}

TEST(BackprojectDepth, InverseProjectionRecoversThePixel) {
  Frame f = MakeFrame(64, 48, 79.0f, 0.0f);
  for (std::size_t i = 0; i < f.depth.size(); ++i) f.depth[i] = 0.5f + static_cast<float>(i % 37) * 0.1f;
  std::vector<Point3f> pts(f.depth.size());
  std::vector<int32_t> idx(f.depth.size());
  std::size_t n = 0;
  const MapCameraPose pose{0.3, -1.2, 0.05, 0.7};
  ASSERT_EQ(BackprojectDepth(f.view(), f.k, pose, {}, pts, idx, &n), KernelStatus::kOk);
  ASSERT_EQ(n, f.depth.size());
  for (std::size_t i = 0; i < n; ++i) {
    // Back into the camera: undo translation and yaw, then the seed's geometry.py:40-53 projection.
    const double dx = pts[i].x - pose.x_m, dy = pts[i].y - pose.y_m;
    const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
    const double xc = c * dx - s * dy;  // camera right
    const double zc = s * dx + c * dy;  // camera z (= -depth)
    const double yc = pts[i].h - pose.h_m;
    const double depth = -zc;
    const double u = xc * f.k.focal_px / depth + f.k.cx_px;
    const double v = -yc * f.k.focal_px / depth + f.k.cy_px;
    EXPECT_NEAR(u, idx[i] % 64, 1e-3);
    EXPECT_NEAR(v, idx[i] / 64, 1e-3);
    EXPECT_NEAR(depth, f.depth[idx[i]], 1e-5);
  }
}

TEST(BackprojectDepth, StrideSamplesEveryNthRowAndColumn) {
  Frame f = MakeFrame(5, 4, 79.0f, 1.0f);
  std::vector<Point3f> pts(6);
  std::vector<int32_t> idx(6);
  std::size_t n = 0;
  BackprojectParams p;
  p.pixel_stride = 2;
  ASSERT_EQ(BackprojectDepth(f.view(), f.k, {}, p, pts, idx, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 6u);  // rows 0, 2 x columns 0, 2, 4
  EXPECT_EQ(idx[5], 2 * 5 + 4);
}

TEST(BackprojectDepth, RejectsAShapeThatDiffersFromTheIntrinsics) {
  Frame f = MakeFrame(4, 4, 79.0f, 1.0f);
  PinholeIntrinsics other = HabitatPinhole(5, 4, 79.0);
  std::vector<Point3f> pts(20);
  std::size_t n = 0;
  EXPECT_EQ(BackprojectDepth(f.view(), other, {}, {}, pts, {}, &n), KernelStatus::kInvalidArgument);
}

TEST(BackprojectDepth, RejectsAZeroStride) {
  Frame f = MakeFrame(4, 4, 79.0f, 1.0f);
  std::vector<Point3f> pts(16);
  std::size_t n = 0;
  BackprojectParams p;
  p.pixel_stride = 0;
  EXPECT_EQ(BackprojectDepth(f.view(), f.k, {}, p, pts, {}, &n), KernelStatus::kInvalidArgument);
}

TEST(BackprojectDepth, ReportsATooSmallOutput) {
  Frame f = MakeFrame(4, 4, 79.0f, 1.0f);
  std::vector<Point3f> pts(15);
  std::size_t n = 0;
  EXPECT_EQ(BackprojectDepth(f.view(), f.k, {}, {}, pts, {}, &n), KernelStatus::kBufferTooSmall);
}

TEST(MapPoseFromHabitat, SwapsHeightIntoTheThirdComponent) {
  const MapCameraPose p = MapPoseFromHabitat(1.0, 0.88, -3.0, 0.25, 0.5, 0.88, -1.0);
  EXPECT_DOUBLE_EQ(p.x_m, 0.5);
  EXPECT_DOUBLE_EQ(p.y_m, -2.0);
  EXPECT_DOUBLE_EQ(p.h_m, 0.0);
  EXPECT_DOUBLE_EQ(p.yaw_rad, 0.25);
}

}  // namespace
}  // namespace bn::kernels
