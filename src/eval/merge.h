#pragma once
// `batchnav merge`: the shards of one run (`batchnav eval --shard I/N`, shard.h) into exactly the files one
// unsharded run writes: <out>/episodes.jsonl (in selection order) and <out>/summary.json, computed by the same
// Summarize/SummaryJson/FormatResultsTable over the merged rows. Only the wall-time fields differ: wall_s,
// agent_steps and steps_per_s become totals over the shards, with each shard's values under "merged.shards".
//
// Merging reads the shard folders and never writes into them, so it is safe to run while shards still run (it
// then reports what is missing) and gives the same bytes every time it runs on the same shards.
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/eval/results.h"

namespace bn {

struct MergeOptions {
  // Each input is a run folder holding shards/I-of-N/ (what `eval --shard I/N --out DIR` makes) or one shard
  // folder itself.
  std::vector<std::string> inputs;
  std::string out_dir;         // "" = the run folder, when exactly one was given
  bool allow_partial = false;  // merge what is there even with shards or episodes missing or duplicated
};

struct ShardStatus {
  int index = 0;
  std::string dir;
  bool started = false;   // its shard.json exists
  bool complete = false;  // every episode of the shard once, and its summary.json written
  int64_t episodes = 0;   // assigned to it (0 when not started: unknown)
  int64_t done = 0;       // of those, with a row
};

struct MergeResult {
  bool complete = false;              // every selected episode exactly once, every shard finished
  std::vector<std::string> problems;  // one line each: missing shards and episodes, duplicates
  int shard_count = 0;
  std::vector<ShardStatus> shards;  // by index, every one of the N (also those not started)
  int64_t selected_episodes = 0, merged_episodes = 0, missing_episodes = 0, duplicate_rows = 0;
  std::string selection_hash;  // of the selection the shards split ("" when none has started)
  // What was written (only when complete or allow_partial).
  bool written = false;
  RunSummary summary;
  bool privileged_controller = false;
  std::string method, table, summary_path, episodes_path;
};

// The shards' state, without writing anything. Errors: inputs that are not shards of one run (different shard
// counts, config hash, git revision or episode selection; a shard given twice; an unreadable file).
Result<MergeResult> InspectShards(const std::vector<std::string>& inputs);

// Inspects, then writes the merged files when every episode is there (or allow_partial); otherwise nothing is
// written and the result lists the problems (complete = written = false). A file in out_dir that `merge` did not
// write is never replaced (an error).
Result<MergeResult> MergeShards(const MergeOptions& options);

}  // namespace bn
