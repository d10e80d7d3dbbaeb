#pragma once
// The pieces an evaluation and a Python BatchEnv share: a dataset's episodes as simulator specs (RunEpisode,
// src/sim/slot_scheduler.h), and a pool of loaded scenes (mesh, Embree BVH, navmesh) that are loaded on first
// use and released when the SlotScheduler no longer needs them.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/data/episode.h"
#include "src/nav/navmesh_settings.h"
#include "src/sim/episode_spec.h"
#include "src/sim/slot_scheduler.h"

namespace bn {

// The first `max_episodes` episodes (-1 = all) in file order, each validated (ValidateEpisode).
Result<std::vector<RunEpisode>> BuildRunEpisodes(const Dataset& dataset, const std::string& scenes_dir,
                                                 int64_t max_episodes);

// The scenes of a run for the SlotScheduler.
class ScenePool final : public SceneSource {
 public:
  explicit ScenePool(const NavMeshSettings& settings) : settings_(settings) {}

  // The scene, loading it (and building or loading its navmesh) if needed; errors name the file.
  Result<const SceneResources*> Acquire(const std::string& scene_id, const std::string& path) override;
  bool Loaded(const std::string& scene_id) const override { return scenes_.count(scene_id) > 0; }
  void Release(const std::string& scene_id) override { scenes_.erase(scene_id); }
  size_t size() const { return scenes_.size(); }
  double load_seconds() const { return load_seconds_; }

 private:
  NavMeshSettings settings_;
  std::map<std::string, std::unique_ptr<SceneResources>> scenes_;
  double load_seconds_ = 0;
};

}  // namespace bn
