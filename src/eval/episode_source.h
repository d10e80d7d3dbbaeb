#pragma once
// The pieces an evaluation and a Python BatchEnv share: a dataset's episodes as simulator specs, and a pool of
// loaded scenes (mesh, Embree BVH, navmesh) that are loaded on first use and released when no longer needed.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/data/episode.h"
#include "src/nav/navmesh_settings.h"
#include "src/sim/episode_spec.h"

namespace bn {

// One episode of a run.
struct RunEpisode {
  EpisodeSpec spec;        // episode_id = habitat's index-based id (Episode::HabitatEpisodeId)
  std::string scene_path;  // scene_id resolved against the scenes folder
  std::string error;       // non-empty when it cannot run (then it becomes an error row)
};

// The episodes of a run in file order, each validated (ValidateEpisode): with episodes_per_scene > 0 only
// the first that many of each scene (the paper's reduced splits), then the first `max_episodes` of those
// (-1 = all).
Result<std::vector<RunEpisode>> BuildRunEpisodes(const Dataset& dataset, const std::string& scenes_dir,
                                                 int64_t max_episodes, int64_t episodes_per_scene = 0);

class ScenePool {
 public:
  explicit ScenePool(const NavMeshSettings& settings) : settings_(settings) {}

  // The scene, loading it (and building or loading its navmesh) if needed; errors name the file.
  Result<const SceneResources*> Acquire(const std::string& scene_id, const std::string& path);
  bool Loaded(const std::string& scene_id) const { return scenes_.count(scene_id) > 0; }
  void Release(const std::string& scene_id) { scenes_.erase(scene_id); }
  size_t size() const { return scenes_.size(); }
  double load_seconds() const { return load_seconds_; }

 private:
  NavMeshSettings settings_;
  std::map<std::string, std::unique_ptr<SceneResources>> scenes_;
  double load_seconds_ = 0;
};

}  // namespace bn
