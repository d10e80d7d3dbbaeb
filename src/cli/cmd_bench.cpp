// `batchnav bench <mode>`: throughput drivers that print one JSON line per configuration.
//   sensor   – the batch renderer alone: single-ray reference vs coherent packets, same poses, same run.
//   pipeline – a whole evaluation loop: the config's policy ("full") vs random non-STOP actions with no
//              mapping or planning ("sensor_only"), same episodes, same run (src/eval/pipeline_bench.h).
// Each mode is one Run*Bench function over the shared BenchOptions, listed in BenchModes().
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/cli/command.h"
#include "src/core/cpu_clock.h"
#include "src/core/parallel.h"
#include "src/core/repo_paths.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/pipeline_bench.h"
#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"
#include "src/render/renderer.h"
#include "src/render/test_scenes.h"

namespace bn::cli {
namespace {

constexpr const char* kCommand = "bench";

struct BenchOptions {
  std::string mode;
  int threads = 0;       // 0 = all cores
  double seconds = 1.0;  // timed duration of each repetition
  int repeats = 3;       // repetitions per configuration; the median is reported
  int width = 640;
  int height = 480;
  int slots = 32;  // images per Render call (episodes in flight)
  bool rgb = false;
  int packet_width = 0;  // 0 = auto (16 with AVX-512, else 8)
  std::string scene = "apartment";
  int subdivisions = 3;     // apartment: quads per box-face edge (3: 6.5k triangles, 8: 46k, 24: 415k)
  int house_index = 0;      // house: which procedural house of seed 1
  float detail_edge_m = 0;  // house: gen-houses --detail-edge-m (0.05: HM3D-sized meshes)
  std::string house_config = "configs/house_rooms.yaml";
  std::string config = "configs/fpe.yaml";  // pipeline: the experiment config
  std::vector<std::string> overrides;       // pipeline: --set a.b=v
  bool profile = false;                     // pipeline: per-stage seconds in each line
  bool slots_given = false;
};

// A benchmark scene and the views rendered in it.
struct BenchScene {
  std::string name;
  std::shared_ptr<const RenderScene> scene;
  std::vector<AgentPose> poses;
};

// The scene the sensor benchmark renders, and views on its floor (y = 0 in both kinds).
//   apartment: the synthetic box apartment of src/render/test_scenes.h (--subdivisions scales it);
//   house:     procedural house --house-index of seed 1 (src/gen/house_generator.h).
Result<BenchScene> MakeBenchScene(const BenchOptions& options) {
  BenchScene bench;
  std::shared_ptr<const SceneMesh> mesh;
  if (options.scene == "apartment") {
    ApartmentOptions apartment;
    apartment.subdivisions = options.subdivisions;
    bench.name = "apartment-sub" + std::to_string(options.subdivisions);
    mesh = std::make_shared<const SceneMesh>(MakeSyntheticApartment(apartment));
  } else if (options.scene == "house") {
    BN_ASSIGN_OR_RETURN(HouseConfig config, LoadHouseConfig(FindRepoFile(options.house_config)));
    config.detail_edge_m = options.detail_edge_m;
    BN_ASSIGN_OR_RETURN(GeneratedHouse house, GenerateHouse(config, 1, options.house_index));
    bench.name = house.id;
    if (options.detail_edge_m > 0) bench.name += "-detail" + std::to_string(options.detail_edge_m).substr(0, 5);
    mesh = std::make_shared<const SceneMesh>(std::move(house.mesh));
  } else {
    return InvalidArgument("--scene: unknown scene '" + options.scene + "' (expected apartment or house)");
  }
  BN_ASSIGN_OR_RETURN(bench.scene, RenderScene::Build(mesh));
  bench.poses = SampleViewPoses(*bench.scene, 0.f, options.slots, 1);
  if (static_cast<int>(bench.poses.size()) < options.slots) {
    return Internal("could not place " + std::to_string(options.slots) + " views in " + bench.name);
  }
  return bench;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int RunSensorBench(const BenchOptions& options) {
  CameraSpec camera;
  camera.width = options.width;
  camera.height = options.height;
  if (Status s = ValidateCamera(camera); !s.ok()) return FatalInput(kCommand, s.message());
  if (options.slots <= 0) return FatalInput(kCommand, "--slots must be positive");
  if (options.subdivisions < 1 || options.subdivisions > 64) {
    return FatalInput(kCommand, "--subdivisions must be in [1, 64]");
  }
  Result<BenchScene> bench = MakeBenchScene(options);
  if (!bench.ok()) return FatalInput(kCommand, bench.status().message());
  auto renderer = BatchRenderer::Create(camera, options.slots, options.rgb, options.packet_width);
  if (!renderer.ok()) return FatalInput(kCommand, renderer.status().message());

  ThreadLimit limit(options.threads);
  const std::vector<const RenderScene*> scenes(options.slots, bench->scene.get());
  const double rays_per_image = static_cast<double>(camera.width) * camera.height;
  using Clock = std::chrono::steady_clock;
  for (SensorMode mode : {SensorMode::kSingle, SensorMode::kPacket}) {
    auto render = [&] {
      Status s = (*renderer)->Render(scenes.data(), bench->poses.data(), nullptr, options.slots, mode);
      if (!s.ok()) std::fprintf(stderr, "batchnav bench: %s\n", s.ToString().c_str());
      return s.ok();
    };
    if (!render()) return 1;  // warm-up: first touch of the buffers and of Embree's per-thread state
    std::vector<double> images_per_s, images_per_cpu_s;
    for (int rep = 0; rep < options.repeats; ++rep) {
      int64_t calls = 0;
      const Clock::time_point start = Clock::now();
      const double cpu_start = ProcessCpuSeconds();
      double elapsed = 0;
      do {
        if (!render()) return 1;
        ++calls;
        elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      } while (elapsed < options.seconds);
      const double images = static_cast<double>(calls) * options.slots;
      images_per_s.push_back(images / elapsed);
      images_per_cpu_s.push_back(images / std::max(1e-9, ProcessCpuSeconds() - cpu_start));
    }
    const double median = Median(images_per_s);
    nlohmann::ordered_json line = {
        {"bench", "sensor"},
        {"scene", bench->name},
        {"triangles", bench->scene->mesh().NumTriangles()},
        {"width", camera.width},
        {"height", camera.height},
        {"threads", MaxThreads()},
        {"slots", options.slots},
        {"rgb", options.rgb},
        {"mode", mode == SensorMode::kSingle ? "single" : "packet"},
        {"packet_width", mode == SensorMode::kSingle ? 1 : (*renderer)->packet_width()},
        {"repeats", options.repeats},
        {"images_per_s", median},
        {"mrays_per_s", median * rays_per_image * 1e-6},
        {"images_per_s_min", *std::min_element(images_per_s.begin(), images_per_s.end())},
        {"images_per_s_max", *std::max_element(images_per_s.begin(), images_per_s.end())},
        {"images_per_cpu_s", Median(images_per_cpu_s)},
    };
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
  }
  return 0;
}

int RunPipelineBenchMode(const BenchOptions& options) {
  auto config = LoadConfig(FindRepoFile(options.config), options.overrides);
  if (!config.ok()) return FatalInput(kCommand, config.status().message());
  auto eval = EvalOptionsFromConfig(*config);
  if (!eval.ok()) return FatalInput(kCommand, eval.status().message());
  eval->threads = options.threads;
  if (options.slots_given) eval->batch = options.slots;
  eval->profile = options.profile;
  for (int r = 0; r < options.repeats; ++r) {
    auto lines = RunPipelineBench(*eval, options.seconds);
    if (!lines.ok()) return FatalInput(kCommand, lines.status().message());
    for (const auto& line : *lines) std::printf("%s\n", line.ToJson().c_str());
    std::fflush(stdout);
  }
  return 0;
}

using BenchFn = int (*)(const BenchOptions&);

const std::map<std::string, BenchFn>& BenchModes() {
  static const std::map<std::string, BenchFn> modes = {
      {"sensor", &RunSensorBench},
      {"pipeline", &RunPipelineBenchMode},
  };
  return modes;
}

RunFn Setup(CLI::App& sub) {
  auto options = std::make_shared<BenchOptions>();
  sub.add_option("mode", options->mode, "what to benchmark: sensor | pipeline")->required();
  sub.add_option("--config", options->config, "pipeline: experiment config (default configs/fpe.yaml)");
  sub.add_option("--set", options->overrides, "pipeline: override a config key, --set a.b=v (repeatable)");
  sub.add_flag("--profile", options->profile, "pipeline: seconds per stage and per kernel in each line");
  sub.add_option("--threads", options->threads, "worker threads (0 = all cores)");
  sub.add_option("--seconds", options->seconds, "timed seconds per repetition");
  sub.add_option("--repeats", options->repeats, "repetitions per configuration (median reported)");
  sub.add_option("--width", options->width, "image width in pixels");
  sub.add_option("--height", options->height, "image height in pixels");
  sub.add_option("--slots", options->slots, "images per render call (pipeline: episodes in flight)")
      ->each([options](const std::string&) { options->slots_given = true; });
  sub.add_flag("--rgb", options->rgb, "also shade RGB");
  sub.add_option("--packet-width", options->packet_width, "packet mode: 16, 8 or 0 = auto");
  sub.add_option("--scene", options->scene, "benchmark scene: apartment (synthetic boxes) or house (procedural)");
  sub.add_option("--subdivisions", options->subdivisions, "apartment box-face subdivisions (triangle count)");
  sub.add_option("--house-index", options->house_index, "house: index of the procedural house (seed 1)");
  sub.add_option("--house-config", options->house_config, "house: room/furniture table");
  sub.add_option("--detail-edge-m", options->detail_edge_m,
                 "house: split faces into cells of at most this many metres (gen-houses --detail-edge-m)");
  return [options]() -> int {
    const auto& modes = BenchModes();
    auto it = modes.find(options->mode);
    if (it == modes.end()) {
      std::string known;
      for (const auto& [name, fn] : modes) known += (known.empty() ? "" : ", ") + name;
      return FatalInput(kCommand, "unknown mode '" + options->mode + "' (expected one of: " + known + ")");
    }
    if (options->threads < 0) return FatalInput(kCommand, "--threads must be >= 0");
    if (!(options->seconds > 0)) return FatalInput(kCommand, "--seconds must be positive");
    if (options->repeats < 1) return FatalInput(kCommand, "--repeats must be at least 1");
    return it->second(*options);
  };
}

const bool kRegistered = RegisterCommand({kCommand, "throughput benchmarks (JSON lines): sensor, pipeline", &Setup});

}  // namespace
}  // namespace bn::cli
