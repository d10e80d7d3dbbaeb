// Micro-benchmarks of the FPE map stage on rendered frames (see bench/README.md, "Map stage").
//   build/bin/map_bench --benchmark_filter=MapFrame
// The fixture renders 32 views (640x480, random yaw) in procedural house 0 of seed 1 once; every benchmark
// maps those 32 frames per iteration into one episode map whose origin is the first view. Times are the
// benchmark thread's CPU time (Google Benchmark's default), which other processes on the cores do not move;
// `frame_ms` is CPU milliseconds per frame. Under valgrind --tool=callgrind the same binary gives instruction
// counts (bench/README.md has the command).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "bench/bench_scenes.h"
#include "kernels/depth_projection.h"
#include "kernels/depth_voxels.h"
#include "kernels/map_layers.h"
#include "kernels/seen_objects.h"
#include "kernels/voxel_downsample.h"
#include "src/core/parallel.h"
#include "src/core/repo_paths.h"
#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"
#include "src/render/renderer.h"
#include "src/render/test_scenes.h"
#include "src/sim/fpe_map.h"
#include "src/sim/instructnav_memory.h"
#include "src/sim/kernel_check.h"

namespace bn {
namespace {

constexpr int kFrames = 32;
namespace k = bn::kernels;

struct Frames {
  CameraSpec camera;
  k::PinholeIntrinsics intrinsics;
  std::vector<float> depth;  // [kFrames][H][W]
  std::vector<int32_t> ids;  // [kFrames][H][W]
  std::vector<k::MapCameraPose> poses;
  Aabb bounds;
  Vec3f initial_camera;
  std::vector<int32_t> object_category;
  std::vector<std::string> category_names;
  std::string goal;
  bool ok = false;
};

const Frames& TheFrames() {
  static const Frames frames = [] {
    Frames f;
    auto config = LoadHouseConfig(FindRepoFile("configs/house_rooms.yaml"));
    if (!config.ok()) return f;
    auto house = GenerateHouse(*config, 1, 0);
    if (!house.ok()) return f;
    auto mesh = std::make_shared<const SceneMesh>(std::move(house->mesh));
    auto scene = RenderScene::Build(mesh);
    if (!scene.ok()) return f;
    const std::vector<AgentPose> poses = SampleViewPoses(**scene, 0.f, kFrames, 1);
    auto renderer = BatchRenderer::Create(f.camera, kFrames, false);
    if (poses.size() != kFrames || !renderer.ok()) return f;
    const std::vector<const RenderScene*> scenes(kFrames, scene->get());
    if (!(*renderer)->Render(scenes.data(), poses.data(), nullptr, kFrames).ok()) return f;
    const size_t pixels = static_cast<size_t>(f.camera.width) * f.camera.height;
    f.depth.assign((*renderer)->depth(0), (*renderer)->depth(0) + kFrames * pixels);
    f.ids.assign((*renderer)->semantic(0), (*renderer)->semantic(0) + kFrames * pixels);
    const CameraIntrinsics ki = IntrinsicsOf(f.camera);
    f.intrinsics = {f.camera.width, f.camera.height, ki.f_px, ki.cx, ki.cy};
    f.bounds = mesh->bounds;
    f.initial_camera = CameraPositionOf(f.camera, poses[0]);
    for (const AgentPose& p : poses) {
      const Vec3f c = CameraPositionOf(f.camera, p);
      f.poses.push_back(
          k::MapPoseFromHabitat(c.x, c.y, c.z, p.yaw_rad, f.initial_camera.x, f.initial_camera.y, f.initial_camera.z));
    }
    BuildCategoryTable(*mesh, &f.object_category, &f.category_names);
    f.goal = "chair";
    f.ok = true;
    return f;
  }();
  return frames;
}

FpeFrame FrameAt(const Frames& f, int i) {
  const size_t pixels = static_cast<size_t>(f.camera.width) * f.camera.height;
  FpeFrame frame;
  frame.depth_m = f.depth.data() + i * pixels;
  frame.instance_ids = f.ids.data() + i * pixels;
  frame.intrinsics = f.intrinsics;
  frame.camera = f.poses[static_cast<size_t>(i)];
  return frame;
}

void ResetMap(const Frames& f, const FpeMapParams& params, FpeEpisodeMap* map) {
  FpeMapEpisodeInfo info;
  info.scene_bounds = f.bounds;
  info.initial_camera_world = f.initial_camera;
  info.object_category = &f.object_category;
  info.category_names = &f.category_names;
  info.goal_categories = {f.goal};
  ResetEpisodeMap(params, info, map);
}

void Finish(benchmark::State& state) {
  state.counters["frame_ms"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames * 1e-3,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The map-stage benchmarks' loop: every iteration resets the episode map, calls `on_reset(map)`, then runs
// MapFrame on each of the 32 frames followed by `after_frame(frame, map, &scratch)`.
template <typename OnReset, typename AfterFrame>
void TimeMapStage(benchmark::State& state, const FpeMapParams& params, OnReset on_reset, AfterFrame after_frame) {
  const Frames& f = TheFrames();
  if (!f.ok) return state.SkipWithError("fixture failed");
  FpeEpisodeMap map;
  FpeMapScratch scratch;
  for (auto _ : state) {
    ResetMap(f, params, &map);
    on_reset(map);
    for (int i = 0; i < kFrames; ++i) {
      const FpeFrame frame = FrameAt(f, i);
      MapFrame(params, frame, &map, &scratch, nullptr);
      after_frame(frame, map, &scratch);
    }
    benchmark::DoNotOptimize(map.nav_h.data());
  }
  Finish(state);
}

// The whole map stage; arg 0: track_target_only (1 = FPE's config, 0 = every eligible class, as SHF and
// InstructNav-GT map).
void BM_MapFrame(benchmark::State& state) {
  FpeMapParams params;
  params.track_target_only = state.range(0) != 0;
  TimeMapStage(
      state, params, [](const FpeEpisodeMap&) {}, [](const FpeFrame&, const FpeEpisodeMap&, FpeMapScratch*) {});
}
BENCHMARK(BM_MapFrame)->ArgName("target_only")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// InstructNav-GT's map stage: MapFrame (every eligible class) then its entity memory's ObserveFrame. Arg 1:
// the memory takes the accepted instances' cells from MapFrame's seen-object pass (collect_object_cells, what
// the policy runs); 0: ObserveFrame back-projects the frame again for them.
void BM_MapAndObserve(benchmark::State& state) {
  FpeMapParams params;
  params.collect_object_cells = state.range(0) != 0;
  InstructNavMemory memory;
  InstructNavMemoryScratch memory_scratch;
  TimeMapStage(
      state, params, [&](const FpeEpisodeMap& map) { ResetInstructNavMemory(map, &memory); },
      [&](const FpeFrame& frame, const FpeEpisodeMap& map, FpeMapScratch* scratch) {
        ObserveFrame(params, frame, map, nullptr, -1, &memory_scratch, &memory, scratch);
        benchmark::DoNotOptimize(memory.cells.data());
      });
}
BENCHMARK(BM_MapAndObserve)->ArgName("collect")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The seen-object pass alone on the 32 frames, as MapFrame calls it; arg 0: track_target_only (1 = FPE's
// config), arg 1: collect_object_cells (InstructNav-GT's memory). The objects are reset every iteration.
void BM_SeenObjects(benchmark::State& state) {
  const Frames& f = TheFrames();
  if (!f.ok) return state.SkipWithError("fixture failed");
  FpeMapParams params;
  params.track_target_only = state.range(0) != 0;
  const bool collect = state.range(1) != 0;
  params.collect_object_cells = collect;
  FpeEpisodeMap map;
  ResetMap(f, params, &map);
  k::SeenObjectScratch scratch;
  std::vector<int32_t> accepted(map.objects.size());
  std::vector<uint64_t> cells;
  for (auto _ : state) {
    std::fill(map.objects.begin(), map.objects.end(), k::SeenObject{});
    for (int i = 0; i < kFrames; ++i) {
      const FpeFrame frame = FrameAt(f, i);
      size_t n = 0;
      BN_KERNEL_CHECK(k::AccumulateSeenObjects(
          k::ConstGridView<int32_t>(frame.instance_ids, f.intrinsics.width_px, f.intrinsics.height_px),
          DepthFrameOf(params, frame), map.object_flags, params.object_rule, map.fine,
          k::GridView<uint8_t>(map.target.data(), map.fine.width, map.fine.height), map.objects, &scratch, accepted, &n,
          collect ? &cells : nullptr));
      benchmark::DoNotOptimize(cells.data());
    }
  }
  Finish(state);
}
BENCHMARK(BM_SeenObjects)
    ->ArgNames({"target_only", "collect"})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond);

// Back-projection + 0.05 m voxel means as two passes over a materialised cloud (the reference kernels).
void BM_BackprojectThenVoxelDownsample(benchmark::State& state) {
  const Frames& f = TheFrames();
  if (!f.ok) return state.SkipWithError("fixture failed");
  const size_t pixels = static_cast<size_t>(f.camera.width) * f.camera.height;
  std::vector<k::Point3f> points(pixels), voxels(pixels);
  std::vector<int32_t> pixel_index(pixels);
  k::VoxelScratch scratch;
  for (auto _ : state) {
    for (int i = 0; i < kFrames; ++i) {
      const FpeFrame fr = FrameAt(f, i);
      size_t n = 0, nv = 0;
      BN_KERNEL_CHECK(k::BackprojectDepth(k::ConstGridView<float>(fr.depth_m, f.camera.width, f.camera.height),
                                          f.intrinsics, fr.camera, k::BackprojectParams{}, points, pixel_index, &n));
      BN_KERNEL_CHECK(k::VoxelDownsample(k::Span<const k::Point3f>(points.data(), n), 0.05f, &scratch, voxels, &nv));
      benchmark::DoNotOptimize(voxels.data());
    }
  }
  Finish(state);
}
BENCHMARK(BM_BackprojectThenVoxelDownsample)->Unit(benchmark::kMillisecond);

// The same voxel means in one pass over the depth image (what MapFrame runs).
void BM_DepthVoxelMeans(benchmark::State& state) {
  const Frames& f = TheFrames();
  if (!f.ok) return state.SkipWithError("fixture failed");
  const size_t pixels = static_cast<size_t>(f.camera.width) * f.camera.height;
  std::vector<k::Point3f> voxels(pixels);
  k::DepthVoxelScratch scratch;
  for (auto _ : state) {
    for (int i = 0; i < kFrames; ++i) {
      const FpeFrame fr = FrameAt(f, i);
      size_t nv = 0, np = 0;
      const k::DepthFrame frame{
          k::ConstGridView<float>(fr.depth_m, f.camera.width, f.camera.height), f.intrinsics, fr.camera, {}};
      BN_KERNEL_CHECK(k::DepthVoxelMeans(frame, 0.05f, &scratch, voxels, &nv, &np));
      benchmark::DoNotOptimize(voxels.data());
    }
  }
  Finish(state);
}
BENCHMARK(BM_DepthVoxelMeans)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bn
