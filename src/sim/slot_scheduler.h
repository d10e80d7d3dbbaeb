#pragma once
// Which episode runs in which slot: SlotScheduler refills the free slots of a BatchSimulator from a list of
// episodes, loads their scenes through a SceneSource and releases a scene when nothing needs it any more, and
// reports the episodes that cannot start (they become error rows; the run goes on). `batchnav eval`
// (RunEvaluation) and the Python BatchEnv both schedule with it:
//
//   SlotScheduler scheduler(episodes, order, &scene_pool, options, sim.num_slots());
//   while (scheduler.HasNext() || scheduler.AnyRunning()) {
//     scheduler.Refill(sim, policy, observer, &times, &errors);   // + ResetStage on the new episodes
//     StepBatch(sim, policy, actions, ActionSource::kPolicy, &times);
//     for (int s : sim.finished()) { /* read the row */ scheduler.Release(sim, s); }
//   }
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/sim/episode_spec.h"

namespace bn {

class BatchSimulator;
class Policy;
class EpisodeObserver;
struct StageTimes;

// One episode of a run.
struct RunEpisode {
  EpisodeSpec spec;        // episode_id = habitat's index-based id (Episode::HabitatEpisodeId)
  std::string scene_path;  // scene_id resolved against the scenes folder
  std::string error;       // non-empty when it cannot run (then it becomes an error row)
};

// Where scenes come from (src/sim/episode_source.h: ScenePool loads the mesh, BVH and navmesh).
class SceneSource {
 public:
  virtual ~SceneSource() = default;
  // The scene, loading it if needed; errors name the file.
  virtual Result<const SceneResources*> Acquire(const std::string& scene_id, const std::string& path) = 0;
  virtual bool Loaded(const std::string& scene_id) const = 0;
  // No slot uses the scene any more and no episode still to start in this pass needs it.
  virtual void Release(const std::string& scene_id) = 0;
};

struct SlotSchedulerOptions {
  // true: a free slot takes the first episode (in list order) whose scene is loaded, else the next one (the
  // evaluator: each scene is loaded once when its episodes are contiguous or not). false: strictly list order.
  bool prefer_loaded_scenes = true;
  // true: after the last episode start again at the first (an endless stream); false: slots go idle.
  bool cycle = false;
  std::string list_name = "the list";  // names the episode list in the error when no episode can start
};

// An episode that could not start: invalid, its scene did not load, or the simulator's reset failed (start off
// the navmesh, no reachable view point).
struct EpisodeStartError {
  size_t episode = 0;         // index into the episode list
  std::string message;        // the error row's `error`
  bool scene_failed = false;  // the scene did not load
};

class SlotScheduler {
 public:
  // `episodes` and `scenes` outlive the scheduler; `order` lists the indices into `episodes` to run, in order
  // (e.g. the ones an earlier run did not finish).
  SlotScheduler(const std::vector<RunEpisode>& episodes, std::vector<size_t> order, SceneSource* scenes,
                const SlotSchedulerOptions& options, int num_slots);

  // Starts an episode in every free slot: picks it, acquires its scene, resets the simulator (all together),
  // then ResetStage (the policy's Reset, `observer`, the first frame's map and plan). An episode that cannot
  // start is appended to `errors` and the slot takes the next one. Releases the scenes nothing needs any more.
  // policy, observer and times may be nullptr. Fails only when cycling and a whole pass of episodes failed to
  // start (nothing could ever run).
  Status Refill(BatchSimulator& sim, Policy* policy, EpisodeObserver* observer, StageTimes* times,
                std::vector<EpisodeStartError>* errors);
  // After the slot's finished episode was read out: frees the slot (sim.Release) and drops its scene use.
  void Release(BatchSimulator& sim, int slot);
  // Frees every slot and starts over at the first episode of the order (the next Refill replays it).
  void Restart(BatchSimulator& sim);

  // An episode is left to start (always when cycling over a non-empty order).
  bool HasNext() const;
  bool AnyRunning() const;
  // The index into the episode list of the slot's episode, -1 when the slot is free.
  int64_t episode(int slot) const { return slot_episode_[static_cast<size_t>(slot)]; }
  // Wall seconds since the slot's episode started (the row's wall_s).
  double SecondsRunning(int slot) const;
  int64_t started() const { return started_; }  // episodes started since construction
  // Process CPU seconds spent in SceneSource::Acquire calls that loaded a scene (to leave out of per-CPU rates).
  double scene_load_cpu_s() const { return scene_load_cpu_s_; }

 private:
  // The next episode to start (index into order_); needs HasNext().
  size_t Pick();
  void BeginPass();
  void DropSceneUse(const std::string& scene_id);
  void ReleaseUnusedScenes();

  const std::vector<RunEpisode>& episodes_;
  std::vector<size_t> order_;
  SceneSource* scenes_;
  SlotSchedulerOptions options_;
  std::vector<int64_t> slot_episode_;                              // [N] index into episodes_, -1 free
  std::vector<std::chrono::steady_clock::time_point> slot_start_;  // [N]
  std::vector<uint8_t> picked_;                                    // [order] started in this pass
  size_t next_ = 0;                             // order_[next_..] hold the first episode not started in this pass
  size_t remaining_ = 0;                        // episodes not started in this pass
  std::map<std::string, int64_t> scene_users_;  // running slots + episodes still to start in this pass
  std::vector<std::string> release_candidates_;
  size_t failures_in_a_row_ = 0;  // episodes that could not start since the last one that did
  std::string first_error_;
  int64_t started_ = 0;
  double scene_load_cpu_s_ = 0;
};

}  // namespace bn
