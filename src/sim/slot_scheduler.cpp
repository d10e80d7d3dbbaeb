#include "src/sim/slot_scheduler.h"

#include <algorithm>

#include "src/core/cpu_clock.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/step.h"

namespace bn {

namespace {
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

SlotScheduler::SlotScheduler(const std::vector<RunEpisode>& episodes, std::vector<size_t> order, SceneSource* scenes,
                             const SlotSchedulerOptions& options, int num_slots)
    : episodes_(episodes),
      order_(std::move(order)),
      scenes_(scenes),
      options_(options),
      slot_episode_(static_cast<size_t>(num_slots), -1),
      slot_start_(static_cast<size_t>(num_slots)) {
  BeginPass();
}

void SlotScheduler::BeginPass() {
  picked_.assign(order_.size(), 0);
  next_ = 0;
  remaining_ = order_.size();
  for (size_t index : order_) scene_users_[episodes_[index].spec.scene_id]++;
}

bool SlotScheduler::HasNext() const { return remaining_ > 0 || (options_.cycle && !order_.empty()); }

bool SlotScheduler::AnyRunning() const {
  return std::any_of(slot_episode_.begin(), slot_episode_.end(), [](int64_t e) { return e >= 0; });
}

double SlotScheduler::SecondsRunning(int slot) const { return SecondsSince(slot_start_[static_cast<size_t>(slot)]); }

size_t SlotScheduler::Pick() {
  if (remaining_ == 0) BeginPass();  // cycling (HasNext() holds)
  while (next_ < order_.size() && picked_[next_]) ++next_;
  size_t pick = next_;
  if (options_.prefer_loaded_scenes) {
    for (size_t k = next_; k < order_.size(); ++k) {
      if (!picked_[k] && scenes_->Loaded(episodes_[order_[k]].spec.scene_id)) {
        pick = k;
        break;
      }
    }
  }
  picked_[pick] = 1;
  --remaining_;
  return pick;
}

void SlotScheduler::DropSceneUse(const std::string& scene_id) {
  if (--scene_users_[scene_id] <= 0) release_candidates_.push_back(scene_id);
}

// Only after a refill, so that a slot moving on to the next episode of the same scene does not unload and
// reload it.
void SlotScheduler::ReleaseUnusedScenes() {
  for (const std::string& id : release_candidates_) {
    auto it = scene_users_.find(id);
    if (it != scene_users_.end() && it->second <= 0) {
      scene_users_.erase(it);
      scenes_->Release(id);
    }
  }
  release_candidates_.clear();
}

Status SlotScheduler::Refill(BatchSimulator& sim, Policy* policy, EpisodeObserver* observer, StageTimes* times,
                             std::vector<EpisodeStartError>* errors) {
  auto fail = [&](size_t episode, std::string message, bool scene_failed) {
    if (failures_in_a_row_++ == 0) first_error_ = message;
    DropSceneUse(episodes_[episode].spec.scene_id);
    errors->push_back({episode, std::move(message), scene_failed});
  };
  Clock::time_point lap = Clock::now();
  std::vector<int> free_slots;
  for (int s = 0; s < sim.num_slots(); ++s) {
    if (slot_episode_[static_cast<size_t>(s)] < 0) free_slots.push_back(s);
  }
  while (!free_slots.empty() && HasNext()) {
    std::vector<int> reset_slots;
    std::vector<size_t> reset_episodes;
    std::vector<const EpisodeSpec*> specs;
    std::vector<const SceneResources*> scenes;
    for (int slot : free_slots) {
      while (HasNext()) {
        if (options_.cycle && failures_in_a_row_ >= order_.size()) {
          // Every episode of a whole pass failed to start: cycling would spin forever.
          return InvalidArgument("none of the " + std::to_string(order_.size()) + " episodes of " + options_.list_name +
                                 " could start (first error: " + first_error_ + ")");
        }
        const size_t index = order_[Pick()];
        const RunEpisode& episode = episodes_[index];
        if (!episode.error.empty()) {
          fail(index, episode.error, false);
          continue;
        }
        const bool load = !scenes_->Loaded(episode.spec.scene_id);
        const double cpu = load ? ProcessCpuSeconds() : 0;
        auto scene = scenes_->Acquire(episode.spec.scene_id, episode.scene_path);
        if (load) scene_load_cpu_s_ += ProcessCpuSeconds() - cpu;
        if (!scene.ok()) {
          fail(index, scene.status().message(), true);  // it names the scene and its path once
          continue;
        }
        reset_slots.push_back(slot);
        reset_episodes.push_back(index);
        specs.push_back(&episode.spec);
        scenes.push_back(*scene);
        break;
      }
    }
    free_slots.clear();
    if (reset_slots.empty()) break;
    const std::vector<Status> status = sim.Reset(reset_slots, specs, scenes);
    std::vector<int> started_slots;
    std::vector<size_t> started_episodes;
    for (size_t i = 0; i < reset_slots.size(); ++i) {
      const int slot = reset_slots[i];
      if (!status[i].ok()) {
        fail(reset_episodes[i], status[i].message(), false);
        free_slots.push_back(slot);  // the slot takes the next episode
        continue;
      }
      failures_in_a_row_ = 0;
      ++started_;
      slot_episode_[static_cast<size_t>(slot)] = static_cast<int64_t>(reset_episodes[i]);
      slot_start_[static_cast<size_t>(slot)] = Clock::now();
      started_slots.push_back(slot);
      started_episodes.push_back(reset_episodes[i]);
    }
    if (times) times->reset += SecondsSince(lap);
    ResetStage(sim, policy, started_slots, started_episodes, observer, times);
    lap = Clock::now();
  }
  ReleaseUnusedScenes();
  if (times) times->reset += SecondsSince(lap);
  return Status::Ok();
}

void SlotScheduler::Release(BatchSimulator& sim, int slot) {
  int64_t& episode = slot_episode_[static_cast<size_t>(slot)];
  if (episode < 0) return;
  sim.Release(slot);
  DropSceneUse(episodes_[static_cast<size_t>(episode)].spec.scene_id);
  episode = -1;
}

void SlotScheduler::Restart(BatchSimulator& sim) {
  for (int s = 0; s < static_cast<int>(slot_episode_.size()); ++s) Release(sim, s);
  for (size_t k = 0; k < order_.size(); ++k) {
    if (!picked_[k]) DropSceneUse(episodes_[order_[k]].spec.scene_id);
  }
  failures_in_a_row_ = 0;
  BeginPass();
}

}  // namespace bn
