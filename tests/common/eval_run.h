#pragma once
// Running the evaluator from a test: one quiet run of a loaded config, and episodes.jsonl read back as rows and
// their totals (the per-process scratch folders are in test_datasets.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/results.h"
#include "tests/common/test_datasets.h"

namespace bn::testing {

// One evaluation of `config` (or its load error) into out_dir, without the progress line; overwrite moves the
// folder's earlier results aside (--overwrite).
inline Result<EvalResult> RunEvalConfig(const Result<ConfigTree>& config, const std::string& out_dir, int threads,
                                        int batch, int64_t max_episodes = -1, bool resume = false,
                                        std::optional<ShardSpec> shard = std::nullopt, bool overwrite = false) {
  if (!config.ok()) return config.status();
  auto options = EvalOptionsFromConfig(*config);
  if (!options.ok()) return options.status();
  options->out_dir = out_dir;
  options->threads = threads;
  options->batch = batch;
  options->max_episodes = max_episodes;
  options->resume = resume;
  options->overwrite = overwrite;
  options->progress = false;
  options->shard = shard;
  return RunEvaluation(*options);
}

// The oracle (configs/oracle.yaml, 64x48 camera) on the dataset root `dataset`, one thread: every goal it can
// reach counts as a success, so a success rate below 1 means the scenes are not what the episodes expect.
inline Result<EvalResult> RunOracleOnDataset(const std::string& dataset, const std::string& out_dir, int batch,
                                             std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), {"dataset.path=" + dataset, "camera.width=64", "camera.height=48"});
  return RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml", overrides), out_dir, 1, batch);
}

// episodes.jsonl as rows, by (scene, episode).
inline std::vector<EpisodeRow> EpisodeRows(const std::string& path) {
  std::vector<EpisodeRow> rows;
  for (const std::string& line : ReadLines(path)) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (row.ok()) rows.push_back(*row);
  }
  std::sort(rows.begin(), rows.end(), [](const EpisodeRow& a, const EpisodeRow& b) { return a.Key() < b.Key(); });
  return rows;
}

// episodes.jsonl lines with the timing fields (wall_s, llm_wait_s) zeroed, by episode.
inline std::vector<std::string> ComparableRows(const std::string& path) {
  std::vector<std::string> out;
  for (EpisodeRow row : EpisodeRows(path)) {
    row.wall_s = 0;
    row.llm_wait_s = 0;
    out.push_back(EpisodeRowToJson(row));
  }
  return out;
}

// The rows' totals (Summarize: api_calls, tokens, cost_usd, plans, empty_avm_plans, llm_fallbacks, ...);
// every row must count no more empty-AVM plans than plans.
inline RunSummary SummarizeRows(const std::vector<EpisodeRow>& rows) {
  for (const auto& r : rows) EXPECT_LE(r.empty_avm_plans, r.plans) << r.episode_id;
  return Summarize(rows, 0);
}

}  // namespace bn::testing
