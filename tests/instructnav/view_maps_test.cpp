// InstructNav's camera-based value maps and the exact 3-D nearest-point kernel they use, against brute-force
// references (the seed's torch.cdist and project_to_camera written out directly).
#include "kernels/view_maps.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kernels/nearest_points.h"

namespace bn::kernels {
namespace {

std::vector<Point3f> RandomPoints(std::mt19937& rng, size_t n, float extent, float h_lo, float h_hi) {
  std::uniform_real_distribution<float> xy(-extent, extent), h(h_lo, h_hi);
  std::vector<Point3f> p(n);
  for (auto& q : p) q = {xy(rng), xy(rng), h(rng)};
  return p;
}

// torch.cdist(A, B).min(dim=1) in double, rounded to float.
std::vector<float> BruteNearest(const std::vector<Point3f>& q, const std::vector<Point3f>& s) {
  std::vector<float> out(q.size(), kInfiniteDistance);
  for (size_t i = 0; i < q.size(); ++i) {
    double best = INFINITY;
    for (const Point3f& p : s) {
      const double dx = static_cast<double>(q[i].x) - p.x, dy = static_cast<double>(q[i].y) - p.y,
                   dh = static_cast<double>(q[i].h) - p.h;
      best = std::min(best, dx * dx + dy * dy + dh * dh);
    }
    if (!s.empty()) out[i] = static_cast<float>(std::sqrt(best));
  }
  return out;
}

TEST(NearestPointDistance3d, EqualsBruteForceOnRandomClouds) {
  std::mt19937 rng(11);
  for (size_t n : {1u, 2u, 7u, 9u, 100u, 2000u}) {
    const auto sources = RandomPoints(rng, n, 3.0f, -1.0f, 0.8f);
    const auto queries = RandomPoints(rng, 500, 5.0f, -0.9f, -0.85f);
    PointTree tree;
    BuildPointTree(sources, &tree);
    std::vector<float> out(queries.size());
    ASSERT_EQ(NearestPointDistance3d(tree, queries, kInfiniteDistance, out), KernelStatus::kOk);
    EXPECT_EQ(out, BruteNearest(queries, sources)) << n << " sources";
  }
}

TEST(NearestPointDistance3d, DuplicatesAndCollinearPoints) {
  // Many equal coordinates on the split axis must not lose points on either side of a split.
  std::vector<Point3f> sources;
  for (int i = 0; i < 50; ++i) sources.push_back({0.5f, static_cast<float>(i % 5) * 0.05f, -0.88f});
  for (int i = 0; i < 30; ++i) sources.push_back({static_cast<float>(i) * 0.05f, 0.0f, -0.88f});
  std::mt19937 rng(3);
  const auto queries = RandomPoints(rng, 300, 2.0f, -1.0f, 0.0f);
  PointTree tree;
  BuildPointTree(sources, &tree);
  std::vector<float> out(queries.size());
  ASSERT_EQ(NearestPointDistance3d(tree, queries, kInfiniteDistance, out), KernelStatus::kOk);
  EXPECT_EQ(out, BruteNearest(queries, sources));
}

TEST(NearestPointDistance3d, CutOffGivesInfinityAndKeepsTheBoundary) {
  std::vector<Point3f> sources = {{0, 0, 0}};
  std::vector<Point3f> queries = {{0.5f, 0, 0}, {0.25f, 0, 0}, {0.75f, 0, 0}};
  PointTree tree;
  BuildPointTree(sources, &tree);
  std::vector<float> out(3);
  ASSERT_EQ(NearestPointDistance3d(tree, queries, 0.5, out), KernelStatus::kOk);
  EXPECT_EQ(out[0], 0.5f);
  EXPECT_EQ(out[1], 0.25f);
  EXPECT_EQ(out[2], kInfiniteDistance);
}

TEST(NearestPointDistance3d, EmptyTreeAndLengthMismatch) {
  PointTree tree;
  BuildPointTree({}, &tree);
  std::vector<Point3f> queries = {{1, 2, 3}};
  std::vector<float> out(1, 0.f);
  EXPECT_EQ(NearestPointDistance3d(tree, queries, kInfiniteDistance, out), KernelStatus::kOk);
  EXPECT_EQ(out[0], kInfiniteDistance);
  std::vector<float> wrong(2);
  EXPECT_EQ(NearestPointDistance3d(tree, queries, kInfiniteDistance, wrong), KernelStatus::kInvalidArgument);
}

TEST(FarthestNearestPointDistance3d, IsTheMaximumOfAllNearestDistances) {
  std::mt19937 rng(17);
  for (size_t n : {1u, 5u, 300u, 3000u}) {
    const auto sources = RandomPoints(rng, n, 2.0f, -1.0f, 0.8f);
    const auto queries = RandomPoints(rng, 2000, 6.0f, -0.9f, -0.85f);
    PointTree tree;
    BuildPointTree(sources, &tree);
    const std::vector<float> d = BruteNearest(queries, sources);
    EXPECT_EQ(FarthestNearestPointDistance3d(tree, queries), *std::max_element(d.begin(), d.end())) << n;
  }
  PointTree empty;
  BuildPointTree({}, &empty);
  std::vector<Point3f> q = {{0, 0, 0}};
  EXPECT_EQ(FarthestNearestPointDistance3d(empty, q), -1.0f);
}

// project_to_camera + the filter of get_action_affordance, written the code's way: a rotation matrix for
// the camera (Habitat camera frame: x right, y up, looking along -z) and its inverse extrinsic.
std::vector<uint8_t> BruteInView(const std::vector<Point3f>& pts, const PinholeIntrinsics& k,
                                 const MapCameraPose& cam) {
  // Camera axes in the mapper frame (x, y, h) for a Habitat yaw: right, up and backward (+z_cam).
  const double c = std::cos(cam.yaw_rad), s = std::sin(cam.yaw_rad);
  const double right[3] = {c, -s, 0}, up[3] = {0, 0, 1}, back[3] = {s, c, 0};
  std::vector<uint8_t> out(pts.size(), 0);
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d[3] = {pts[i].x - cam.x_m, pts[i].y - cam.y_m, pts[i].h - cam.h_m};
    const double X = right[0] * d[0] + right[1] * d[1] + right[2] * d[2];
    const double Y = up[0] * d[0] + up[1] * d[1] + up[2] * d[2];
    const double Z = back[0] * d[0] + back[1] * d[1] + back[2] * d[2];
    const double depth = -Z;
    if (!(depth > 1.5 && depth < 2.5)) continue;
    const int u = static_cast<int>(X * k.focal_px / depth + k.cx_px);
    const int v = static_cast<int>(-Y * k.focal_px / depth - k.cy_px + k.cy_px * 2 - 1);
    out[i] = u >= 0 && u < k.cx_px * 2 && v >= 0 && v < k.cy_px * 2;
  }
  return out;
}

TEST(PointsInView, MatchesTheProjectionWrittenAsMatrices) {
  const PinholeIntrinsics k = HabitatPinhole(640, 480, 79);
  std::mt19937 rng(5);
  const auto pts = RandomPoints(rng, 20000, 4.0f, -1.2f, 0.9f);
  for (double yaw : {0.0, 0.3, -1.2, M_PI / 2, 2.9}) {
    const MapCameraPose cam{0.4, -0.2, 0.05, yaw};
    std::vector<uint8_t> mask(pts.size());
    size_t n = 0;
    ASSERT_EQ(PointsInView(pts, k, cam, {}, mask, &n), KernelStatus::kOk);
    EXPECT_EQ(mask, BruteInView(pts, k, cam)) << yaw;
    EXPECT_GT(n, 0u);
  }
}

TEST(PointsInView, ForwardIsAlongMinusZAndTheBandIsOpen) {
  // Yaw 0 looks along Habitat -Z, i.e. mapper -y. Floor points 0.88 m below the camera.
  const PinholeIntrinsics k = HabitatPinhole(640, 480, 79);
  const MapCameraPose cam{0, 0, 0, 0};
  std::vector<Point3f> pts = {{0, -2.0f, -0.88f},      // ahead, depth 2: in
                              {0, 2.0f, -0.88f},       // behind
                              {-2.0f, 0, -0.88f},      // left
                              {0, -1.5f, -0.88f},      // depth exactly 1.5: out (strict)
                              {0, -2.5f, -0.88f},      // depth 2.5: out
                              {1.9f, -2.0f, -0.88f}};  // outside the horizontal field of view
  std::vector<uint8_t> mask(pts.size());
  size_t n = 0;
  ASSERT_EQ(PointsInView(pts, k, cam, {}, mask, &n), KernelStatus::kOk);
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 0, 0, 0, 0, 0}));
  // Turn_Left (+90 deg) sees the point on the left, Turn_Right the one on the right, Turn_Around the one behind.
  MapCameraPose left = cam;
  left.yaw_rad += ViewTurnYawOffsetRad(ViewTurn::kLeft);
  ASSERT_EQ(PointsInView(pts, k, left, {}, mask, &n), KernelStatus::kOk);
  EXPECT_EQ(mask, (std::vector<uint8_t>{0, 0, 1, 0, 0, 0}));
  MapCameraPose around = cam;
  around.yaw_rad += ViewTurnYawOffsetRad(ViewTurn::kAround);
  ASSERT_EQ(PointsInView(pts, k, around, {}, mask, &n), KernelStatus::kOk);
  EXPECT_EQ(mask, (std::vector<uint8_t>{0, 1, 0, 0, 0, 0}));
  std::vector<Point3f> right_pt = {{2.0f, 0, -0.88f}};
  std::vector<uint8_t> m1(1);
  MapCameraPose right = cam;
  right.yaw_rad += ViewTurnYawOffsetRad(ViewTurn::kRight);
  ASSERT_EQ(PointsInView(right_pt, k, right, {}, m1, &n), KernelStatus::kOk);
  EXPECT_EQ(m1[0], 1);
}

TEST(PointsInView, TruncationKeepsTheFirstColumnAndDropsTheLast) {
  // u = int(X f / d + cx): -0.5 truncates to 0 (kept, as numpy's astype does); u in [639, 640) is dropped.
  const PinholeIntrinsics k = HabitatPinhole(640, 480, 79);
  const MapCameraPose cam{0, 0, 0, 0};
  const double d = 2.0;
  auto at_u = [&](double u) {
    return Point3f{static_cast<float>((u - k.cx_px) * d / k.focal_px), static_cast<float>(-d), -0.88f};
  };
  std::vector<Point3f> pts = {at_u(-0.5), at_u(-1.5), at_u(638.5), at_u(639.2)};
  std::vector<uint8_t> mask(pts.size());
  size_t n = 0;
  ASSERT_EQ(PointsInView(pts, k, cam, {}, mask, &n), KernelStatus::kOk);
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 0, 1, 0}));
}

TEST(PointsInView, BadArguments) {
  std::vector<Point3f> pts(2);
  std::vector<uint8_t> mask(1);
  size_t n = 0;
  EXPECT_EQ(PointsInView(pts, HabitatPinhole(64, 48, 79), {}, {}, mask, &n), KernelStatus::kInvalidArgument);
  std::vector<uint8_t> ok(2);
  EXPECT_EQ(PointsInView(pts, PinholeIntrinsics{}, {}, {}, ok, &n), KernelStatus::kInvalidArgument);
}

// The whole action map against brute force: F by the matrix projection, d_F by cdist, then 1 - minmax(d)
// zeroed beyond 0.1 m.
TEST(ViewActionValueMap, EqualsBruteForceOnRandomNavigablePoints) {
  const PinholeIntrinsics k = HabitatPinhole(320, 240, 79);
  std::mt19937 rng(9);
  // A floor of random navigable points (0.05 m lattice centres with a little height noise).
  std::vector<Point3f> nav;
  std::uniform_real_distribution<float> noise(-0.02f, 0.02f);
  for (int ix = -60; ix < 60; ++ix) {
    for (int iy = -60; iy < 60; ++iy) {
      if (rng() % 3 == 0) continue;
      nav.push_back({(ix + 0.5f) * 0.05f, (iy + 0.5f) * 0.05f, -0.88f + noise(rng)});
    }
  }
  const MapCameraPose cam{0.1, 0.05, 0.0, 0.7};
  for (ViewTurn turn : {ViewTurn::kForward, ViewTurn::kLeft, ViewTurn::kRight, ViewTurn::kAround}) {
    MapCameraPose turned = cam;
    turned.yaw_rad += ViewTurnYawOffsetRad(turn);
    const std::vector<uint8_t> mask = BruteInView(nav, k, turned);
    std::vector<Point3f> f;
    for (size_t i = 0; i < nav.size(); ++i) {
      if (mask[i]) f.push_back(nav[i]);
    }
    ASSERT_FALSE(f.empty());
    const std::vector<float> d = BruteNearest(nav, f);
    float mn = INFINITY, mx = -INFINITY;
    for (float v : d) mn = std::min(mn, v), mx = std::max(mx, v);
    std::vector<float> want(nav.size());
    for (size_t i = 0; i < nav.size(); ++i) want[i] = d[i] > 0.1f ? 0.f : 1.f - (d[i] - mn) / (mx - mn + 1e-6f);

    ViewMapScratch scratch;
    std::vector<float> got(nav.size());
    ASSERT_EQ(ViewActionValueMap(nav, k, cam, turn, {}, 0.1f, Normalization::kCodeMinMax, &scratch, got),
              KernelStatus::kOk);
    size_t positive = 0;
    for (size_t i = 0; i < nav.size(); ++i) {
      ASSERT_NEAR(got[i], want[i], 1e-6) << i;
      positive += got[i] > 0;
    }
    EXPECT_GE(positive, f.size());
  }
}

TEST(ViewActionValueMap, NothingInViewGivesZeros) {
  // Every navigable point is behind the camera.
  const PinholeIntrinsics k = HabitatPinhole(64, 48, 79);
  std::vector<Point3f> nav = {{0, 1.0f, -0.88f}, {0, 2.0f, -0.88f}};
  ViewMapScratch scratch;
  std::vector<float> out = {7.f, 7.f};
  ASSERT_EQ(ViewActionValueMap(nav, k, {}, ViewTurn::kForward, {}, 0.1f, Normalization::kCodeMinMax, &scratch, out),
            KernelStatus::kOk);
  EXPECT_EQ(out, (std::vector<float>{0.f, 0.f}));
}

TEST(CloudProximityValueMap, IntuitionMapEqualsBruteForce) {
  std::mt19937 rng(21);
  std::vector<Point3f> nav;
  for (int ix = -40; ix < 40; ++ix) {
    for (int iy = -40; iy < 40; ++iy) nav.push_back({(ix + 0.5f) * 0.05f, (iy + 0.5f) * 0.05f, -0.88f});
  }
  // A view cloud: floor points in a wedge plus walls at every height.
  std::vector<Point3f> cloud = RandomPoints(rng, 3000, 1.5f, -0.9f, 0.9f);
  PointTree tree;
  BuildPointTree(cloud, &tree);
  std::vector<float> scratch, got(nav.size());
  ASSERT_EQ(CloudProximityValueMap(nav, tree, 0.1f, Normalization::kCodeMinMax, &scratch, got), KernelStatus::kOk);
  const std::vector<float> d = BruteNearest(nav, cloud);
  float mn = INFINITY, mx = -INFINITY;
  for (float v : d) mn = std::min(mn, v), mx = std::max(mx, v);
  size_t positive = 0;
  for (size_t i = 0; i < nav.size(); ++i) {
    const float want = d[i] > 0.1f ? 0.f : 1.f - (d[i] - mn) / (mx - mn + 1e-6f);
    ASSERT_NEAR(got[i], want, 1e-6) << i;
    positive += got[i] > 0;
  }
  EXPECT_GT(positive, 0u);
  EXPECT_LT(positive, nav.size());
  PointTree empty;
  BuildPointTree({}, &empty);
  ASSERT_EQ(CloudProximityValueMap(nav, empty, 0.1f, Normalization::kCodeMinMax, &scratch, got), KernelStatus::kOk);
  for (float v : got) ASSERT_EQ(v, 0.f);
  // A cloud that no navigable point comes within 0.1 m of: zeros too.
  std::vector<Point3f> far = {{10.f, 10.f, 0.f}, {11.f, 10.f, 0.5f}};
  PointTree far_tree;
  BuildPointTree(far, &far_tree);
  ASSERT_EQ(CloudProximityValueMap(nav, far_tree, 0.1f, Normalization::kCodeMinMax, &scratch, got), KernelStatus::kOk);
  for (float v : got) ASSERT_EQ(v, 0.f);
}

TEST(NavigablePoints3d, CellCentresAtTheNavigableHeight) {
  GridGeometry g;
  g.origin_x_m = -1.0;
  g.origin_y_m = 2.0;
  g.resolution_m = 0.05;
  g.width = 4;
  g.height = 3;
  std::vector<float> nav_h(12, NAN);
  nav_h[1 * 4 + 2] = -0.87f;
  nav_h[2 * 4 + 0] = -0.9f;
  std::vector<int32_t> cells = {6, 8};
  std::vector<Point3f> out(2);
  ASSERT_EQ(NavigablePoints3d(g, ConstGridView<float>(nav_h.data(), 4, 3), cells, out), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(out[0].x, -1.0f + 2.5f * 0.05f);
  EXPECT_FLOAT_EQ(out[0].y, 2.0f + 1.5f * 0.05f);
  EXPECT_EQ(out[0].h, -0.87f);
  EXPECT_FLOAT_EQ(out[1].x, -1.0f + 0.5f * 0.05f);
  EXPECT_EQ(out[1].h, -0.9f);
  std::vector<Point3f> wrong(1);
  EXPECT_EQ(NavigablePoints3d(g, ConstGridView<float>(nav_h.data(), 4, 3), cells, wrong),
            KernelStatus::kInvalidArgument);
}

}  // namespace
}  // namespace bn::kernels
