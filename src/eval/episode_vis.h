#pragma once
// `batchnav eval --save-vis N`: top-down PNGs of the first N episodes (file order), the debugging view of the
// paper's Figures 2-4. Per episode, in <out>/vis/<scene id, '/' -> '_'>__<episode id>/:
//   plan_000.png, plan_001.png, ...  one per plan, drawn when the policy plans (PlanObserver): the action value
//                                    map A (left) and the fused value map V (right) over the agent's map, with
//                                    frontier points, p*, the A* path, the waypoint and the agent's pose
//   episode.png                      at the end: floor plan, explored area, obstacles, the last plan's
//                                    frontiers, the trajectory, goal objects and view points, start and stop
// Orientation: looking down from above, +X to the right and +Z down, so a yaw-0 heading (-Z) points up and
// the picture is not mirrored. Policies without a map (oracle, random) get episode.png without map layers.
//
// A slot without a recorder pays nothing: the evaluator keeps a list of the slots that record. Nothing here
// changes what a policy does, so episodes.jsonl is identical with and without --save-vis. A PNG that cannot
// be written is reported once (naming the file) and the run goes on; the recorder of that episode stops
// writing.
//
// This half records (which episodes, their folders, the trajectory, when to draw); episode_vis_draw.h draws.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/core/vec.h"
#include "src/eval/episode_vis_draw.h"
#include "src/sim/plan_observer.h"
#include "src/sim/step.h"

namespace bn {

struct EpisodeSpec;
struct SceneResources;
struct FpeEpisodeMap;
struct EpisodeRow;
class BatchSimulator;
class Policy;

// "<scene id with every character outside [A-Za-z0-9._-] replaced by '_'>__<episode id, likewise>".
std::string VisFolderName(const std::string& scene_id, const std::string& episode_id);

// Counts vis files and failures of a run; reports the first failure (naming the file) and stays quiet after.
class VisSink {
 public:
  void Wrote() { files_.fetch_add(1, std::memory_order_relaxed); }
  void Fail(const std::string& message);
  int64_t files() const { return files_.load(); }
  int64_t failures() const { return failures_.load(); }

 private:
  std::atomic<int64_t> files_{0}, failures_{0};
};

// One slot's recorder; reused for every vis episode of the slot.
class EpisodeVisRecorder final : public PlanObserver {
 public:
  explicit EpisodeVisRecorder(VisSink* sink) : sink_(sink) {}

  // A new episode: (re)creates `dir` empty, rasterises the floor plan. `map` is the slot's episode map
  // after the policy's Reset (nullptr without one); `start` the snapped start pose.
  void Begin(const std::string& dir, const EpisodeSpec& spec, const SceneResources& scene, const AgentPose& start,
             const FpeEpisodeMap* map);
  // The agent's base position after a step.
  void RecordPosition(const Vec3f& position) { trajectory_.push_back(position); }
  // Draws and writes plan_NNN.png (on the worker thread that planned; touches this recorder only).
  void OnPlan(const PlanSnapshotView& plan) override;
  // Draws and writes episode.png. `map` as at the end of the episode (nullptr without one).
  void Finish(const VisOutcome& outcome, const FpeEpisodeMap* map);

  const std::string& dir() const { return dir_; }
  int64_t plans() const { return plans_; }
  const std::vector<Vec3f>& trajectory() const { return trajectory_; }

 private:
  void Write(const VisImage& image, const std::string& path);

  VisSink* sink_;
  bool failed_ = false;  // a write failed: this episode writes nothing more
  std::string dir_, episode_label_;
  VisFrame frame_;
  std::vector<uint8_t> floor_plan_;
  VisGoals goals_;
  std::vector<Vec3f> trajectory_;
  std::vector<kernels::Point2d> last_frontiers_;
  int64_t plans_ = 0;
};

// The evaluator's side of --save-vis: recorders for the first `first_n` episodes (indices in file order),
// attached to the slots that run them.
class EvalVis final : public EpisodeObserver {
 public:
  EvalVis(const std::string& out_dir, int64_t first_n, int num_slots);
  bool enabled() const { return first_n_ > 0; }
  // After the simulator and the policy reset `slot` for episode `episode_index` (file order), before the
  // episode's first frame is mapped and planned on (ResetStage).
  void OnEpisodeStart(int slot, size_t episode_index, const BatchSimulator& sim, Policy* policy) override;
  // After every step: the recording slots append their position when it took a step.
  void OnStep(const BatchSimulator& sim);
  // Before the simulator releases a finished slot.
  void OnFinish(int slot, const BatchSimulator& sim, Policy* policy, const EpisodeRow& row);
  // At the end of the run (recorders of unfinished episodes write episode.png with finished = false).
  void Close(const BatchSimulator& sim, Policy* policy);
  const VisSink& sink() const { return sink_; }

 private:
  void Detach(int slot, Policy* policy);

  std::string root_;
  int64_t first_n_;
  VisSink sink_;
  std::vector<std::unique_ptr<EpisodeVisRecorder>> recorders_;  // [slots], made on first use
  std::vector<uint8_t> attached_;                               // [slots]
  std::vector<int32_t> last_steps_;                             // [slots]
  std::vector<int> recording_;                                  // slots with an attached recorder
};

}  // namespace bn
