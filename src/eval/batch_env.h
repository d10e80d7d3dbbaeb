#pragma once
// The façade the Python module `batchnav` wraps: a vectorised environment over a dataset split. N slots step in
// lockstep (BatchSimulator); a slot whose episode ends is refilled at once with the next episode in file order,
// so the caller's loop never stops to reset. The caller supplies the actions (a Python policy), or asks the
// config's built-in policy for them (the "expert", e.g. the oracle for imitation learning or for checking that
// a Python-driven loop reproduces `batchnav eval`).
//
//   auto env = BatchEnv::Create({.config_path = "configs/oracle.yaml", .num_envs = 8});
//   (*env)->Reset();
//   (*env)->Step(actions);   // int32 [num_envs]; finished() lists the episodes that ended
//
// Every observation buffer (the simulator's depth/semantic/RGB images and episode columns) is allocated once
// and stays at the same address for the env's lifetime; Step and Reset overwrite it in place.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/eval/evaluator.h"
#include "src/eval/results.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/episode_source.h"
#include "src/sim/policy.h"
#include "src/sim/slot_scheduler.h"

namespace bn {

class ConfigTree;

struct BatchEnvOptions {
  std::string config_path;             // experiment config (YAML); "" = the defaults
  std::vector<std::string> overrides;  // "a.b=v", as given to --set
  int num_envs = 0;                    // slots; 0 = eval.batch
  int64_t max_episodes = -1;           // the first N episodes in file order, -1 = all
  int threads = -1;                    // worker threads; -1 = eval.threads, 0 = all cores
  bool rgb = false;                    // render RGB as well (always on when the config's policy needs it)
  // When the last episode has started: true starts again at the first one (an endless stream, for training);
  // false lets the slots go idle one by one (an evaluation pass: every episode runs exactly once).
  bool cycle = true;
  bool expert = false;  // build the config's policy (policy.name) so ExpertAct can propose actions
};

// An episode that ended during the last Reset/Step call.
struct FinishedEpisode {
  int slot = -1;
  EpisodeRow row;  // the row `batchnav eval` writes to episodes.jsonl for this episode
};

class BatchEnv {
 public:
  // Loads and checks the config (errors carry the CLI's message), reads the dataset's episodes and creates the
  // simulator. No scene is loaded before Reset.
  static Result<std::unique_ptr<BatchEnv>> Create(const BatchEnvOptions& options);
  ~BatchEnv();
  BatchEnv(const BatchEnv&) = delete;
  BatchEnv& operator=(const BatchEnv&) = delete;

  // Ends whatever runs and starts the slots on the first episodes in file order (deterministic: a second
  // Reset replays the same episodes).
  Status Reset();
  // One lockstep step: move, sense (and the expert's map/plan), score; then every slot whose episode ended is
  // refilled with the next episode, so the observations of a refilled slot are its new episode's first ones.
  // actions[num_envs]: 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT (checked; ignored for idle slots).
  Status Step(const int32_t* actions);
  // The expert's actions for the current observations, into actions[num_envs] (STOP for idle slots).
  Status ExpertAct(int32_t* actions);

  // Steps with actions[t * num_envs ...] for t < steps, timed in C++: the reference for the Python loop's
  // overhead. Returns the agent steps taken (slots running at each step) and the seconds.
  struct Timing {
    int64_t agent_steps = 0;
    double seconds = 0;
  };
  Result<Timing> Benchmark(const int32_t* actions, int64_t steps);

  // ---- Outputs of the last Reset/Step call (valid until the next call) ----
  const std::vector<FinishedEpisode>& finished() const { return finished_; }
  // Episodes that could not start (invalid episode, scene that does not load, start off the navmesh); each is
  // skipped and reported once, with the row `batchnav eval` writes for it.
  const std::vector<EpisodeRow>& errors() const { return errors_; }
  // Per slot, for the episode that ended in the last Step: its success (0 otherwise).
  const float* reward() const { return reward_.data(); }
  // Per slot: the episode ended by STOP (terminated) or by the step limit (truncated).
  const uint8_t* terminated() const { return terminated_.data(); }
  const uint8_t* truncated() const { return truncated_.data(); }

  // ---- State ----
  const BatchSimulator& sim() const { return *sim_; }
  int num_envs() const { return sim_->num_slots(); }
  bool has_expert() const { return expert_ != nullptr; }
  bool started() const { return started_; }
  // True when no slot runs and no episode is left to start (only without cycling).
  bool exhausted() const;
  // The episode (scene) in a slot, "" when the slot is idle.
  const std::string& episode_id(int slot) const;
  const std::string& scene_id(int slot) const;
  const std::string& object_category(int slot) const;
  size_t num_episodes() const { return episodes_.size(); }
  int64_t agent_steps() const { return agent_steps_; }  // since creation
  int64_t episodes_started() const { return scheduler_->started(); }
  const ConfigTree& config() const;

 private:
  BatchEnv();
  Status Refill();
  Status StepUnchecked();

  BatchEnvOptions options_;
  std::unique_ptr<ConfigTree> config_;
  int threads_ = 0;
  std::vector<RunEpisode> episodes_;
  std::unique_ptr<ScenePool> pool_;
  std::unique_ptr<BatchSimulator> sim_;
  std::unique_ptr<Policy> expert_;
  std::unique_ptr<SlotScheduler> scheduler_;  // file order (no loaded-scene preference), cycling as options_.cycle
  bool started_ = false;
  int64_t agent_steps_ = 0;
  std::vector<Action> actions_;
  std::vector<float> reward_;
  std::vector<uint8_t> terminated_, truncated_;
  std::vector<FinishedEpisode> finished_;
  std::vector<EpisodeRow> errors_;
};

// `batchnav eval` as a function: the same config loading, flags and RunEvaluation (the Python `evaluate`).
struct ConfigEvalOptions {
  std::string config_path;
  std::vector<std::string> overrides;
  std::optional<int64_t> episodes;  // --episodes (>= 1); unset = all
  std::optional<int64_t> threads;   // --threads (0 = all cores); unset = eval.threads
  std::optional<int64_t> batch;     // --batch; unset = eval.batch
  std::string out_dir;              // --out; "" = results/<config name>
  bool resume = false;
  bool overwrite = false;  // --overwrite: move the folder's earlier results aside
  bool profile = false;
  bool progress = false;           // the live progress line on stdout
  int64_t save_vis = 0;            // --save-vis N: PNGs of the first N episodes (EvalOptions::save_vis)
  std::optional<ShardSpec> shard;  // --shard I/N: shard I of the selection, in <out>/shards/I-of-N/
};
Result<EvalResult> EvaluateConfig(const ConfigEvalOptions& options);

}  // namespace bn
