// Micro-benchmarks of the batch renderer on the synthetic apartment (see bench/README.md).
//   build/bin/render_bench --benchmark_filter=Render
// Arguments: (width, height, threads, subdivisions). Rates are per second of wall time (UseRealTime),
// because the renderer runs on TBB workers.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include "bench/bench_scenes.h"
#include "src/core/parallel.h"
#include "src/render/renderer.h"

namespace bn {
namespace {

constexpr int kSlots = 32;

// Scenes are built once per subdivision level and reused by every benchmark.
const SceneViews& SceneFor(int subdivisions) {
  static std::map<int, SceneViews> cache;
  auto it = cache.find(subdivisions);
  if (it != cache.end()) return it->second;
  ApartmentOptions options;
  options.subdivisions = subdivisions;
  return cache.emplace(subdivisions, ApartmentViews(kSlots, options)).first->second;
}

void RenderBatch(benchmark::State& state, SensorMode mode, bool rgb) {
  CameraSpec camera;
  camera.width = static_cast<int>(state.range(0));
  camera.height = static_cast<int>(state.range(1));
  ThreadLimit limit(static_cast<int>(state.range(2)));
  const SceneViews& fixture = SceneFor(static_cast<int>(state.range(3)));
  auto renderer = BatchRenderer::Create(camera, kSlots, rgb);
  if (!renderer.ok() || fixture.poses.size() != kSlots) {
    state.SkipWithError("setup failed");
    return;
  }
  const std::vector<const RenderScene*> scenes(kSlots, fixture.scene.get());
  for (auto _ : state) {
    if (!(*renderer)->Render(scenes.data(), fixture.poses.data(), nullptr, kSlots, mode).ok()) {
      state.SkipWithError("render failed");
      return;
    }
    benchmark::DoNotOptimize((*renderer)->depth(0));
  }
  const double images = static_cast<double>(state.iterations()) * kSlots;
  state.counters["images_per_s"] = benchmark::Counter(images, benchmark::Counter::kIsRate);
  state.counters["mrays_per_s"] =
      benchmark::Counter(images * camera.width * camera.height * 1e-6, benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(fixture.scene->mesh().NumTriangles());
}

void BM_RenderPacket(benchmark::State& state) { RenderBatch(state, SensorMode::kPacket, false); }
void BM_RenderPacketRgb(benchmark::State& state) { RenderBatch(state, SensorMode::kPacket, true); }
void BM_RenderSingle(benchmark::State& state) { RenderBatch(state, SensorMode::kSingle, false); }

// What every render benchmark runs: 640x480 on 1 and 2 threads at 3 subdivisions, timed by the wall clock.
void RenderArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h", "threads", "sub"})
      ->Args({640, 480, 1, 3})
      ->Args({640, 480, 2, 3})
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_RenderPacket)
    ->Apply(RenderArgs)
    ->Args({256, 256, 2, 3})
    ->Args({160, 120, 2, 3})
    ->Args({640, 480, 2, 8})
    ->Args({640, 480, 2, 24});
BENCHMARK(BM_RenderPacketRgb)->Apply(RenderArgs);
BENCHMARK(BM_RenderSingle)->Apply(RenderArgs);

// Single-ray queries used for visibility tests and episode generation.
void BM_CastRay(benchmark::State& state) {
  const SceneViews& fixture = SceneFor(3);
  const RenderScene& scene = *fixture.scene;
  size_t i = 0;
  for (auto _ : state) {
    const AgentPose& pose = fixture.poses[i++ % fixture.poses.size()];
    const Vec3f forward = ForwardOf(pose.yaw_rad + 0.01f * static_cast<float>(i % 97));
    benchmark::DoNotOptimize(scene.CastRay({pose.position.x, 0.88f, pose.position.z}, forward));
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CastRay);

}  // namespace
}  // namespace bn
