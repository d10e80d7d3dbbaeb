// Micro-benchmarks of the detector model (src/perception/detector.h) against the sensor that produces its
// input, in the same run (see bench/README.md, "Detector"):
//   build/bin/perception_bench
// Frames: 32 rendered 640x480 views of the synthetic apartment (depth + GT instance ids). BM_Sense renders
// them on one thread (the sensor stage's per-core cost); BM_Detect/<preset> runs DetectFrame over the same
// 32 frames on one thread. Both report frames_per_s; the ratio of their times is the detector's share of
// the sensor stage.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "bench/bench_scenes.h"
#include "src/core/parallel.h"
#include "src/perception/detector.h"
#include "src/render/renderer.h"

namespace bn {
namespace {

constexpr int kSlots = 32;

struct Fixture {
  SceneViews views;
  std::unique_ptr<BatchRenderer> renderer;
  std::vector<int32_t> object_category;
  std::vector<std::string> category_names;
  CameraSpec camera;
};

Fixture& Frames() {
  static Fixture* f = [] {
    auto* fx = new Fixture;
    fx->views = ApartmentViews(kSlots);
    fx->renderer = BatchRenderer::Create(fx->camera, kSlots, false).value();
    const std::vector<const RenderScene*> scenes(kSlots, fx->views.scene.get());
    ThreadLimit limit(1);
    (void)fx->renderer->Render(scenes.data(), fx->views.poses.data(), nullptr, kSlots, SensorMode::kPacket);
    // Every instance its own category except a few surfaces, so per-category rows resolve.
    BuildCategoryTable(fx->views.scene->mesh(), &fx->object_category, &fx->category_names);
    return fx;
  }();
  return *f;
}

void BM_Sense(benchmark::State& state) {
  Fixture& f = Frames();
  ThreadLimit limit(1);
  const std::vector<const RenderScene*> scenes(kSlots, f.views.scene.get());
  for (auto _ : state) {
    if (!f.renderer->Render(scenes.data(), f.views.poses.data(), nullptr, kSlots, SensorMode::kPacket).ok()) {
      state.SkipWithError("render failed");
      return;
    }
    benchmark::DoNotOptimize(f.renderer->semantic(0));
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSlots, benchmark::Counter::kIsRate);
}

perception::DetectorModel Preset(int which) {
  perception::DetectorModel m;
  if (which >= 1) {  // the recall half of configs/perception/glee_like.yaml
    m.curves[0] = {0.75, 2500, 3.0, 0.5, 3.0};
    m.miss_persistence = 0.8;
    m.frame_dropout = 0.1;
  }
  if (which >= 2) {  // plus its false positives and mask bleed
    m.fp_object_rate = 0.04;
    m.fp_surface_rate = 0.03;
    m.fp_persistence = 0.8;
    m.fp_min_area_px = 2500;
    m.confusion = *perception::ParseConfusionRows({"*: chair=1, sofa=1, bed=1, plant=1, toilet=1, tv_monitor=1"});
    m.mask_radius_px = 2;
  }
  (void)perception::ValidateDetectorModel(&m);
  return m;
}

// Arg: 0 = all-zero noise (the identity path), 1 = misses only, 2 = glee_like.
void BM_Detect(benchmark::State& state) {
  Fixture& f = Frames();
  const perception::DetectorModel model = Preset(static_cast<int>(state.range(0)));
  std::vector<perception::DetectorEpisode> episodes(kSlots);
  for (int s = 0; s < kSlots; ++s) {
    perception::BeginDetectorEpisode(model, 0, static_cast<uint64_t>(s), f.object_category, f.category_names,
                                     &episodes[s]);
  }
  perception::DetectorScratch scratch;
  std::vector<int32_t> out(static_cast<size_t>(f.camera.width * f.camera.height));
  int32_t step = 0;
  int64_t fp = 0;
  for (auto _ : state) {
    for (int s = 0; s < kSlots; ++s) {
      perception::DetectorFrame frame{f.renderer->semantic(s), f.renderer->depth(s), f.camera.width, f.camera.height};
      perception::DetectFrameStats st;
      perception::DetectFrame(model, frame, step, &episodes[s], &scratch, out.data(), &st);
      fp += st.false_positives;
      benchmark::DoNotOptimize(out.data());
    }
    ++step;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSlots, benchmark::Counter::kIsRate);
  state.counters["fp_per_frame"] = static_cast<double>(fp) / (static_cast<double>(state.iterations()) * kSlots);
}

BENCHMARK(BM_Sense)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect)->ArgName("preset")->Arg(0)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bn
