// InstructNav's memory beyond FPE's map: entities in first-seen order (the DCoN's 'observed object' list),
// per-instance fine cells (the Landmark's semantic map) and the scan views (intuition clouds and panorama
// tiles), on analytic frames mapped by FPE's MapFrame.
#include "src/sim/instructnav_memory.h"

#include <gtest/gtest.h>

#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/voxel_downsample.h"

namespace bn {
namespace {

namespace k = bn::kernels;

constexpr int kW = 64, kH = 48;

// Instances: 1 wall (ignored), 2 chair (goal), 3 bed, 4 chair (goal), 5 sofa.
const std::vector<std::string> kNames = {"wall", "chair", "bed", "sofa"};
const std::vector<int32_t> kCategory = {-1, 0, 1, 2, 1, 3};

struct Fixture {
  FpeMapParams params;
  FpeEpisodeMap map;
  FpeMapScratch map_scratch;
  InstructNavMemory memory;
  InstructNavMemoryScratch scratch;
  std::vector<float> depth = std::vector<float>(kW * kH, 2.0f);
  std::vector<int32_t> ids = std::vector<int32_t>(kW * kH, 1);
  std::vector<uint8_t> rgb = std::vector<uint8_t>(kW * kH * 3, 0);

  // collect_cells: MapFrame lists the accepted instances' cells for ObserveFrame (what InstructNav-GT runs).
  explicit Fixture(bool collect_cells = false) {
    params.collect_object_cells = collect_cells;
    FpeMapEpisodeInfo info;
    info.scene_bounds.Extend({-5.f, 0.f, -5.f});
    info.scene_bounds.Extend({5.f, 2.7f, 5.f});
    info.initial_camera_world = {0.f, 0.88f, 0.f};
    info.object_category = &kCategory;
    info.category_names = &kNames;
    info.goal_categories = {"chair"};
    ResetEpisodeMap(params, info, &map);
    ResetInstructNavMemory(map, &memory);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 7);
  }
  // Columns [c0, c1) of the image show instance id.
  void Paint(int c0, int c1, int32_t id) {
    for (int r = 0; r < kH; ++r) {
      for (int c = c0; c < c1; ++c) ids[static_cast<size_t>(r) * kW + c] = id;
    }
  }
  FpeFrame Frame(double yaw = 0) const {
    FpeFrame f;
    f.depth_m = depth.data();
    f.instance_ids = ids.data();
    f.intrinsics = k::HabitatPinhole(kW, kH, 79);
    f.camera = {0, 0, 0, yaw};
    return f;
  }
  // reuse: hand ObserveFrame the MapFrame scratch of the same frame (what the policy does).
  void Observe(int view = -1, double yaw = 0, bool reuse = false) {
    const FpeFrame f = Frame(yaw);
    MapFrame(params, f, &map, &map_scratch, nullptr);
    ObserveFrame(params, f, map, view >= 0 ? rgb.data() : nullptr, view, &scratch, &memory,
                 reuse ? &map_scratch : nullptr);
  }
};

TEST(InstructNavMemory, EntitiesInFirstSeenOrderWithTheirClasses) {
  Fixture fx;
  fx.Paint(0, 20, 3);   // bed
  fx.Paint(20, 40, 2);  // chair
  fx.Paint(40, 50, 5);  // sofa
  fx.Observe();
  EXPECT_EQ(fx.memory.entities, (std::vector<int32_t>{2, 3, 5}));  // ascending within a frame; the wall is ignored
  // The next frame sees a second chair and the bed again: only the new instance joins, at the end.
  fx.Paint(0, 20, 4);
  fx.Paint(20, 40, 3);
  fx.Observe(-1, 0.5);
  EXPECT_EQ(fx.memory.entities, (std::vector<int32_t>{2, 3, 5, 4}));
  EXPECT_EQ(ObservedObjectNames(fx.memory, kCategory, kNames),
            (std::vector<std::string>{"chair", "bed", "sofa", "chair"}));
}

TEST(InstructNavMemory, GoalClassCellsEqualFpesTargetLayer) {
  Fixture fx;
  fx.Paint(0, 20, 2);
  fx.Paint(20, 40, 3);
  fx.Paint(44, 64, 4);
  fx.Observe();
  fx.Paint(0, 64, 1);
  fx.Paint(10, 30, 4);
  fx.Observe(-1, -0.7);
  std::vector<uint8_t> chair, bed, none;
  const size_t n_chair = EntityClassSeeds(fx.memory, fx.map, kCategory, kNames, {"chair"}, &chair);
  EXPECT_GT(n_chair, 10u);
  EXPECT_EQ(chair, fx.map.target);  // FPE paints exactly the goal instances' cells
  EXPECT_GT(EntityClassSeeds(fx.memory, fx.map, kCategory, kNames, {"bed"}, &bed), 5u);
  std::vector<uint8_t> both;
  const size_t n_both = EntityClassSeeds(fx.memory, fx.map, kCategory, kNames, {"bed", "chair"}, &both);
  size_t set_both = 0;
  for (size_t i = 0; i < both.size(); ++i) {
    EXPECT_EQ(both[i], chair[i] | bed[i]);
    set_both += both[i];
  }
  EXPECT_EQ(n_both, set_both);
  // Exact names only: the stripped or spaced spellings of the code's parser match nothing.
  EXPECT_EQ(EntityClassSeeds(fx.memory, fx.map, kCategory, kNames, {"Chair"}, &none), 0u);
  EXPECT_EQ(EntityClassSeeds(fx.memory, fx.map, kCategory, kNames, {"None"}, &none), 0u);
  for (uint8_t v : none) ASSERT_EQ(v, 0);
}

TEST(InstructNavMemory, ReusingMapFramesPointsGivesTheSameMemory) {
  // reuse: MapFrame's voxel means; collected: also the cells MapFrame's seen-object pass listed.
  Fixture recompute, reuse, collected(true);
  const Fixture* reusing[] = {&reuse, &collected};
  for (Fixture* fx : {&recompute, &reuse, &collected}) {
    fx->Paint(0, 20, 3);
    fx->Paint(20, 40, 2);
  }
  const double yaws[] = {0, 0.5, 1.0, -0.7};
  for (int i = 0; i < 4; ++i) {
    if (i == 2) {
      for (Fixture* fx : {&recompute, &reuse, &collected}) fx->Paint(40, 60, 4);
    }
    recompute.Observe(i, yaws[i], false);
    reuse.Observe(i, yaws[i], true);
    collected.Observe(i, yaws[i], true);
    EXPECT_FALSE(collected.map_scratch.accepted_cells.empty());
    EXPECT_TRUE(reuse.map_scratch.accepted_cells.empty());
  }
  EXPECT_EQ(collected.map.target, recompute.map.target);  // FPE's own map does not change
  for (const Fixture* fx : reusing) {
    EXPECT_EQ(fx->memory.entities, recompute.memory.entities);
    EXPECT_EQ(fx->memory.cells, recompute.memory.cells);
    EXPECT_FALSE(fx->memory.cells.empty());
    for (int v = 0; v < 4; ++v) {
      const auto& a = fx->memory.view_clouds[static_cast<size_t>(v)];
      const auto& b = recompute.memory.view_clouds[static_cast<size_t>(v)];
      ASSERT_EQ(a.size(), b.size()) << "view " << v;
      ASSERT_FALSE(a.empty());
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].x, b[i].x);
        EXPECT_EQ(a[i].y, b[i].y);
        EXPECT_EQ(a[i].h, b[i].h);
      }
    }
  }
}

TEST(InstructNavMemory, ScanViewsKeepTheFramesVoxelCloudAndRgb) {
  Fixture fx;
  fx.Observe(3);
  ASSERT_EQ(fx.memory.view_captured[3], 1);
  EXPECT_EQ(fx.memory.view_captured[2], 0);
  EXPECT_EQ(fx.memory.view_rgb[3], fx.rgb);
  // The cloud is the frame's 0.05 m voxel means (the code's current_pcd), all heights.
  std::vector<k::Point3f> pts(kW * kH), vox(kW * kH);
  std::vector<int32_t> idx(kW * kH);
  size_t n = 0, nv = 0;
  ASSERT_EQ(k::BackprojectDepth(k::ConstGridView<float>(fx.depth.data(), kW, kH), k::HabitatPinhole(kW, kH, 79), {}, {},
                                pts, idx, &n),
            k::KernelStatus::kOk);
  k::VoxelScratch vs;
  ASSERT_EQ(k::VoxelDownsample(k::Span<const k::Point3f>(pts.data(), n), 0.05f, &vs, vox, &nv), k::KernelStatus::kOk);
  ASSERT_EQ(fx.memory.view_clouds[3].size(), nv);
  float lo = 1e9f, hi = -1e9f;
  for (size_t i = 0; i < nv; ++i) {
    EXPECT_EQ(fx.memory.view_clouds[3][i].x, vox[i].x);
    EXPECT_EQ(fx.memory.view_clouds[3][i].h, vox[i].h);
    lo = std::min(lo, vox[i].h), hi = std::max(hi, vox[i].h);
  }
  EXPECT_LT(lo, -0.5f);  // floor-level and head-level wall points alike
  EXPECT_GT(hi, 0.5f);
  // A frame without valid depth gives an empty cloud; a new scan forgets the old views.
  std::fill(fx.depth.begin(), fx.depth.end(), 0.f);
  fx.Observe(5);
  EXPECT_EQ(fx.memory.view_captured[5], 1);
  EXPECT_TRUE(fx.memory.view_clouds[5].empty());
  ClearScanViews(&fx.memory);
  EXPECT_EQ(fx.memory.view_captured[3], 0);
  EXPECT_TRUE(fx.memory.view_clouds[3].empty());
  EXPECT_GT(fx.memory.Bytes(), 0u);
}

}  // namespace
}  // namespace bn
