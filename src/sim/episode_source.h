#pragma once
// The pieces an evaluation and a Python BatchEnv share: a dataset's episodes as simulator specs (RunEpisode,
// src/sim/slot_scheduler.h), and a pool of loaded scenes (mesh, Embree BVH, navmesh) that are loaded on first
// use and released when the SlotScheduler no longer needs them.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/core/config_keys.h"
#include "src/core/status.h"
#include "src/data/episode.h"
#include "src/nav/navmesh_settings.h"
#include "src/scene/scene_loader.h"
#include "src/sim/episode_spec.h"
#include "src/sim/slot_scheduler.h"

namespace bn {

// The episodes of a run in file order, each validated (ValidateEpisode): with episodes_per_scene > 0 only
// the first that many of each scene (the paper's reduced splits), then the first `max_episodes` of those
// (-1 = all). A scene path that escapes `scenes_dir` (the working folder when it is empty) after resolving
// symlinks and ".." makes that episode an error row naming the path, unless `allow_outside_paths`
// (dataset.allow_outside_paths).
Result<std::vector<RunEpisode>> BuildRunEpisodes(const Dataset& dataset, const std::string& scenes_dir,
                                                 int64_t max_episodes, bool allow_outside_paths = false,
                                                 int64_t episodes_per_scene = 0);

// How the scenes of a run are loaded: the same edits and navmesh cache for eval, BatchEnv and benchmarks.
struct SceneSetup {
  SceneLoadOptions load;  // scene.up, scene.scale, scene.remove, navmesh.non_walkable (semantics: auto-detect)
  // Which of those keys the config set itself (not defaults): they replace what a dataset's record says.
  std::vector<std::string> explicit_keys;
  std::string cache_dir;                             // dataset.cache_dir ("" = DefaultCacheDir())
  std::map<std::string, SceneLoadOptions> recorded;  // by scene_id: the dataset's <split>.scenes.yaml
};
// scene.up, scene.scale, scene.remove, navmesh.non_walkable into `load`; dataset.cache_dir (DatasetConfigKeys) into
// cache_dir. explicit_keys and recorded are filled by the caller (from the config's origins, the dataset's record).
const KeyTable<SceneSetup>& SceneSetupKeys();

// Reads the scene record beside `split_file` (SceneRecordPathFor; none is fine) into setup->recorded.
Status ReadDatasetSceneRecord(const std::string& split_file, SceneSetup* setup);
// The load options of one scene: its recorded ones with the explicitly set config keys on top, or the config's.
SceneLoadOptions SceneLoadOptionsFor(const SceneSetup& setup, const std::string& scene_id);
// Equal for two setups exactly when they load every scene the same way: runs may share a ScenePool only then.
std::string SceneSetupKey(const SceneSetup& setup);

// The scenes of a run for the SlotScheduler.
class ScenePool final : public SceneSource {
 public:
  // `scenes_dir` (what scene ids were resolved against) only names the folder in the hint for a missing scene.
  explicit ScenePool(const NavMeshSettings& settings, SceneSetup setup = {}, std::string scenes_dir = "")
      : settings_(settings), setup_(std::move(setup)), scenes_dir_(std::move(scenes_dir)) {}

  // The scene, loading it (and building or loading its navmesh) if needed. A scene that fails to load is
  // reported once on stderr and remembered: every later Acquire of it returns the same error at once, so its
  // episodes become error rows without reloading it. The message names the scene id and its path once, with a
  // hint naming dataset.scenes_dir when the file does not exist.
  Result<const SceneResources*> Acquire(const std::string& scene_id, const std::string& path) override;
  bool Loaded(const std::string& scene_id) const override { return scenes_.count(scene_id) > 0; }
  void Release(const std::string& scene_id) override {
    if (!keep_loaded_) scenes_.erase(scene_id);
  }
  // Keep every scene once loaded (Release does nothing): a pool shared by several runs in one process (a
  // study's cells) loads each scene once.
  void set_keep_loaded(bool keep) { keep_loaded_ = keep; }
  size_t size() const { return scenes_.size(); }
  double load_seconds() const { return load_seconds_; }

 private:
  NavMeshSettings settings_;
  SceneSetup setup_;
  std::string scenes_dir_;
  std::map<std::string, std::unique_ptr<SceneResources>> scenes_;
  std::map<std::string, Status> failed_;  // scene id -> why it did not load
  double load_seconds_ = 0;
  bool keep_loaded_ = false;
};

}  // namespace bn
