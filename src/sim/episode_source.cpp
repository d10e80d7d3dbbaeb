#include "src/sim/episode_source.h"

#include <chrono>
#include <filesystem>
#include <map>

#include "src/core/log.h"
#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_cache.h"
#include "src/render/renderer.h"
#include "src/scene/scene_loader.h"

namespace bn {

Result<std::vector<RunEpisode>> BuildRunEpisodes(const Dataset& dataset, const std::string& scenes_dir,
                                                 int64_t max_episodes, bool allow_outside_paths,
                                                 int64_t episodes_per_scene) {
  const std::vector<std::string> problems = ValidateEpisodes(dataset);
  std::vector<size_t> selected;  // dataset indices, file order
  std::map<std::string, int64_t> per_scene;
  for (size_t i = 0; i < dataset.episodes.size(); ++i) {
    if (max_episodes >= 0 && static_cast<int64_t>(selected.size()) >= max_episodes) break;
    if (episodes_per_scene > 0 && per_scene[dataset.episodes[i].scene_id]++ >= episodes_per_scene) continue;
    selected.push_back(i);
  }
  std::vector<RunEpisode> episodes(selected.size());
  for (size_t k = 0; k < selected.size(); ++k) {
    const size_t i = selected[k];
    const Episode& e = dataset.episodes[i];
    RunEpisode& r = episodes[k];
    r.spec.scene_id = e.scene_id;
    r.spec.episode_id = e.HabitatEpisodeId();
    r.spec.object_category = e.object_category;
    r.spec.key = HashString(e.scene_id + "/" + r.spec.episode_id);
    r.spec.start = AgentPose{ToVec3f(e.start_position), static_cast<float>(e.start_yaw_rad)};
    r.scene_path = ResolveScenePath(e.scene_id, scenes_dir);
    r.error = problems[i];
    if (r.error.empty()) {
      r.error = OutsidePathProblem(EpisodeLabel(dataset, i) + ": scene_id '" + e.scene_id + "'", r.scene_path,
                                   scenes_dir, allow_outside_paths);
    }
    if (!r.error.empty()) continue;
    if (const int64_t* id = dataset.category_to_task_category_id.Find(e.object_category)) {
      r.spec.object_goal = static_cast<int32_t>(*id);
    }
    r.spec.view_points = EpisodeViewPointPositions(dataset, e);
    if (const auto* goals = EpisodeGoals(dataset, e)) {
      for (const auto& g : *goals) r.spec.goal_object_ids.push_back(static_cast<int32_t>(g.object_id));
    }
  }
  return episodes;
}

namespace {

Result<std::unique_ptr<SceneResources>> LoadSceneResources(const std::string& scene_id, const std::string& path,
                                                           const NavMeshSettings& settings) {
  BN_ASSIGN_OR_RETURN(SceneMesh mesh, LoadScene(path));
  auto resources = std::make_unique<SceneResources>();
  resources->scene_id = scene_id;
  resources->mesh = std::make_shared<const SceneMesh>(std::move(mesh));
  BN_ASSIGN_OR_RETURN(resources->render, RenderScene::Build(resources->mesh));
  NavMeshCacheInfo info;
  BN_ASSIGN_OR_RETURN(std::shared_ptr<NavMesh> nav, LoadOrBuildNavMesh(*resources->mesh, settings, &info));
  resources->navmesh = std::move(nav);
  IndexSceneCategories(resources.get());
  return resources;
}

}  // namespace

Result<const SceneResources*> ScenePool::Acquire(const std::string& scene_id, const std::string& path) {
  auto it = scenes_.find(scene_id);
  if (it != scenes_.end()) return static_cast<const SceneResources*>(it->second.get());
  if (auto failed = failed_.find(scene_id); failed != failed_.end()) return failed->second;
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  Result<std::unique_ptr<SceneResources>> loaded =
      std::filesystem::exists(path, ec)
          ? LoadSceneResources(scene_id, path, settings_)
          : Result<std::unique_ptr<SceneResources>>(NotFound(
                "scene file " + path + " not found (scene_id '" + scene_id + "' " +
                (scenes_dir_.empty() ? std::string("taken as is: no scenes folder is set")
                                     : "joined onto the scenes folder " + scenes_dir_) +
                "; set dataset.scenes_dir to the folder that holds the scenes)"));
  load_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!loaded.ok()) {
    const Status& why = loaded.status();
    // LoadScene's messages start with the path already.
    Status error(why.code(), why.code() == StatusCode::kNotFound ? why.message()
                                                                 : "scene '" + scene_id + "' does not load: " + why.message());
    LogWarning(error.message() + "; its episodes become error rows");
    failed_.emplace(scene_id, error);
    return error;
  }
  const SceneResources* raw = loaded->get();
  scenes_[scene_id] = std::move(*loaded);
  return raw;
}

}  // namespace bn
