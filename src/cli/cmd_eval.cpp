// batchnav eval --config FILE [--set k=v]... [--episodes N] [--threads T] [--batch B] [--out DIR]
//               [--resume | --overwrite] [--shard I/N] [--profile] [--quiet] [--save-vis N] [--up auto|y|z]
//               [--scale S] [--allow-errors]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/batch_env.h"
#include "src/eval/shard.h"

namespace bn::cli {
namespace {

// Exit code of a run in which no episode produced a metric (no episode, or every one an error row).
constexpr int kNoMetricExit = 3;

// --up / --scale are shorthands for --set scene.up=... / scene.scale=... (applied after the other --set).
struct SceneFlags {
  std::string up;
  std::string scale;
};

int RunEval(ConfigEvalOptions args, const std::string& shard, const SceneFlags& scene, bool allow_errors) {
  if (!scene.up.empty()) args.overrides.push_back("scene.up=" + scene.up);
  if (!scene.scale.empty()) args.overrides.push_back("scene.scale=" + scene.scale);
  if (!shard.empty()) {
    auto spec = ParseShardSpec(shard);
    if (!spec.ok()) return FatalInput("eval", spec.status().message());
    args.shard = *spec;
  }
  auto result = EvaluateConfig(args);
  if (!result.ok()) return FatalInput("eval", result.status().message());
  if (result->already_complete) {
    std::printf("every episode is already in %s: nothing to run (its summary is kept)\n",
                result->episodes_path.c_str());
  }
  std::printf("\n%s", result->table.c_str());
  std::printf("results: %s\nsummary: %s\n", result->episodes_path.c_str(), result->summary_path.c_str());
  if (!result->no_metric_reason.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "batchnav eval: %s: %s\n", allow_errors ? "warning" : "error",
                 result->no_metric_reason.c_str());
    if (!allow_errors) return kNoMetricExit;
  }
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<ConfigEvalOptions>();
  auto allow_errors = std::make_shared<bool>(false);
  auto shard = std::make_shared<std::string>();
  // Parsed as int64 and range-checked by EvaluateConfig, so a negative or huge value is an error, not ignored.
  auto episodes = std::make_shared<int64_t>(0), threads = std::make_shared<int64_t>(0),
       batch = std::make_shared<int64_t>(0);
  args->progress = true;
  sub.add_option("--config", args->config_path, "experiment config (YAML), e.g. configs/fpe.yaml")->required();
  sub.add_option("--set", args->overrides,
                 "override a config key: --set a.b=v (repeatable; the keys: batchnav config keys)");
  CLI::Option* episodes_opt =
      sub.add_option("--episodes", *episodes, "evaluate the first N episodes in file order (N >= 1)");
  CLI::Option* threads_opt =
      sub.add_option("--threads", *threads, "worker threads (0 = all cores; default eval.threads)");
  CLI::Option* batch_opt = sub.add_option("--batch", *batch, "episodes in flight, 1..65536 (default eval.batch)");
  sub.add_option("--out", args->out_dir, "results directory (default results/<config name>)");
  sub.add_flag("--resume", args->resume, "continue the run in --out: skip episodes already in <out>/episodes.jsonl");
  sub.add_flag("--overwrite", args->overwrite,
               "start afresh in a non-empty --out: its earlier results are moved into <out>/replaced-<time>/");
  sub.add_option("--shard", *shard,
                 "I/N: evaluate only shard I (0-based) of N disjoint parts of the selected episodes, in "
                 "<out>/shards/I-of-N/ (merge the N with `batchnav merge <out>`)");
  sub.add_flag("--profile", args->profile, "time per stage, printed and written to summary.json");
  sub.add_flag("--quiet{false}", args->progress, "no progress line");
  sub.add_option("--save-vis", args->save_vis,
                 "top-down PNGs (map, values, trajectory) of the first N episodes in <out>/vis; 0 = off")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--allow-errors", *allow_errors,
               "exit 0 even when no episode produced a metric (none selected, or every one an error row)");
  auto scene = std::make_shared<SceneFlags>();
  sub.add_option("--up", scene->up, "up axis of the scene files (scene.up): auto, y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  sub.add_option("--scale", scene->scale, "metres per scene file unit (scene.scale; 0 = the stage config's, else 1)");
  return [args, shard, scene, allow_errors, episodes, threads, batch, episodes_opt, threads_opt, batch_opt] {
    if (episodes_opt->count()) args->episodes = *episodes;
    if (threads_opt->count()) args->threads = *threads;
    if (batch_opt->count()) args->batch = *batch;
    return RunEval(*args, *shard, *scene, *allow_errors);
  };
}

const bool kRegistered = RegisterCommand({"eval", "evaluate a policy on a dataset split", &Setup});

}  // namespace
}  // namespace bn::cli
