#pragma once
// `batchnav compare`: runs side by side on the episodes they share, with paired differences and tests
// against a baseline (stats.h), per object category too, and the episodes whose outcome flips.
//
// A folder is a batchnav run when it holds
//   summary.json    a JSON object with a numeric "episodes" field (what eval, a shard merge or a study cell
//                   writes; read for "method", "privileged_controller" and "wall_s"), and
//   episodes.jsonl  one episode row per line (results.h), each (scene_id, episode_id) at most once; a torn
//                   last line is skipped as --resume does.
// Anything else in the folder (vis/, report.html, run.json, shards/ of a merged run) is ignored. Nothing is ever
// written into a run.
//
// A study folder (`batchnav study`: study.json and/or cells/) given in place of a run stands for its cells' runs,
// cells/<cell>/, in the study's cell order (study.json; by name while the study has not written it yet); its
// baseline cell (the first cell of the baseline arm) is the default baseline. A folder with shards/I-of-N/ but
// no summary.json is a sharded run not merged yet: the error says `batchnav merge` first.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "src/core/status.h"
#include "src/eval/results.h"
#include "src/eval/stats.h"

namespace bn {

struct RunFolder {
  std::string path;    // as given
  std::string name;    // label in tables: the folder's name, or `path` when two runs share a name
  std::string method;  // summary.json "method" ("" when absent)
  // The policy used privileged information (the ground-truth navmesh follower; summary.json
  // "privileged_controller"): its numbers are an upper bound, not a method's result.
  bool privileged_controller = false;
  double wall_s = 0;             // summary.json "wall_s"
  std::string study;             // the study folder this run is a cell of, "" when given as a run
  bool study_baseline = false;   // the study's baseline cell
  std::string summary_json;      // summary.json as read
  std::vector<EpisodeRow> rows;  // episodes.jsonl in file order
};

// Loads one run; an error names the folder and what is missing or malformed.
Result<RunFolder> LoadRunFolder(const std::string& path);
// Loads several (a study folder: each of its cells) and gives each a distinct name.
Result<std::vector<RunFolder>> LoadRunFolders(const std::vector<std::string>& paths);

struct CompareOptions {
  std::string baseline;  // a run's name or path as given; "" = a study's baseline cell, else the first run
  stats::BootstrapOptions bootstrap;
  stats::PermutationOptions permutation;
};

// Means and intervals of one run over a set of episodes.
struct MetricSet {
  int64_t episodes = 0;
  stats::Interval success_rate, spl, soft_spl, aspl;  // NaN without episodes
};

// One metric of a run minus the baseline's, paired by episode.
struct PairedDifference {
  stats::Interval diff;  // mean difference and its paired-bootstrap interval
  double p_value = 1;    // exact McNemar (SR) or sign-flip permutation (SPL, SoftSPL, ASPL)
};

struct RunDifferences {
  PairedDifference success_rate, spl, soft_spl, aspl;
  int64_t only_run = 0, only_baseline = 0;  // McNemar's discordant pairs: successes of one and not the other
};

// An episode whose success differs between a run and the baseline.
struct OutcomeFlip {
  std::string scene_id, episode_id, object_category;
  std::string cause;  // the failing side's failure cause
};

struct GroupComparison {
  std::string category;                     // "" for all shared episodes
  int64_t episodes = 0;                     // shared episodes in the group
  std::vector<MetricSet> runs;              // per run, in the order given
  std::vector<RunDifferences> vs_baseline;  // per run (the baseline's own entry is all zeros)
};

struct Comparison {
  std::vector<std::string> names, paths, methods;
  std::vector<bool> privileged;  // per run: RunFolder::privileged_controller
  size_t baseline = 0;
  std::vector<int64_t> rows, errors, not_shared;  // per run: rows, error rows, rows outside the shared set
  int64_t shared = 0;                             // episodes in every run, an error row in none
  int64_t shared_with_errors = 0;                 // episodes in every run but an error row in at least one
  GroupComparison all;
  std::vector<GroupComparison> categories;  // by name
  // Per run vs the baseline: lost = baseline succeeded, run failed (cause: the run's); gained = the reverse
  // (cause: the baseline's). Episodes in canonical order.
  std::vector<std::vector<OutcomeFlip>> lost, gained;
  CompareOptions options;
};

// Pairs the runs on the episodes they all share (matched by scene_id and episode_id, error rows left out).
Result<Comparison> CompareRuns(const std::vector<RunFolder>& runs, const CompareOptions& options);

std::string ComparisonToMarkdown(const Comparison& comparison);
// Long format, one row per (section, category, run, metric): section,category,run,baseline,metric,episodes,
// value,ci_lo,ci_hi,p_value,test.
std::string ComparisonToCsv(const Comparison& comparison);
// Everything, plus each run's summary over all its rows ("all_rows": Summarize of episodes.jsonl).
std::string ComparisonToJson(const Comparison& comparison, const std::vector<RunFolder>& runs);

}  // namespace bn
