#pragma once
// `batchnav study --spec FILE [--out DIR] [--resume] [--threads T]`: a grid of evaluations (arms x factor
// levels) on one episode selection, run as normal evals into <out>/cells/<cell>/ in one process (cells share
// loaded scenes and navmeshes), then compared with their uncertainty (study_report.h).
//
// A study spec (YAML; every path relative to the spec file; unknown keys are errors naming file:line):
//
//   name: paper_table3                  # optional, default: the file name
//   description: free text
//   dataset:                            # the episode selection of every cell
//     episodes_per_scene: 10            # dataset.episodes_per_scene (the paper's reduced splits)
//     episodes: 200                     # --episodes: the first N of that selection
//   set: [dataset.path=data/proc-val]   # --set overrides for every cell
//   arms:                               # one config file (+ overrides) each
//     - {name: fpe, config: ../fpe.yaml}
//     - {name: shf_k1, config: ../shf.yaml, set: [policy.k=1]}
//   factors:                            # optional, crossed with every arm, in this order
//     perception: [gt, glee_like]       # a plain level name = configs/<factor>/<level>.yaml
//     votes:                            # or levels with their own config and/or overrides
//       - {name: k1, set: [policy.k=1]}
//   baseline: fpe                       # an arm: every cell is compared with the baseline arm's cell at the
//                                       # same factor levels, on the same episodes
//   statistics: {resamples: 2000, confidence: 0.95, seed: 0, permutations: 10000}
//
// A cell's config: base [arm config, level configs...], then the overrides: set, the arm's set, each
// level's set, dataset.episodes_per_scene. Cells are named <arm>__<level>__<level> (just <arm> without
// factors).
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/eval/config.h"
#include "src/eval/stats.h"

namespace bn {

struct StudyLevel {
  std::string name;
  std::string config;  // absolute path, or "" (overrides only)
  std::vector<std::string> set;
};

struct StudyFactor {
  std::string name;
  std::vector<StudyLevel> levels;
};

struct StudyArm {
  std::string name;
  std::string config;  // absolute path
  std::vector<std::string> set;
};

struct StudySpec {
  std::string path;  // the spec file as given
  std::string name, description;
  int64_t episodes = -1;           // cap on the selection, -1 = all
  int64_t episodes_per_scene = 0;  // 0 = all
  std::vector<std::string> set;
  // The command line's --set ("a.b=v"): applied to every cell after everything the file says (RunStudy
  // copies StudyOptions::set here), e.g. a smaller dataset.episodes_per_scene.
  std::vector<std::string> command_line_set;
  std::vector<StudyArm> arms;
  std::vector<StudyFactor> factors;
  size_t baseline = 0;  // index into arms
  stats::BootstrapOptions bootstrap;
  stats::PermutationOptions permutation;
};

// Reads and checks a spec: every error names the file, the line and the key (arms[2].config, factors.perception,
// baseline, ...). Arm and level config files must exist.
Result<StudySpec> LoadStudySpec(const std::string& path);

struct StudyCell {
  std::string name;
  size_t arm = 0;
  std::vector<size_t> levels;  // per factor, index into its levels
  ConfigTree config;           // resolved
};

// The cells in grid order (arms outer, factors in spec order, the last fastest), each config loaded and
// checked. Errors name the cell and what its config said.
Result<std::vector<StudyCell>> BuildStudyCells(const StudySpec& spec);

// <out>/cells/<cell>/cell.json as the study writes it (the cell, its resolved config and its episode selection):
// a cell folder without it, or with another one, is not the study's (`slurm study` writes it before the tasks run).
std::string StudyCellManifestText(const StudySpec& spec, const StudyCell& cell);

// Index of the cell with the given arm and factor levels.
size_t StudyCellIndex(const StudySpec& spec, size_t arm, const std::vector<size_t>& levels);

struct StudyOptions {
  std::string spec_path;
  std::string out_dir;  // default results/studies/<name>
  bool resume = false;  // continue a study in out_dir (finished cells are skipped)
  int threads = -1;     // -1: each cell's eval.threads
  int batch = -1;       // -1: each cell's eval.batch
  bool progress = true;
  std::vector<std::string> set;  // --set a.b=v for every cell, after the spec's own (recorded in cell.json)
  // Runs only the analysis of cells that are already complete (no evaluation); for a report of a study
  // that ran elsewhere.
  bool analyze_only = false;
};

struct StudyCellRun {
  std::string name, dir;
  bool skipped = false;  // complete before this invocation
  double wall_s = 0;     // of this invocation (0 when skipped)
};

struct StudyResult {
  std::string out_dir;
  std::vector<StudyCellRun> cells;
  double wall_s = 0;        // the whole invocation
  double scene_load_s = 0;  // of it, loading scenes and navmeshes (shared by the cells)
  std::string markdown_path, csv_path, json_path;
  std::string table;  // study.md's text
};

// Runs every cell that is not complete, then writes <out>/study.{md,csv,json}. Refuses (an error naming the
// cell and the keys that differ) when a cell folder holds a run made with another config than the spec now
// gives; refuses to touch an existing study without `resume`.
Result<StudyResult> RunStudy(const StudyOptions& options);

}  // namespace bn
