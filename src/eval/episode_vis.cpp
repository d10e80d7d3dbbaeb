#include "src/eval/episode_vis.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "src/core/log.h"
#include "src/eval/results.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/episode_spec.h"
#include "src/sim/fpe_map.h"
#include "src/sim/policy.h"

namespace bn {

namespace {

namespace fs = std::filesystem;

std::string Sanitize(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return out;
}

}  // namespace

std::string VisFolderName(const std::string& scene_id, const std::string& episode_id) {
  return Sanitize(scene_id) + "__" + Sanitize(episode_id);
}

void VisSink::Fail(const std::string& message) {
  if (failures_.fetch_add(1) == 0) {
    LogWarning("--save-vis: " + message +
               " (the run goes on without this episode's remaining images; later "
               "vis errors are counted, not printed)");
  }
}

// ---- Recorder ----

void EpisodeVisRecorder::Begin(const std::string& dir, const EpisodeSpec& spec, const SceneResources& scene,
                               const AgentPose& start, const FpeEpisodeMap* map) {
  dir_ = dir;
  failed_ = false;
  plans_ = 0;
  trajectory_.clear();
  last_frontiers_.clear();
  episode_label_ = spec.episode_id + ": " + spec.object_category;
  std::error_code ec;
  fs::remove_all(dir_, ec);  // a stale folder of an earlier run must not mix with this one
  ec.clear();
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) {
    failed_ = true;
    if (sink_) sink_->Fail("cannot create folder " + dir_ + ": " + (ec ? ec.message() : "not a directory"));
  }
  const SceneMesh* mesh = scene.mesh.get();
  frame_ = MakeVisFrame(map, mesh, start.position);
  floor_plan_ = mesh ? RasterizeFloorPlan(*mesh, frame_) : std::vector<uint8_t>();
  goals_ = GoalsOf(spec, mesh);
  trajectory_.push_back(start.position);
}

void EpisodeVisRecorder::Write(const VisImage& image, const std::string& path) {
  const Status s = WritePng(image, path);
  if (s.ok()) {
    if (sink_) sink_->Wrote();
    return;
  }
  failed_ = true;
  if (sink_) sink_->Fail(s.message());
}

void EpisodeVisRecorder::OnPlan(const PlanSnapshotView& plan) {
  const int64_t index = plans_++;
  last_frontiers_.assign(plan.frontier_points.begin(), plan.frontier_points.end());
  if (failed_ || !plan.map) return;
  VisPlanDrawing d;
  d.frame = frame_;
  const bool same_grid = frame_.grid.width == plan.map->fine.width && frame_.grid.height == plan.map->fine.height &&
                         frame_.grid.origin_x_m == plan.map->fine.origin_x_m &&
                         frame_.grid.origin_y_m == plan.map->fine.origin_y_m &&
                         frame_.grid.resolution_m == plan.map->fine.resolution_m;
  if (!same_grid) {  // not expected (the map is sized at reset); draw on the map's own grid without the floor plan
    d.frame = MakeVisFrame(plan.map, nullptr, trajectory_.empty() ? Vec3f{} : trajectory_.front());
  }
  d.floor_plan = same_grid ? &floor_plan_ : nullptr;
  d.goals = &goals_;
  d.trajectory = &trajectory_;
  d.plan_index = index;
  d.episode_label = episode_label_;
  char name[32];
  std::snprintf(name, sizeof(name), "plan_%03lld.png", static_cast<long long>(index));
  Write(RenderPlanImage(d, plan), (fs::path(dir_) / name).string());
}

void EpisodeVisRecorder::Finish(const VisOutcome& outcome, const FpeEpisodeMap* map) {
  if (failed_) return;
  VisEpisodeDrawing d;
  d.frame = frame_;
  d.floor_plan = &floor_plan_;
  d.map = map;
  d.goals = &goals_;
  d.trajectory = &trajectory_;
  d.frontier_points = map ? &last_frontiers_ : nullptr;
  d.outcome = outcome;
  Write(RenderEpisodeImage(d), (fs::path(dir_) / "episode.png").string());
}

// ---- Evaluator side ----

namespace {
// The slot's episode map of a map-based policy, nullptr for the others.
const FpeEpisodeMap* EpisodeMapOf(Policy* policy, int slot) {
  const auto* observable = dynamic_cast<const PlanObservable*>(policy);
  return observable ? observable->EpisodeMapOf(slot) : nullptr;
}
}  // namespace

EvalVis::EvalVis(const std::string& out_dir, int64_t first_n, int num_slots)
    : root_((fs::path(out_dir) / "vis").string()), first_n_(first_n) {
  if (!enabled()) return;
  recorders_.resize(static_cast<size_t>(num_slots));
  attached_.assign(static_cast<size_t>(num_slots), 0);
  last_steps_.assign(static_cast<size_t>(num_slots), 0);
}

void EvalVis::OnEpisodeStart(int slot, size_t episode_index, const BatchSimulator& sim, Policy* policy) {
  if (!enabled()) return;
  if (attached_[slot]) Detach(slot, policy);
  if (static_cast<int64_t>(episode_index) >= first_n_) return;
  std::unique_ptr<EpisodeVisRecorder>& rec = recorders_[slot];
  if (!rec) rec = std::make_unique<EpisodeVisRecorder>(&sink_);
  const EpisodeBatch& b = sim.batch();
  const EpisodeSpec& spec = *b.episode[slot];
  PlanObservable* observable = dynamic_cast<PlanObservable*>(policy);
  rec->Begin((fs::path(root_) / VisFolderName(spec.scene_id, spec.episode_id)).string(), spec, *b.scene[slot],
             b.Pose(slot), observable ? observable->EpisodeMapOf(slot) : nullptr);
  if (observable) observable->SetPlanObserver(slot, rec.get());
  attached_[slot] = 1;
  last_steps_[slot] = b.steps[slot];
  recording_.push_back(slot);
}

void EvalVis::OnStep(const BatchSimulator& sim) {
  const EpisodeBatch& b = sim.batch();
  for (int s : recording_) {
    if (b.steps[s] == last_steps_[s]) continue;  // frozen this step
    last_steps_[s] = b.steps[s];
    recorders_[s]->RecordPosition(b.position[s]);
  }
}

void EvalVis::OnFinish(int slot, const BatchSimulator& sim, Policy* policy, const EpisodeRow& row) {
  if (!enabled() || !attached_[slot]) return;
  VisOutcome o;
  o.scene_id = row.scene_id;
  o.episode_id = row.episode_id;
  o.object_category = row.object_category;
  o.finished = true;
  o.success = row.success;
  o.spl = row.spl;
  o.steps = row.steps;
  o.plans = row.plans;
  o.stop_called = sim.batch().stop_called[slot] != 0;
  o.failure_cause = row.failure_cause;
  recorders_[slot]->Finish(o, EpisodeMapOf(policy, slot));
  Detach(slot, policy);
}

void EvalVis::Close(const BatchSimulator& sim, Policy* policy) {
  if (!enabled()) return;
  const EpisodeBatch& b = sim.batch();
  for (int s : std::vector<int>(recording_)) {
    VisOutcome o;
    if (b.episode[s]) {
      o.scene_id = b.episode[s]->scene_id;
      o.episode_id = b.episode[s]->episode_id;
      o.object_category = b.episode[s]->object_category;
    }
    o.finished = false;
    o.steps = b.steps[s];
    o.plans = recorders_[s]->plans();
    recorders_[s]->Finish(o, EpisodeMapOf(policy, s));
    Detach(s, policy);
  }
  if (sink_.failures() > 0) {
    LogWarning("--save-vis: " + std::to_string(sink_.failures()) + " image(s) or folder(s) under " + root_ +
               " could not be written; " + std::to_string(sink_.files()) + " written");
  }
}

void EvalVis::Detach(int slot, Policy* policy) {
  if (auto* observable = dynamic_cast<PlanObservable*>(policy)) observable->SetPlanObserver(slot, nullptr);
  attached_[slot] = 0;
  recording_.erase(std::remove(recording_.begin(), recording_.end(), slot), recording_.end());
}

}  // namespace bn
