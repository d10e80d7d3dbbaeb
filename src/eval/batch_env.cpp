#include "src/eval/batch_env.h"

#include <algorithm>

#include "src/core/parallel.h"
#include "src/data/episode_io.h"
#include "src/eval/config.h"
#include "src/eval/episode_rows.h"
#include "src/eval/episode_source.h"
#include "src/eval/eval_setup.h"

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
  if (options.num_envs < 0) return InvalidArgument("num_envs must be positive (got " + std::to_string(options.num_envs) + ")");
  if (options.threads < -1) return InvalidArgument("threads must be >= 0 (got " + std::to_string(options.threads) + ")");
  std::unique_ptr<BatchEnv> env(new BatchEnv());
  env->options_ = options;
  env->threads_ = options.threads >= 0 ? options.threads : eval.threads;
  const int slots = options.num_envs > 0 ? options.num_envs : eval.batch;
  auto limit = LimitThreads(env->threads_);

  BN_ASSIGN_OR_RETURN(Dataset dataset, LoadDataset(eval.split_file));
  BN_ASSIGN_OR_RETURN(env->episodes_, BuildRunEpisodes(dataset, eval.scenes_dir, options.max_episodes));
  if (env->episodes_.empty()) return InvalidArgument(eval.split_file + ": no episodes to run");
  env->split_file_ = eval.split_file;

  SimConfig sim = eval.sim;
  sim.rgb = sim.rgb || options.rgb;
  BN_ASSIGN_OR_RETURN(env->sim_, BatchSimulator::Create(sim, slots));
  if (options.expert) {
    BN_ASSIGN_OR_RETURN(env->expert_, MakePolicyFromConfig(config, sim, slots));
  }
  SceneSetup scenes = eval.scenes;
  BN_RETURN_IF_ERROR(ReadDatasetSceneRecord(eval.split_file, &scenes));
  env->pool_ = std::make_unique<ScenePool>(eval.navmesh, std::move(scenes));
  env->config_ = std::make_unique<ConfigTree>(std::move(config));

  const size_t n = static_cast<size_t>(slots);
  env->slot_start_.assign(n, Clock::now());
  env->actions_.assign(n, Action::kStop);
  env->reward_.assign(n, 0.f);
  env->terminated_.assign(n, 0);
  env->truncated_.assign(n, 0);
  return env;
}

const ConfigTree& BatchEnv::config() const { return *config_; }

bool BatchEnv::HasNext() const { return options_.cycle || next_episode_ < episodes_.size(); }

size_t BatchEnv::TakeNext() {
  if (next_episode_ == episodes_.size()) next_episode_ = 0;  // only reached when cycling
  return next_episode_++;
}

bool BatchEnv::exhausted() const {
  if (!started_ || HasNext()) return false;
  const EpisodeBatch& b = sim_->batch();
  return std::none_of(b.active.begin(), b.active.end(), [](uint8_t a) { return a != 0; });
}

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

void BatchEnv::DropSceneUse(const std::string& scene_id) {
  if (--scene_users_[scene_id] <= 0) release_candidates_.push_back(scene_id);
}

// A scene is released only after the refill, so that a slot moving on to the next episode of the same scene
// does not unload and reload it.
void BatchEnv::ReleaseUnusedScenes() {
  for (const std::string& id : release_candidates_) {
    auto it = scene_users_.find(id);
    if (it != scene_users_.end() && it->second <= 0) {
      scene_users_.erase(it);
      pool_->Release(id);
    }
  }
  release_candidates_.clear();
}

Status BatchEnv::Refill(std::vector<int> free_slots) {
  while (!free_slots.empty() && HasNext()) {
    std::vector<int> reset_slots;
    std::vector<const EpisodeSpec*> specs;
    std::vector<const SceneResources*> scenes;
    for (int slot : free_slots) {
      while (HasNext()) {
        // Every episode of a whole pass failed to start: cycling would spin forever.
        if (failures_in_a_row_ >= episodes_.size()) {
          return InvalidArgument("none of the " + std::to_string(episodes_.size()) + " episodes of " + split_file_ +
                                 " could start" + (errors_.empty() ? "" : " (first error: " + *errors_.front().error + ")"));
        }
        RunEpisode& episode = episodes_[TakeNext()];
        if (!episode.error.empty()) {
          errors_.push_back(ErrorEpisodeRow(episode.spec, episode.error));
          ++failures_in_a_row_;
          continue;
        }
        auto scene = pool_->Acquire(episode.spec.scene_id, episode.scene_path);
        if (!scene.ok()) {
          errors_.push_back(ErrorEpisodeRow(episode.spec, "scene " + episode.scene_path + ": " + scene.status().message()));
          ++failures_in_a_row_;
          continue;
        }
        scene_users_[episode.spec.scene_id]++;
        reset_slots.push_back(slot);
        specs.push_back(&episode.spec);
        scenes.push_back(*scene);
        break;
      }
    }
    free_slots.clear();
    if (reset_slots.empty()) break;
    const std::vector<Status> status = sim_->Reset(reset_slots, specs, scenes);
    const auto now = Clock::now();
    for (size_t i = 0; i < reset_slots.size(); ++i) {
      const int slot = reset_slots[i];
      if (!status[i].ok()) {
        errors_.push_back(ErrorEpisodeRow(*specs[i], status[i].message()));
        DropSceneUse(specs[i]->scene_id);
        ++failures_in_a_row_;
        free_slots.push_back(slot);  // try the next episode in this slot
        continue;
      }
      failures_in_a_row_ = 0;
      ++started_episodes_;
      if (expert_) expert_->Reset(slot, *sim_);
      slot_start_[static_cast<size_t>(slot)] = now;
    }
  }
  return Status::Ok();
}

Status BatchEnv::Reset() {
  auto limit = LimitThreads(threads_);
  finished_.clear();
  errors_.clear();
  std::fill(reward_.begin(), reward_.end(), 0.f);
  std::fill(terminated_.begin(), terminated_.end(), 0);
  std::fill(truncated_.begin(), truncated_.end(), 0);
  std::vector<int> all(static_cast<size_t>(num_envs()));
  for (int s = 0; s < num_envs(); ++s) {
    all[static_cast<size_t>(s)] = s;
    if (sim_->batch().active[s]) {
      DropSceneUse(sim_->batch().episode[s]->scene_id);
      sim_->Release(s);
    }
  }
  next_episode_ = 0;
  failures_in_a_row_ = 0;
  started_ = true;
  Status status = Refill(std::move(all));
  ReleaseUnusedScenes();
  return status;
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
  // The stages of ARCHITECTURE §1 without act (the caller acted): move, sense, map, plan, score.
  for (int s = 0; s < num_envs(); ++s) {
    if (sim_->Running(s) && !(expert_ && expert_->Frozen(s))) ++agent_steps_;
  }
  if (expert_) {
    sim_->Move(actions_.data(), [this](int s) { return expert_->Frozen(s); });
  } else {
    sim_->Move(actions_.data());
  }
  sim_->Sense();
  if (expert_) {
    expert_->Map(*sim_);
    expert_->Plan(*sim_);
  }
  sim_->Score();

  std::vector<int> free_slots;
  const auto now = Clock::now();
  for (int s : sim_->finished()) {
    const PolicyEpisodeStats stats = expert_ ? expert_->Stats(s) : PolicyEpisodeStats{};
    const double wall_s = std::chrono::duration<double>(now - slot_start_[static_cast<size_t>(s)]).count();
    FinishedEpisode f{s, FinishedEpisodeRow(*sim_, s, stats, wall_s)};
    reward_[static_cast<size_t>(s)] = static_cast<float>(f.row.success);
    const bool stopped = sim_->batch().stop_called[s] != 0;
    terminated_[static_cast<size_t>(s)] = stopped ? 1 : 0;
    truncated_[static_cast<size_t>(s)] = stopped ? 0 : 1;
    DropSceneUse(f.row.scene_id);
    finished_.push_back(std::move(f));
    sim_->Release(s);
    free_slots.push_back(s);
  }
  Status status = Refill(std::move(free_slots));
  ReleaseUnusedScenes();
  return status;
}

Status BatchEnv::ExpertAct(int32_t* actions) {
  if (!expert_) return InvalidArgument("this env has no expert (create it with expert=True)");
  if (!started_) return InvalidArgument("expert_actions() before reset()");
  auto limit = LimitThreads(threads_);
  std::vector<Action> out(static_cast<size_t>(num_envs()), Action::kStop);
  expert_->Pump();
  expert_->Act(*sim_, out.data());
  for (int s = 0; s < num_envs(); ++s) actions[s] = sim_->Running(s) ? static_cast<int32_t>(out[static_cast<size_t>(s)]) : 0;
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
  if (o.episodes >= 0) options.max_episodes = o.episodes;
  if (o.threads >= 0) options.threads = o.threads;
  if (o.batch >= 0) options.batch = o.batch;
  if (!o.out_dir.empty()) options.out_dir = o.out_dir;
  options.resume = o.resume;
  options.profile = o.profile;
  options.progress = o.progress;
  options.save_vis = o.save_vis;
  return RunEvaluation(options);
}

}  // namespace bn
