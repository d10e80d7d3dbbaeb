// batchnav compare RUN_A RUN_B [RUN_C ...] | STUDY_DIR [--baseline RUN] [--format md|csv|json] [--seed S] [--resamples
// R]
//                  [--confidence C] [--permutations P]
// Prints the runs side by side on their shared episodes, the paired differences vs the baseline with their
// intervals and tests, per category, and the episodes whose outcome flips (src/eval/compare.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/compare.h"

namespace bn::cli {
namespace {

struct CompareArgs {
  std::vector<std::string> runs;
  std::string format = "md";
  CompareOptions options;
};

// Exit code when the runs share no episode without an error row: there is nothing to compare.
constexpr int kNothingShared = 3;

int Run(const CompareArgs& args) {
  auto runs = LoadRunFolders(args.runs);
  if (!runs.ok()) return FatalInput("compare", runs.status().message());
  if (runs->size() < 2)
    return FatalInput("compare", "give at least two run folders (or a study folder with two cells)");
  auto comparison = CompareRuns(*runs, args.options);
  if (!comparison.ok()) return FatalInput("compare", comparison.status().message());
  const std::string text = args.format == "json"  ? ComparisonToJson(*comparison, *runs)
                           : args.format == "csv" ? ComparisonToCsv(*comparison)
                                                  : ComparisonToMarkdown(*comparison);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
  if (comparison->shared == 0) {
    std::fprintf(stderr, "batchnav compare: error: the runs share no episode without an error row\n");
    return kNothingShared;
  }
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<CompareArgs>();
  sub.add_option(
         "runs", args->runs,
         "run folders (each with episodes.jsonl and summary.json), or study folders (each stands for its cells)")
      ->required();
  sub.add_option("--baseline", args->options.baseline,
                 "the run the others are compared with (default: a study's baseline cell, else the first)");
  sub.add_option("--format", args->format, "md (tables), csv (long format) or json")
      ->check(CLI::IsMember({"md", "csv", "json"}));
  sub.add_option("--seed", args->options.bootstrap.seed, "seed of the bootstrap resamples and random sign flips");
  sub.add_option("--resamples", args->options.bootstrap.resamples, "bootstrap resamples")->check(CLI::PositiveNumber);
  sub.add_option("--confidence", args->options.bootstrap.confidence, "interval coverage")
      ->check(CLI::Range(0.5, 0.999));
  sub.add_option("--permutations", args->options.permutation.permutations,
                 "random sign vectors of the permutation test (exact enumeration when 2^n is smaller)")
      ->check(CLI::PositiveNumber);
  return [args] {
    args->options.permutation.seed = args->options.bootstrap.seed;
    return Run(*args);
  };
}

const bool kRegistered =
    RegisterCommand({"compare", "compare runs on their shared episodes (paired statistics)", &Setup});

}  // namespace
}  // namespace bn::cli
