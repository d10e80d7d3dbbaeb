// batchnav merge RUN_DIR [--allow-partial] | merge SHARD_DIR... --out DIR [--allow-partial]
// Exit status: 0 merged (every episode once), 1 shards incomplete (nothing written unless --allow-partial),
// 2 bad input (not shards of one run, an unreadable file).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/merge.h"

namespace bn::cli {
namespace {

int RunMerge(const MergeOptions& options, bool quiet) {
  auto result = MergeShards(options);
  if (!result.ok()) return FatalInput("merge", result.status().message());
  for (const std::string& problem : result->problems) std::fprintf(stderr, "batchnav merge: %s\n", problem.c_str());
  if (!result->written) {
    std::fprintf(stderr,
                 "batchnav merge: %lld of %lld selected episodes are done in %d shards; nothing written "
                 "(--allow-partial merges what is there)\n",
                 static_cast<long long>(result->merged_episodes), static_cast<long long>(result->selected_episodes),
                 result->shard_count);
    return 1;
  }
  if (!quiet) std::printf("%s", result->table.c_str());
  std::printf("merged %lld of %lld episodes from %d shards%s\nresults: %s\nsummary: %s\n",
              static_cast<long long>(result->merged_episodes), static_cast<long long>(result->selected_episodes),
              result->shard_count, result->complete ? "" : " (partial)", result->episodes_path.c_str(),
              result->summary_path.c_str());
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto options = std::make_shared<MergeOptions>();
  auto quiet = std::make_shared<bool>(false);
  sub.add_option("dirs", options->inputs,
                 "a run folder holding shards/I-of-N/ (from `eval --shard I/N --out DIR`), or shard folders")
      ->required();
  sub.add_option("--out", options->out_dir, "where the merged files go (default: the run folder, when one is given)");
  sub.add_flag("--allow-partial", options->allow_partial,
               "merge what is there even when shards or episodes are missing (summary.json says so)");
  sub.add_flag("--quiet", *quiet, "no results table");
  return [options, quiet] { return RunMerge(*options, *quiet); };
}

const bool kRegistered =
    RegisterCommand({"merge", "merge the shards of a run (eval --shard I/N) into one run's results", &Setup});

}  // namespace
}  // namespace bn::cli
