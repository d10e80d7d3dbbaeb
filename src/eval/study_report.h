#pragma once
// A study's tables: per cell the paper's Table 1/2/5 numbers with bootstrap intervals, failure causes and
// per-category SR/SPL; per cell against the baseline arm at the same factor levels, the paired difference on
// the episodes both ran, with its interval and test (exact McNemar for SR, sign-flip permutation for SPL,
// SoftSPL and ASPL); for a factorial study the main effect of every factor level and the interaction of
// every pair of factor levels (the arms count as the factor "arm", reference = the baseline), each a
// per-episode contrast over the cells with its interval and sign-flip test. Statistics from stats.h.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/eval/results.h"
#include "src/eval/stats.h"
#include "src/eval/study.h"

namespace bn {

// The four success metrics every comparison reports, in table order.
enum class StudyMetric { kSuccess, kSpl, kSoftSpl, kAspl };
const std::vector<StudyMetric>& StudyMetrics();
const char* StudyMetricName(StudyMetric metric);  // success_rate, spl, soft_spl, aspl
double StudyMetricValue(const EpisodeRow& row, StudyMetric metric);

struct StudyCategory {
  std::string category;
  int64_t episodes = 0;
  stats::Interval success_rate, spl;
};

struct StudyCellSummary {
  std::string name, arm, dir;
  std::vector<std::string> levels;  // per factor
  RunSummary summary;               // Summarize of the cell's rows (wall_s: the cell's summary.json)
  std::vector<stats::Interval> ci;  // per StudyMetrics(), over the cell's episodes in canonical order
  std::vector<std::pair<std::string, int64_t>> failure_causes;  // the known causes first, then any other
  int64_t false_goal_registrations = 0;
  std::vector<StudyCategory> categories;  // by name
};

struct StudyTest {
  stats::Interval diff;  // the mean difference / contrast and its bootstrap interval
  double p_value = 1;
  std::string test;  // "mcnemar_exact" or "sign_flip"
};

struct StudyPaired {
  std::string cell, baseline;
  int64_t episodes = 0;                      // shared episodes without an error row in either
  std::vector<StudyTest> metrics;            // per StudyMetrics()
  int64_t only_cell = 0, only_baseline = 0;  // McNemar's discordant pairs (successes of one side only)
};

struct StudyEffect {
  std::string kind;                                      // "main" or "interaction"
  std::vector<std::string> factors, levels, references;  // one entry (main) or two (interaction)
  int64_t cells = 0;                                     // cells with a non-zero weight in the contrast
  int64_t episodes = 0;                                  // episodes shared by those cells
  std::vector<StudyTest> metrics;                        // per StudyMetrics(), all sign-flip tests
};

struct StudyAnalysis {
  std::string name, description, spec_path;
  int64_t episodes_per_scene = 0, max_episodes = -1;  // episodes_per_scene as the cells ran it; -1: differs by cell
  std::vector<std::string> command_line_set;          // the --set the cells ran with
  std::vector<std::string> factor_names;              // "arm" first when the study is factorial
  std::vector<std::vector<std::string>> factor_levels;
  std::string baseline;
  stats::BootstrapOptions bootstrap;
  stats::PermutationOptions permutation;
  std::vector<StudyCellSummary> cells;
  std::vector<StudyPaired> paired;      // per non-baseline cell
  std::vector<StudyEffect> effects;     // factorial studies only
  double wall_s = 0, scene_load_s = 0;  // the last invocation of the study
};

// Reads every cell's episodes.jsonl and summary.json (dirs in cell order) and computes the tables.
Result<StudyAnalysis> AnalyzeStudy(const StudySpec& spec, const std::vector<StudyCell>& cells,
                                   const std::vector<std::string>& dirs);

std::string StudyToMarkdown(const StudyAnalysis& analysis);
// One row per cell: its metrics with intervals, cost, runtime, plans, failure causes and the paired
// differences against its baseline cell.
std::string StudyToCsv(const StudyAnalysis& analysis);
std::string StudyToJson(const StudyAnalysis& analysis);

// AnalyzeStudy, then <out>/study.md, study.csv and study.json; fills result's paths and table.
Status WriteStudyReport(const StudySpec& spec, const std::vector<StudyCell>& cells,
                        const std::vector<std::string>& dirs, const std::string& out_dir, StudyResult* result);

}  // namespace bn
