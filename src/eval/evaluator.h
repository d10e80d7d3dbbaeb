#pragma once
// `batchnav eval`: dataset -> episode specs -> a lockstep batch with slots refilled as episodes end ->
// episodes.jsonl (appended per episode), summary.json and the printed table (ARCHITECTURE §3).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "src/core/status.h"
#include "src/data/episode.h"
#include "src/eval/results.h"
#include "src/eval/shard.h"
#include "src/nav/navmesh_settings.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/episode_source.h"
#include "src/sim/policy.h"

namespace bn {

class ScenePool;

struct EvalOptions {
  std::string method = "fpe";        // the name in the table
  std::string split_file;            // ObjectNav-v1 split file
  std::string scenes_dir;            // scene_id is resolved against it (habitat-lab's rule)
  bool allow_outside_paths = false;  // dataset.allow_outside_paths: scene/content paths may leave their folders
  int64_t max_episodes = -1;         // the first N in file order (of the per-scene selection), -1 = all
  int64_t episodes_per_scene = 0;    // > 0: only the first N episodes of each scene (dataset.episodes_per_scene)
  int threads = 0;                   // 0 = all cores
  int batch = 32;                    // episode slots in flight
  std::string out_dir;               // results directory
  bool resume = false;               // continue the run in out_dir (its run.json must match this run)
  bool overwrite = false;            // move out_dir's earlier results aside into out_dir/replaced-<time>/
  bool profile = false;              // time per stage in the summary and on stdout
  bool progress = true;              // live progress line (periodic lines when stdout is not a terminal)
  double progress_interval_s = 10;   // for non-terminal output
  double time_limit_s = 0;           // > 0: stop stepping after this long (benchmarks); unfinished episodes are dropped
  int64_t save_vis = 0;  // --save-vis N: PNGs of the first N episodes in file order under <out>/vis (episode_vis.h)
  // --shard I/N: run only shard I of the selection (shard.h), in <out_dir>/shards/I-of-N/.
  std::optional<ShardSpec> shard;
  DatasetConfig dataset;  // dataset.* as configured (split_file and scenes_dir are resolved from it)
  SimConfig sim;
  NavMeshSettings navmesh;
  SceneSetup scenes;  // scene edits and the navmesh cache; the dataset's scene record is added at run
  std::string resolved_config_json = "{}";  // recorded in summary.json
  // Loaded scenes shared with other runs in this process (a study's cells: a pool that keeps its scenes,
  // ScenePool::set_keep_loaded); nullptr = the run's own pool, which releases each scene after its last
  // episode. Its navmesh settings must equal `navmesh`, its SceneSetup this run's with the dataset's record
  // (SceneSetupKey equal).
  ScenePool* scene_pool = nullptr;
  // Builds the policy for `num_slots` slots.
  std::function<Result<std::unique_ptr<Policy>>(int num_slots)> make_policy;
};

struct EvalResult {
  RunSummary summary;
  bool privileged_controller = false;
  std::string table;                        // the printed results table
  std::string summary_path, episodes_path;  // in the shard's folder for a sharded run
  bool already_complete = false;  // --resume found every episode done and its summary.json in place: nothing ran
  double scene_load_s = 0;        // of wall_s, time spent loading scenes and navmeshes
  double cpu_s = 0;               // process CPU seconds of the run (every thread)
  double scene_load_cpu_s = 0;    // of cpu_s, spent loading scenes and navmeshes
  std::string profile_json;       // per-stage seconds (and the policy's per-kernel times) when options.profile
  // Why no episode produced a metric (no episode selected or finished, every one an error row), "" when some
  // did. `batchnav eval` then exits non-zero unless --allow-errors.
  std::string no_metric_reason;
};

// Largest --batch / eval.batch and --threads / eval.threads.
constexpr int kMaxEvalBatch = 65536;
constexpr int kMaxEvalThreads = 4096;

// Fatal input (missing split file, unreadable output dir, bad options) is an error Status; per-episode
// problems (start off the navmesh, unreachable goal, a scene that does not load) become error rows.
// Everything is validated and set up (dataset, simulator, policy, LLM client) before out_dir is touched: a run
// that cannot start leaves earlier results as they were. Then out_dir is prepared (PrepareResultsFolder), its
// run.json written or, with resume, checked (CheckRunContinues), and rows are appended.
Result<EvalResult> RunEvaluation(const EvalOptions& options);

}  // namespace bn
