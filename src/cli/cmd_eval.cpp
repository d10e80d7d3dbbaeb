// batchnav eval --config FILE [--set k=v]... [--episodes N] [--threads T] [--batch B] [--out DIR] [--resume]
//               [--profile] [--quiet] [--save-vis N]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/batch_env.h"

namespace bn::cli {
namespace {

int RunEval(const ConfigEvalOptions& args) {
  auto result = EvaluateConfig(args);
  if (!result.ok()) return FatalInput("eval", result.status().message());
  std::printf("\n%s", result->table.c_str());
  std::printf("results: %s\nsummary: %s\n", result->episodes_path.c_str(), result->summary_path.c_str());
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<ConfigEvalOptions>();
  args->progress = true;
  sub.add_option("--config", args->config_path, "experiment config (YAML), e.g. configs/fpe.yaml")->required();
  sub.add_option("--set", args->overrides, "override a config key: --set a.b=v (repeatable; the keys: batchnav config keys)");
  sub.add_option("--episodes", args->episodes, "evaluate the first N episodes in file order");
  sub.add_option("--threads", args->threads, "worker threads (0 = all cores; default eval.threads)");
  sub.add_option("--batch", args->batch, "episodes in flight (default eval.batch)");
  sub.add_option("--out", args->out_dir, "results directory (default results/<config name>)");
  sub.add_flag("--resume", args->resume, "skip episodes already in <out>/episodes.jsonl");
  sub.add_flag("--profile", args->profile, "time per stage, printed and written to summary.json");
  sub.add_flag("--quiet{false}", args->progress, "no progress line");
  sub.add_option("--save-vis", args->save_vis,
                 "top-down PNGs (map, values, trajectory) of the first N episodes in <out>/vis; 0 = off")
      ->check(CLI::NonNegativeNumber);
  return [args] { return RunEval(*args); };
}

const bool kRegistered = RegisterCommand({"eval", "evaluate a policy on a dataset split", &Setup});

}  // namespace
}  // namespace bn::cli
