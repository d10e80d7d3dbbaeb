// batchnav study --spec FILE [--set k=v]... [--out DIR] [--resume] [--threads T] [--batch B] [--quiet] [--analyze-only]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/eval/study.h"

namespace bn::cli {
namespace {

int RunStudyCommand(const StudyOptions& options) {
  auto result = RunStudy(options);
  if (!result.ok()) return FatalInput("study", result.status().message());
  std::printf("\n%s\n", result->table.c_str());
  std::printf("study: %s\n       %s\n       %s\n", result->markdown_path.c_str(), result->csv_path.c_str(),
              result->json_path.c_str());
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto options = std::make_shared<StudyOptions>();
  sub.add_option("--spec", options->spec_path, "study spec (YAML), e.g. configs/studies/paper_table3.yaml")->required();
  sub.add_option("--set", options->set,
                 "k=v override for every cell, after the spec's (e.g. dataset.episodes_per_scene=2)");
  sub.add_option("--out", options->out_dir,
                 "study folder (default results/studies/<name>); cells in <out>/cells/<cell>");
  sub.add_flag("--resume", options->resume,
               "continue the study in --out: finished cells are kept, unfinished ones resumed");
  sub.add_option("--threads", options->threads,
                 "worker threads of every cell (0 = all cores; default each cell's eval.threads)");
  sub.add_option("--batch", options->batch, "episodes in flight per cell (default each cell's eval.batch)");
  sub.add_flag("--quiet{false}", options->progress, "no progress lines");
  sub.add_flag("--analyze-only", options->analyze_only,
               "only (re)write study.md/csv/json from cells that are complete");
  return [options] { return RunStudyCommand(*options); };
}

const bool kRegistered =
    RegisterCommand({"study", "run a grid of evaluations and compare them with their uncertainty", &Setup});

}  // namespace
}  // namespace bn::cli
