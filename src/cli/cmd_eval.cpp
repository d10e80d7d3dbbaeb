// batchnav eval --config FILE [--set k=v]... [--episodes N] [--threads T] [--batch B] [--out DIR] [--resume]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"

namespace bn::cli {
namespace {

struct EvalArgs {
  std::string config;
  std::vector<std::string> overrides;
  int64_t episodes = -1;
  int threads = -1;
  int batch = -1;
  std::string out;
  bool resume = false;
  bool profile = false;
  bool quiet = false;
};

int RunEval(const EvalArgs& args) {
  auto config = LoadConfig(args.config, args.overrides);
  if (!config.ok()) return FatalInput("eval", config.status().message());
  auto options = EvalOptionsFromConfig(*config);
  if (!options.ok()) return FatalInput("eval", options.status().message());
  if (args.episodes >= 0) options->max_episodes = args.episodes;
  if (args.threads >= 0) options->threads = args.threads;
  if (args.batch >= 0) options->batch = args.batch;
  if (!args.out.empty()) options->out_dir = args.out;
  options->resume = args.resume;
  options->profile = args.profile;
  options->progress = !args.quiet;
  auto result = RunEvaluation(*options);
  if (!result.ok()) return FatalInput("eval", result.status().message());
  std::printf("\n%s", result->table.c_str());
  std::printf("results: %s\nsummary: %s\n", result->episodes_path.c_str(), result->summary_path.c_str());
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<EvalArgs>();
  sub.add_option("--config", args->config, "experiment config (YAML), e.g. configs/fpe.yaml")->required();
  sub.add_option("--set", args->overrides, "override a config key: --set a.b=v (repeatable)");
  sub.add_option("--episodes", args->episodes, "evaluate the first N episodes in file order");
  sub.add_option("--threads", args->threads, "worker threads (0 = all cores; default eval.threads)");
  sub.add_option("--batch", args->batch, "episodes in flight (default eval.batch)");
  sub.add_option("--out", args->out, "results directory (default results/<config name>)");
  sub.add_flag("--resume", args->resume, "skip episodes already in <out>/episodes.jsonl");
  sub.add_flag("--profile", args->profile, "time per stage, printed and written to summary.json");
  sub.add_flag("--quiet", args->quiet, "no progress line");
  return [args] { return RunEval(*args); };
}

const bool kRegistered = RegisterCommand({"eval", "evaluate a policy on a dataset split", &Setup});

}  // namespace
}  // namespace bn::cli
