#pragma once
// Shared pieces of the sharding tests: sharded runs of a config on a small generated dataset, and result files
// read back.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/merge.h"
#include "src/eval/results.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn::testing {

inline std::string ShardTmp(const std::string& name) { return ScratchDir("shard", name); }

inline std::string ReadFile(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : "";
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

// One quiet run of `config` (relative to the repo) with overrides, optionally one shard of it.
inline Result<EvalResult> RunShard(const std::string& config, const std::vector<std::string>& overrides,
                                   const std::string& out_dir, std::optional<ShardSpec> shard, int threads = 2,
                                   int batch = 4, bool resume = false) {
  return RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/" + config, overrides), out_dir, threads, batch, -1,
                       resume, shard);
}

// summary.json without the fields that may differ between an unsharded run and a merge of shards: the timings
// (wall_s, steps_per_s, llm_wait_s), how the work was spread (threads, batch, resumed_episodes, shard, merged) and
// the profile.
inline nlohmann::json ComparableSummary(const std::string& path) {
  nlohmann::json j = ReadJson(path);
  for (const char* key :
       {"wall_s", "steps_per_s", "llm_wait_s", "threads", "batch", "resumed_episodes", "shard", "merged", "profile"}) {
    j.erase(key);
  }
  return j;
}

}  // namespace bn::testing
