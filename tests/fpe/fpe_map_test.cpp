// The FPE map stage: grid sizing from the scene bounds, per-episode reset (object flags, goal classes,
// memory), and MapFrame on an analytic frame (floor + a wall, with a goal object painted on the wall).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "src/sim/fpe_map.h"

namespace bn {
namespace {

namespace k = bn::kernels;

bool OnLattice(double v, double res) { return std::abs(v / res - std::round(v / res)) < 1e-9; }

Aabb Box(float x0, float z0, float x1, float z1) {
  Aabb b;
  b.Extend({x0, 0.f, z0});
  b.Extend({x1, 2.7f, z1});
  return b;
}

TEST(FpeMap, FineGridCoversTheSceneOnTheVoxelLattice) {
  FpeMapParams p;
  const Vec3f cam{1.03f, 0.88f, 2.01f};
  const k::GridGeometry g = FpeFineGeometry(p, Box(-3.f, -2.f, 17.f, 13.f), cam);
  EXPECT_DOUBLE_EQ(g.resolution_m, 0.05);
  EXPECT_TRUE(OnLattice(g.origin_x_m, 0.05));
  EXPECT_TRUE(OnLattice(g.origin_y_m, 0.05));
  // The bounds in the mapper frame (x = X - X0, y = Z - Z0) plus the margin lie inside the grid.
  EXPECT_LE(g.origin_x_m, -3.0 - 1.03 - p.margin_m + 1e-9);
  EXPECT_LE(g.origin_y_m, -2.0 - 2.01 - p.margin_m + 1e-9);
  EXPECT_GE(g.origin_x_m + g.width * 0.05, 17.0 - 1.03 + p.margin_m - 1e-6);
  EXPECT_GE(g.origin_y_m + g.height * 0.05, 13.0 - 2.01 + p.margin_m - 1e-6);
  // ... and not much more: a 20 x 15 m house is about 420 x 320 cells.
  EXPECT_LE(g.width, 422);
  EXPECT_LE(g.height, 322);
}

TEST(FpeMap, HugeScenesGetAWindowAroundTheStart) {
  FpeMapParams p;
  p.max_extent_m = 40;
  const k::GridGeometry g = FpeFineGeometry(p, Box(-150.f, -10.f, 150.f, 10.f), {5.f, 0.88f, 0.f});
  EXPECT_LE(g.width * 0.05, 40.0 + 0.05 + 1e-9);
  EXPECT_LE(g.origin_x_m, -19.99);
  EXPECT_GE(g.origin_x_m + g.width * 0.05, 19.99);
  EXPECT_LT(g.height * 0.05, 21.1 + 1e-9);  // the short side is not padded to the cap
}

TEST(FpeMap, ResetFlagsObjectsByCategoryAndGoal) {
  const std::vector<std::string> names = {"wall", "chair", "bed", "book", "Chair"};
  const std::vector<int32_t> category = {-1, 0, 1, 2, 3, 1, 4};  // instance id -> category index
  FpeMapEpisodeInfo info;
  info.scene_bounds = Box(0.f, 0.f, 5.f, 5.f);
  info.initial_camera_world = {1.f, 0.88f, 1.f};
  info.object_category = &category;
  info.category_names = &names;
  info.goal_categories = {"chair"};
  FpeEpisodeMap m;
  ResetEpisodeMap(FpeMapParams{}, info, &m);
  ASSERT_EQ(m.objects.size(), category.size());
  EXPECT_EQ(m.object_flags[0], 0);                                           // no category
  EXPECT_EQ(m.object_flags[1], 0);                                           // wall: ignored
  EXPECT_EQ(m.object_flags[2], k::kObjectEligible | k::kObjectPaintTarget);  // chair: the goal
  EXPECT_EQ(m.object_flags[3], k::kObjectEligible);                          // bed
  EXPECT_EQ(m.object_flags[4], 0);                                           // book: ignored
  EXPECT_EQ(m.object_flags[6], k::kObjectEligible);                          // names match exactly
  EXPECT_EQ(m.goal_object[5], 1);
  EXPECT_FALSE(m.GoalSeen());
  m.objects[3].frames_accepted = 1;
  EXPECT_FALSE(m.GoalSeen());
  m.objects[5].frames_accepted = 1;
  EXPECT_TRUE(m.GoalSeen());
  // Everything starts unobserved.
  for (float v : m.nav_h) ASSERT_TRUE(std::isnan(v));
  for (float v : m.obstacle_min_h) ASSERT_TRUE(std::isinf(v));
  for (float v : m.traj_h) ASSERT_TRUE(std::isnan(v));
}

TEST(FpeMap, EpisodeMemoryOfATwentyByFifteenMetreHouseIsSmall) {
  const std::vector<std::string> names = {"chair"};
  const std::vector<int32_t> category(600, 0);
  FpeMapEpisodeInfo info;
  info.scene_bounds = Box(0.f, 0.f, 20.f, 15.f);
  info.initial_camera_world = {10.f, 0.88f, 7.f};
  info.object_category = &category;
  info.category_names = &names;
  FpeEpisodeMap m;
  ResetEpisodeMap(FpeMapParams{}, info, &m);
  // 16 bytes per 0.05 m cell (obstacle, navigable height/count, explored, trajectory, target) plus the
  // object memory: about 2.2 MB, far below the 16 MB budget.
  EXPECT_LT(m.Bytes(), size_t{3} << 20);
  EXPECT_GT(m.Bytes(), m.fine.cell_count() * 16);
}

// Planar depth for a camera at the mapper origin looking along -y (yaw 0): floor 0.88 m below, a wall 3 m ahead.
std::vector<float> FloorAndWall(const k::PinholeIntrinsics& ki) {
  std::vector<float> depth(static_cast<size_t>(ki.width_px) * ki.height_px);
  for (int r = 0; r < ki.height_px; ++r) {
    for (int c = 0; c < ki.width_px; ++c) {
      const double yc = ((ki.height_px - 1 - r) - ki.cy_px) / ki.focal_px;
      double d = 3.0;
      if (yc < 0) d = std::min(d, 0.88 / -yc);
      depth[static_cast<size_t>(r) * ki.width_px + c] = static_cast<float>(std::clamp(d, 0.5, 5.0));
    }
  }
  return depth;
}

TEST(FpeMap, FrameBuildsFloorWallTrajectoryAndTheGoalObject) {
  const std::vector<std::string> names = {"chair"};
  const std::vector<int32_t> category = {0, 0};
  FpeMapEpisodeInfo info;
  info.scene_bounds = Box(-4.f, -5.f, 4.f, 1.f);
  info.initial_camera_world = {0.f, 0.88f, 0.f};
  info.object_category = &category;
  info.category_names = &names;
  info.goal_categories = {"chair"};
  FpeEpisodeMap m;
  const FpeMapParams p;
  ResetEpisodeMap(p, info, &m);

  const k::PinholeIntrinsics ki = k::HabitatPinhole(160, 120, 79.0);
  const std::vector<float> depth = FloorAndWall(ki);
  // Instance 1 covers a 20 x 20 pixel patch of the wall (2 % of the image), instance 0 only 5 pixels.
  std::vector<int32_t> ids(depth.size(), -1);
  for (int r = 30; r < 50; ++r) {
    for (int c = 70; c < 90; ++c) ids[static_cast<size_t>(r) * 160 + c] = 1;
  }
  for (int c = 0; c < 5; ++c) ids[static_cast<size_t>(40) * 160 + c] = 0;
  FpeFrame f;
  f.depth_m = depth.data();
  f.instance_ids = ids.data();
  f.intrinsics = ki;
  f.camera = {0, 0, 0, 0};
  FpeMapScratch scratch;
  FpeProfile profile;
  MapFrame(p, f, &m, &scratch, &profile);

  EXPECT_EQ(m.frames, 1);
  EXPECT_EQ(m.points_outside_grid, 0);
  auto cell = [&](double x, double y) { return static_cast<size_t>(m.fine.CellY(y)) * m.fine.width + m.fine.CellX(x); };
  EXPECT_FALSE(std::isnan(m.traj_h[cell(0, 0)]));
  // Floor ahead is navigable (one fine column per 0.2 m voxel mean of the ray
  // samples, like the seed's navigable cloud); the wall at y = -3 is an obstacle; behind it nothing.
  int navigable_near = 0;
  for (double y = -2.2; y < -1.8; y += 0.05) {
    for (double x = -0.2; x < 0.2; x += 0.05) {
      const float h = m.nav_h[cell(x + 0.025, y + 0.025)];
      if (std::isnan(h)) continue;
      ++navigable_near;
      EXPECT_GT(h, -1.0f);  // inside the navigable band (the standing height mixes floor and wall-foot seeds)
      EXPECT_LT(h, -0.5f);
    }
  }
  EXPECT_GE(navigable_near, 2);
  EXPECT_TRUE(std::isfinite(m.obstacle_min_h[cell(0.0, -3.0)]) || std::isfinite(m.obstacle_min_h[cell(0.0, -2.99)]));
  EXPECT_TRUE(std::isnan(m.nav_h[cell(0.0, -3.5)]));
  EXPECT_TRUE(std::isinf(m.obstacle_min_h[cell(0.0, -3.5)]));
  EXPECT_EQ(m.explored[cell(0.0, -2.0)], 1);
  // The patch is accepted and paints the target layer on the wall; the 5-pixel one is below 0.1 %.
  EXPECT_TRUE(m.objects[1].seen());
  EXPECT_FALSE(m.objects[0].seen());
  EXPECT_TRUE(m.GoalSeen());
  size_t painted = 0;
  for (int32_t iy = 0; iy < m.fine.height; ++iy) {
    for (int32_t ix = 0; ix < m.fine.width; ++ix) {
      if (!m.target[static_cast<size_t>(iy) * m.fine.width + ix]) continue;
      ++painted;
      EXPECT_NEAR(m.fine.CenterY(iy), -3.0, 0.06);
      EXPECT_LT(std::abs(m.fine.CenterX(ix)), 0.5);
    }
  }
  EXPECT_GT(painted, 0u);
  EXPECT_EQ(profile.calls[static_cast<size_t>(FpeKernel::kVoxelMeans)], 1);

  // A frame without valid depth only extends the trajectory.
  const std::vector<float> none(depth.size(), 0.f);
  f.depth_m = none.data();
  f.camera = {0.5, -0.5, 0, 0};
  const std::vector<float> nav_before = m.nav_h;
  MapFrame(p, f, &m, &scratch, &profile);
  EXPECT_EQ(m.frames_without_depth, 1);
  EXPECT_FALSE(std::isnan(m.traj_h[cell(0.5, -0.5)]));
  for (size_t i = 0; i < nav_before.size(); ++i) {
    ASSERT_TRUE((std::isnan(nav_before[i]) && std::isnan(m.nav_h[i])) || nav_before[i] == m.nav_h[i]);
  }
}

}  // namespace
}  // namespace bn
