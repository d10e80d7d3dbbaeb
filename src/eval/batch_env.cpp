#include "src/eval/batch_env.h"

#include <algorithm>
#include <chrono>

#include "src/core/parallel.h"
#include "src/data/episode_io.h"
#include "src/eval/config.h"
#include "src/eval/episode_rows.h"
#include "src/eval/eval_setup.h"
#include "src/sim/episode_source.h"
#include "src/sim/step.h"

namespace bn {

namespace {

using Clock = std::chrono::steady_clock;

const std::string kNone;

// The thread limit applies per call, not for the env's lifetime: TBB's limit is process-wide, and two envs
// (or an env and an evaluate() call) with different limits may live side by side in one interpreter.
std::unique_ptr<ThreadLimit> LimitThreads(int threads) {
  return threads > 0 ? std::make_unique<ThreadLimit>(threads) : nullptr;
}

}  // namespace

BatchEnv::BatchEnv() = default;
BatchEnv::~BatchEnv() = default;

Result<std::unique_ptr<BatchEnv>> BatchEnv::Create(const BatchEnvOptions& options) {
  BN_ASSIGN_OR_RETURN(ConfigTree config, LoadConfig(options.config_path, options.overrides));
  BN_ASSIGN_OR_RETURN(EvalOptions eval, EvalOptionsFromConfig(config));
  if (options.num_envs < 0 || options.num_envs > kMaxEvalBatch) {
    return InvalidArgument("num_envs must be in [0, " + std::to_string(kMaxEvalBatch) + "] (0 = eval.batch; got " +
                           std::to_string(options.num_envs) + ")");
  }
  if (options.threads < -1)
    return InvalidArgument("threads must be >= 0 (got " + std::to_string(options.threads) + ")");
  std::unique_ptr<BatchEnv> env(new BatchEnv());
  env->options_ = options;
  env->threads_ = options.threads >= 0 ? options.threads : eval.threads;
  const int slots = options.num_envs > 0 ? options.num_envs : eval.batch;
  auto limit = LimitThreads(env->threads_);

  LoadOptions load;
  load.allow_outside_paths = eval.allow_outside_paths;
  BN_ASSIGN_OR_RETURN(Dataset dataset, LoadDataset(eval.split_file, load));
  BN_ASSIGN_OR_RETURN(env->episodes_, BuildRunEpisodes(dataset, eval.scenes_dir, options.max_episodes,
                                                       eval.allow_outside_paths, eval.episodes_per_scene));
  if (env->episodes_.empty()) return InvalidArgument(eval.split_file + ": no episodes to run");

  SimConfig sim = eval.sim;
  sim.rgb = sim.rgb || options.rgb;
  BN_ASSIGN_OR_RETURN(env->sim_, BatchSimulator::Create(sim, slots));
  if (options.expert) {
    BN_ASSIGN_OR_RETURN(env->expert_, MakePolicyFromConfig(config, sim, slots));
  }
  SceneSetup scenes = eval.scenes;
  BN_RETURN_IF_ERROR(ReadDatasetSceneRecord(eval.split_file, &scenes));
  env->pool_ = std::make_unique<ScenePool>(eval.navmesh, std::move(scenes), eval.scenes_dir);
  std::vector<size_t> order(env->episodes_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  SlotSchedulerOptions schedule;
  schedule.prefer_loaded_scenes = false;  // the documented file order
  schedule.cycle = options.cycle;
  schedule.list_name = eval.split_file;
  env->scheduler_ =
      std::make_unique<SlotScheduler>(env->episodes_, std::move(order), env->pool_.get(), schedule, slots);
  env->config_ = std::make_unique<ConfigTree>(std::move(config));

  const size_t n = static_cast<size_t>(slots);
  env->actions_.assign(n, Action::kStop);
  env->reward_.assign(n, 0.f);
  env->terminated_.assign(n, 0);
  env->truncated_.assign(n, 0);
  return env;
}

const ConfigTree& BatchEnv::config() const { return *config_; }

bool BatchEnv::exhausted() const { return started_ && !scheduler_->HasNext() && !scheduler_->AnyRunning(); }

const std::string& BatchEnv::episode_id(int slot) const {
  const EpisodeSpec* e = sim_->batch().episode[slot];
  return e ? e->episode_id : kNone;
}

const std::string& BatchEnv::scene_id(int slot) const {
  const EpisodeSpec* e = sim_->batch().episode[slot];
  return e ? e->scene_id : kNone;
}

const std::string& BatchEnv::object_category(int slot) const {
  const EpisodeSpec* e = sim_->batch().episode[slot];
  return e ? e->object_category : kNone;
}

Status BatchEnv::Refill() {
  std::vector<EpisodeStartError> errors;
  Status status = scheduler_->Refill(*sim_, expert_.get(), nullptr, nullptr, &errors);
  for (const EpisodeStartError& e : errors) errors_.push_back(ErrorEpisodeRow(episodes_[e.episode].spec, e.message));
  return status;
}

Status BatchEnv::Reset() {
  auto limit = LimitThreads(threads_);
  finished_.clear();
  errors_.clear();
  std::fill(reward_.begin(), reward_.end(), 0.f);
  std::fill(terminated_.begin(), terminated_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
  scheduler_->Restart(*sim_);
  started_ = true;
  return Refill();
}

Status BatchEnv::Step(const int32_t* actions) {
  if (!started_) return InvalidArgument("step() before reset()");
  for (int s = 0; s < num_envs(); ++s) {
    const int32_t a = actions[s];
    if (a < 0 || a >= kNumActions) {
      return InvalidArgument("actions[" + std::to_string(s) + "] = " + std::to_string(a) +
                             " is not an action (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT)");
    }
    actions_[static_cast<size_t>(s)] = static_cast<Action>(a);
  }
  auto limit = LimitThreads(threads_);
  return StepUnchecked();
}

Status BatchEnv::StepUnchecked() {
  finished_.clear();
  errors_.clear();
  std::fill(reward_.begin(), reward_.end(), 0.f);
  std::fill(terminated_.begin(), terminated_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
  // The caller acted: move, sense, (the expert's) map and plan, score.
  agent_steps_ += StepBatch(*sim_, expert_.get(), actions_.data(), ActionSource::kCaller, nullptr);

  for (int s : sim_->finished()) {
    const PolicyEpisodeStats stats = expert_ ? expert_->Stats(s) : PolicyEpisodeStats{};
    FinishedEpisode f{s, FinishedEpisodeRow(*sim_, s, stats, scheduler_->SecondsRunning(s))};
    reward_[static_cast<size_t>(s)] = static_cast<float>(f.row.success);
    const bool stopped = sim_->batch().stop_called[s] != 0;
    terminated_[static_cast<size_t>(s)] = stopped ? 1 : 0;
    truncated_[static_cast<size_t>(s)] = stopped ? 0 : 1;
    finished_.push_back(std::move(f));
    scheduler_->Release(*sim_, s);
  }
  return Refill();
}

Status BatchEnv::ExpertAct(int32_t* actions) {
  if (!expert_) return InvalidArgument("this env has no expert (create it with expert=True)");
  if (!started_) return InvalidArgument("expert_actions() before reset()");
  auto limit = LimitThreads(threads_);
  std::vector<Action> out(static_cast<size_t>(num_envs()), Action::kStop);
  ActStage(*sim_, *expert_, out.data(), nullptr);
  for (int s = 0; s < num_envs(); ++s)
    actions[s] = sim_->Running(s) ? static_cast<int32_t>(out[static_cast<size_t>(s)]) : 0;
  return Status::Ok();
}

Result<BatchEnv::Timing> BatchEnv::Benchmark(const int32_t* actions, int64_t steps) {
  if (steps < 0) return InvalidArgument("steps must be >= 0");
  Timing timing;
  const int64_t before = agent_steps_;
  const auto start = Clock::now();
  for (int64_t t = 0; t < steps; ++t) BN_RETURN_IF_ERROR(Step(actions + t * num_envs()));
  timing.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  timing.agent_steps = agent_steps_ - before;
  return timing;
}

Result<EvalResult> EvaluateConfig(const ConfigEvalOptions& o) {
  BN_ASSIGN_OR_RETURN(ConfigTree config, LoadConfig(o.config_path, o.overrides));
  BN_ASSIGN_OR_RETURN(EvalOptions options, EvalOptionsFromConfig(config));
  // Range-checked like the config keys, before narrowing: --batch 2000000000 or --episodes 0 is an error.
  if (o.episodes && *o.episodes < 1)
    return InvalidArgument("--episodes must be >= 1 (got " + std::to_string(*o.episodes) + ")");
  if (o.threads && (*o.threads < 0 || *o.threads > kMaxEvalThreads)) {
    return InvalidArgument("--threads must be in [0, " + std::to_string(kMaxEvalThreads) + "] (got " +
                           std::to_string(*o.threads) + ")");
  }
  if (o.batch && (*o.batch < 1 || *o.batch > kMaxEvalBatch)) {
    return InvalidArgument("--batch must be in [1, " + std::to_string(kMaxEvalBatch) + "] (got " +
                           std::to_string(*o.batch) + ")");
  }
  if (o.episodes) options.max_episodes = *o.episodes;
  if (o.threads) options.threads = static_cast<int>(*o.threads);
  if (o.batch) options.batch = static_cast<int>(*o.batch);
  if (!o.out_dir.empty()) options.out_dir = o.out_dir;
  options.resume = o.resume;
  options.overwrite = o.overwrite;
  options.profile = o.profile;
  options.progress = o.progress;
  options.save_vis = o.save_vis;
  options.shard = o.shard;
  return RunEvaluation(options);
}

}  // namespace bn
