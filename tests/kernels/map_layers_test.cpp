#include "kernels/map_layers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <tuple>
#include <vector>

namespace bn::kernels {
namespace {

// Owns the buffers behind a FineLayers.
struct OwnedLayers {
  std::vector<float> obst, nav;
  std::vector<uint16_t> count;
  std::vector<uint8_t> expl;
  FineLayers layers;
  explicit OwnedLayers(GridGeometry g) {
    const std::size_t n = g.cell_count();
    obst.resize(n);
    nav.resize(n);
    count.resize(n);
    expl.resize(n);
    layers.geometry = g;
    layers.obstacle_min_h = GridView<float>(obst.data(), g.width, g.height);
    layers.nav_h = GridView<float>(nav.data(), g.width, g.height);
    layers.nav_count = GridView<uint16_t>(count.data(), g.width, g.height);
    layers.explored = GridView<uint8_t>(expl.data(), g.width, g.height);
    ResetFineLayers(layers);
  }
};

TEST(AccumulateScenePoints, AppliesTheSeedHeightBands) {
  OwnedLayers L(GridGeometry{0.0, 0.0, 0.05, 10, 1});
  // x = cell centre of cells 0..6.
  std::vector<Point3f> pts = {
      {0.025f, 0.01f, -1.0f},   // not in the scene (h must be > -1.0)
      {0.075f, 0.01f, -0.99f},  // scene, not obstacle
      {0.125f, 0.01f, -0.7f},   // obstacle needs h > -0.7
      {0.175f, 0.01f, -0.69f},  // obstacle
      {0.225f, 0.01f, 0.79f},   // obstacle
      {0.275f, 0.01f, 0.8f},    // above the ceiling: dropped
      {0.175f, 0.01f, -0.3f},   // higher obstacle in cell 3: the minimum stays -0.69
      {0.6f, 0.01f, 0.0f},      // outside the 10 cells
  };
  SceneUpdateStats st;
  AccumulateScenePoints(pts, HeightBands{}, L.layers, &st);
  EXPECT_EQ(st.explored_points, 5u);
  EXPECT_EQ(st.obstacle_points, 3u);
  EXPECT_EQ(st.outside_grid, 1u);
  EXPECT_EQ(L.expl[0], 0);
  EXPECT_EQ(L.expl[1], 1);
  EXPECT_FALSE(std::isfinite(L.obst[1]));
  EXPECT_FALSE(std::isfinite(L.obst[2]));
  EXPECT_FLOAT_EQ(L.obst[3], -0.69f);
  EXPECT_FLOAT_EQ(L.obst[4], 0.79f);
  EXPECT_EQ(L.expl[5], 0);
}

// The seed's navigable rule written out directly with a std::map of 0.2 m voxels. group_runs: sum
// consecutive kept samples of one ray in the same voxel first and add the run (the kernel's grouping before
// its order-free sums, whose bits it must keep); else add sample by sample.
void ReferenceNavRays(const std::vector<Point3f>& pts, double ax, double ay, const HeightBands& b, int n_samples,
                      float voxel, std::vector<float>* nav, std::vector<uint16_t>* count, const GridGeometry& g,
                      bool group_runs = false) {
  std::vector<Point3f> seeds;
  double sum = 0;
  for (const Point3f& p : pts) {
    if (p.h < b.nav_seed_max_h) {
      seeds.push_back(p);
      sum += p.h;
    }
  }
  const double standing = seeds.empty() ? b.default_standing_h : static_cast<float>(sum / seeds.size());
  std::map<std::tuple<long, long, long>, std::tuple<double, double, double, int>> vox;
  std::vector<std::tuple<long, long, long>> order;
  using Key = std::tuple<long, long, long>;
  for (const Point3f& s : seeds) {
    Key run_key{};
    bool in_run = false;
    double rx = 0, ry = 0, rh = 0;
    auto flush = [&] {
      if (!in_run) return;
      auto& v = vox[run_key];
      std::get<0>(v) += rx;
      std::get<1>(v) += ry;
      std::get<2>(v) += rh;
      rx = ry = rh = 0;
      in_run = false;
    };
    for (int k = 0; k < n_samples; ++k) {
      if (k % 64 == 0) flush();  // the kernel computes samples in batches of 64; runs end with a batch
      // numpy.linspace: start + k * ((stop - start) / (num - 1)), the last sample set to stop.
      const double div = n_samples - 1;
      double px = k * ((s.x - ax) / div) + ax, py = k * ((s.y - ay) / div) + ay,
             ph = k * ((s.h - standing) / div) + standing;
      if (k == n_samples - 1) {
        px = s.x;
        py = s.y;
        ph = s.h;
      }
      if (!(ph > b.nav_band_min_h && ph < b.nav_band_max_h)) continue;
      const float fx = static_cast<float>(px), fy = static_cast<float>(py), fh = static_cast<float>(ph);
      auto key = std::make_tuple(static_cast<long>(std::floor(fx / voxel)), static_cast<long>(std::floor(fy / voxel)),
                                 static_cast<long>(std::floor(fh / voxel)));
      auto it = vox.find(key);
      if (it == vox.end()) {
        order.push_back(key);
        it = vox.emplace(key, std::make_tuple(0.0, 0.0, 0.0, 0)).first;
      }
      std::get<3>(it->second) += 1;
      if (!group_runs) {
        std::get<0>(it->second) += fx;
        std::get<1>(it->second) += fy;
        std::get<2>(it->second) += fh;
        continue;
      }
      if (!in_run || key != run_key) {
        flush();
        run_key = key;
        in_run = true;
      }
      rx += fx;
      ry += fy;
      rh += fh;
    }
    flush();
  }
  for (const auto& key : order) {
    const auto& v = vox[key];
    const double c = std::get<3>(v);
    const float mx = static_cast<float>(std::get<0>(v) / c), my = static_cast<float>(std::get<1>(v) / c),
                mh = static_cast<float>(std::get<2>(v) / c);
    const long ix = static_cast<long>(std::floor((mx - g.origin_x_m) / g.resolution_m));
    const long iy = static_cast<long>(std::floor((my - g.origin_y_m) / g.resolution_m));
    if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) continue;
    const std::size_t i = static_cast<std::size_t>(iy) * g.width + ix;
    if ((*count)[i] == 0) {
      (*nav)[i] = mh;
      (*count)[i] = 1;
    } else {
      (*count)[i] += 1;
      (*nav)[i] += (mh - (*nav)[i]) / static_cast<float>((*count)[i]);
    }
  }
}

TEST(AccumulateNavigableRays, MatchesTheSeedRuleOnRandomFrames) {
  const GridGeometry g{-4.0, -4.0, 0.05, 160, 160};
  OwnedLayers L(g);
  std::vector<float> ref_nav(g.cell_count(), NAN);
  std::vector<uint16_t> ref_count(g.cell_count(), 0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> xy(-3.5f, 3.5f), floor_h(-0.92f, -0.84f), wall_h(-0.8f, 0.7f);
  NavRayScratch scratch;
  for (int frame = 0; frame < 5; ++frame) {
    std::vector<Point3f> pts;
    for (int i = 0; i < 3000; ++i) pts.push_back({xy(rng), xy(rng), floor_h(rng)});
    for (int i = 0; i < 1000; ++i) pts.push_back({xy(rng), xy(rng), wall_h(rng)});
    const double ax = 0.3 * frame - 0.5, ay = -0.2 * frame;
    NavRayStats st;
    AccumulateNavigableRays(pts, ax, ay, HeightBands{}, NavRayParams{}, &scratch, L.layers, &st);
    ReferenceNavRays(pts, ax, ay, HeightBands{}, 25, 0.2f, &ref_nav, &ref_count, g);
    EXPECT_GT(st.voxels, 100u);
    EXPECT_EQ(st.outside_grid, 0u);
  }
  for (std::size_t i = 0; i < g.cell_count(); ++i) {
    ASSERT_EQ(L.count[i], ref_count[i]) << i;
    if (ref_count[i] > 0) {
      EXPECT_FLOAT_EQ(L.nav[i], ref_nav[i]) << i;
    } else {
      EXPECT_TRUE(std::isnan(L.nav[i]));
    }
  }
}

// Bit for bit the seed's grouped sums, with the agent on the mapper frame's zero planes (where the kernel
// keeps the grouping) and away from them, for 25 samples and for more than one batch of 64.
TEST(AccumulateNavigableRays, EqualsTheRunGroupedRuleBitForBit) {
  const GridGeometry g{-6.0, -6.0, 0.05, 240, 240};
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> xy(-5.0f, 5.0f), floor_h(-0.95f, -0.82f), low(-0.6f, -0.41f);
  for (int n_samples : {25, 150}) {
    OwnedLayers L(g);
    std::vector<float> ref_nav(g.cell_count(), NAN);
    std::vector<uint16_t> ref_count(g.cell_count(), 0);
    NavRayScratch scratch;
    NavRayParams params;
    params.samples_per_ray = n_samples;
    for (int frame = 0; frame < 8; ++frame) {
      std::vector<Point3f> pts;
      for (int i = 0; i < 1500; ++i) pts.push_back({xy(rng), xy(rng), floor_h(rng)});
      for (int i = 0; i < 300; ++i) pts.push_back({xy(rng), xy(rng), low(rng)});
      // Seeds a hair off the plane x = 0 with the agent on it: samples of ~1e-13 m share voxels with samples
      // of ~0.1 m, where the double sums round (the float means rarely show it) and the kernel groups runs.
      for (int i = 0; i < 300; ++i) pts.push_back({1e-12f * xy(rng), xy(rng), floor_h(rng)});
      for (int i = 0; i < 300; ++i) pts.push_back({0.04f * xy(rng), xy(rng), floor_h(rng)});
      const double ax = frame < 4 ? 0.0 : 1.3 * frame - 6.0, ay = frame < 4 ? -0.3 * frame : 2.1 - 0.4 * frame;
      AccumulateNavigableRays(pts, ax, ay, HeightBands{}, params, &scratch, L.layers, nullptr);
      ReferenceNavRays(pts, ax, ay, HeightBands{}, n_samples, 0.2f, &ref_nav, &ref_count, g, true);
    }
    ASSERT_EQ(L.count, ref_count);
    ASSERT_EQ(0, std::memcmp(L.nav.data(), ref_nav.data(), ref_nav.size() * sizeof(float)));
  }
}

TEST(AccumulateNavigableRays, FrameWithoutSeedsAddsNothing) {
  OwnedLayers L(GridGeometry{-1.0, -1.0, 0.05, 40, 40});
  std::vector<Point3f> pts = {{0.5f, 0.5f, 0.0f}, {0.2f, 0.1f, -0.3f}};
  NavRayScratch scratch;
  NavRayStats st;
  AccumulateNavigableRays(pts, 0.0, 0.0, HeightBands{}, NavRayParams{}, &scratch, L.layers, &st);
  EXPECT_EQ(st.seeds, 0u);
  EXPECT_EQ(st.voxels, 0u);
  EXPECT_FLOAT_EQ(st.standing_h, -0.8f);
}

TEST(AccumulateNavigableRays, OneSeedStraightAheadMarksTheFloorBetween) {
  // Agent at the origin, one floor seed 1 m ahead at h = -0.88. Standing height = -0.88, every sample is
  // in the band; samples every 1/24 m fall into the 0.2 m voxels [0,0.2), [0.2,0.4), ... along +x.
  const GridGeometry g{-1.0, -1.0, 0.05, 60, 60};
  OwnedLayers L(g);
  std::vector<Point3f> pts = {{1.0f, 0.01f, -0.88f}};
  NavRayScratch scratch;
  NavRayStats st;
  AccumulateNavigableRays(pts, 0.0, 0.01, HeightBands{}, NavRayParams{}, &scratch, L.layers, &st);
  EXPECT_EQ(st.samples_kept, 25u);
  EXPECT_EQ(st.voxels, 6u);  // x in [0, 0.2) ... [0.8, 1.0) and the seed itself at 1.0
  int marked = 0;
  for (uint16_t c : L.count) marked += c > 0;
  EXPECT_EQ(marked, 6);
  // The first voxel holds samples k = 0..4 (x = 0 .. 4/24): mean x = 2/24 -> fine cell floor((1 + 0.0833)/0.05).
  const int ix = static_cast<int>(std::floor((2.0 / 24 + 1.0) / 0.05));
  const int iy = static_cast<int>(std::floor((0.01 + 1.0) / 0.05));
  EXPECT_EQ(L.count[iy * 60 + ix], 1);
  EXPECT_NEAR(L.nav[iy * 60 + ix], -0.88f, 1e-6);
}

TEST(HeightBands, InstructNavOriginalThresholds) {
  const HeightBands b = HeightBands::InstructNavOriginal();
  EXPECT_FLOAT_EQ(b.nav_seed_max_h, -0.8f);
  EXPECT_FLOAT_EQ(b.nav_band_max_h, -0.6f);
  EXPECT_FLOAT_EQ(HeightBands::Scrutinized().nav_band_max_h, -0.5f);
}

TEST(MarkTrajectory, WritesTheCameraHeightUnderTheCamera) {
  const GridGeometry g{0.0, 0.0, 0.05, 10, 10};
  std::vector<float> traj(100, NAN);
  EXPECT_TRUE(MarkTrajectory(MapCameraPose{0.12, 0.31, 0.02, 0}, g, GridView<float>(traj.data(), 10, 10)));
  EXPECT_FLOAT_EQ(traj[6 * 10 + 2], 0.02f);
  EXPECT_FALSE(MarkTrajectory(MapCameraPose{0.6, 0.0, 0.0, 0}, g, GridView<float>(traj.data(), 10, 10)));
}

TEST(CollectNavigableCells, RowMajorOrderAndCapacity) {
  std::vector<float> nav(12, NAN);
  nav[5] = -0.9f;
  nav[1] = -0.9f;
  nav[11] = -0.8f;
  std::vector<int32_t> cells(3);
  std::size_t n = 0;
  ASSERT_EQ(CollectNavigableCells(ConstGridView<float>(nav.data(), 4, 3), cells, &n), KernelStatus::kOk);
  ASSERT_EQ(n, 3u);
  EXPECT_EQ(cells[0], 1);
  EXPECT_EQ(cells[1], 5);
  EXPECT_EQ(cells[2], 11);
  std::vector<int32_t> small(2);
  EXPECT_EQ(CollectNavigableCells(ConstGridView<float>(nav.data(), 4, 3), small, &n), KernelStatus::kBufferTooSmall);
}

TEST(NavigableBounds, OptionallyIncludesObstacles) {
  std::vector<float> nav(20, NAN), obst(20, INFINITY);
  nav[1 * 5 + 2] = -0.9f;
  obst[3 * 5 + 4] = -0.5f;
  ConstGridView<float> n(nav.data(), 5, 4), o(obst.data(), 5, 4);
  CellBounds a = NavigableBounds(n, o, false);
  EXPECT_TRUE(a.valid);
  EXPECT_EQ(a.max_x, 2);
  CellBounds b = NavigableBounds(n, o, true);
  EXPECT_EQ(b.max_x, 4);
  EXPECT_EQ(b.max_y, 3);
  EXPECT_EQ(b.min_y, 1);
}

TEST(ValidateFineLayers, RejectsAMismatchedLayer) {
  OwnedLayers L(GridGeometry{0, 0, 0.05, 4, 4});
  EXPECT_EQ(ValidateFineLayers(L.layers), KernelStatus::kOk);
  L.layers.explored.width = 3;
  EXPECT_EQ(ValidateFineLayers(L.layers), KernelStatus::kInvalidArgument);
}

}  // namespace
}  // namespace bn::kernels
