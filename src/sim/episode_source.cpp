#include "src/sim/episode_source.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "src/core/log.h"
#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_cache.h"
#include "src/render/renderer.h"
#include "src/scene/scene_loader.h"
#include "src/scene/scene_record.h"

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

const KeyTable<SceneSetup>& SceneSetupKeys() {
  static const KeyTable<SceneSetup> keys =
      KeyTable<SceneSetup>("SceneSetup")
          .Choice("scene.up", Nested(&SceneSetup::load, &SceneLoadOptions::up_axis),
                  {{"auto", UpAxis::kAuto}, {"y", UpAxis::kY}, {"z", UpAxis::kZ}},
                  "up axis of the scene files: auto = Habitat's rule (a stage config beside the file, else z-up for "
                  ".glb/.gltf, as stored for other formats); a dataset made by gen-episodes records its own")
          .Number("scene.scale", Nested(&SceneSetup::load, &SceneLoadOptions::scale), ConfigRange::Closed(0, 1e6),
                  "metres per file unit (0.01 for centimetres); 0 = the stage config's, else 1")
          .TextList("scene.remove", Nested(&SceneSetup::load, &SceneLoadOptions::remove),
                    "regexes (case-insensitive) over node names and object categories: matched geometry is removed "
                    "from rendering, collision and the navmesh (closed door leaves, props)")
          .TextList("navmesh.non_walkable", Nested(&SceneSetup::load, &SceneLoadOptions::non_walkable),
                    "regexes (case-insensitive) over node names and object categories: matched geometry is rendered "
                    "and solid but never walkable (terrain, roofs, furniture tops); a dataset made by gen-episodes "
                    "records its own")
          .Also("dataset.cache_dir", &SceneSetup::cache_dir);
  return keys;
}

Status ReadDatasetSceneRecord(const std::string& split_file, SceneSetup* setup) {
  BN_ASSIGN_OR_RETURN(std::vector<SceneRecord> records, ReadSceneRecords(SceneRecordPathFor(split_file)));
  for (SceneRecord& r : records) setup->recorded[r.scene_id] = std::move(r.options);
  return Status::Ok();
}

SceneLoadOptions SceneLoadOptionsFor(const SceneSetup& setup, const std::string& scene_id) {
  auto it = setup.recorded.find(scene_id);
  if (it == setup.recorded.end()) return setup.load;
  SceneLoadOptions o = it->second;
  auto set = [&](const char* key) {
    return std::find(setup.explicit_keys.begin(), setup.explicit_keys.end(), key) != setup.explicit_keys.end();
  };
  if (set("scene.up")) o.up_axis = setup.load.up_axis;
  if (set("scene.scale")) o.scale = setup.load.scale;
  if (set("scene.remove")) o.remove = setup.load.remove;
  if (set("navmesh.non_walkable")) o.non_walkable = setup.load.non_walkable;
  o.load_textures = setup.load.load_textures;
  return o;
}

namespace {

std::string LoadOptionsKey(const SceneLoadOptions& o) {
  std::string key = std::to_string(static_cast<int>(o.up_axis)) + "," + std::to_string(static_cast<int>(o.semantics)) +
                    "," + std::to_string(o.load_textures) + "," + std::to_string(o.scale) + ",sem=" + o.semantics_path;
  for (const std::string& r : o.remove) key += ",rm=" + r;
  for (const std::string& n : o.non_walkable) key += ",nw=" + n;
  return key;
}

}  // namespace

std::string SceneSetupKey(const SceneSetup& setup) {
  std::string key = "cache=" + setup.cache_dir + ";load=" + LoadOptionsKey(setup.load) + ";set=";
  for (const std::string& k : setup.explicit_keys) key += k + ",";
  for (const auto& [scene_id, options] : setup.recorded) key += ";" + scene_id + "=" + LoadOptionsKey(options);
  return key;
}

namespace {

Result<std::unique_ptr<SceneResources>> LoadSceneResources(const std::string& scene_id, const std::string& path,
                                                           const NavMeshSettings& settings, const SceneSetup& setup) {
  SceneLoadReport report;
  BN_ASSIGN_OR_RETURN(SceneMesh mesh, LoadScene(path, SceneLoadOptionsFor(setup, scene_id), &report));
  auto resources = std::make_unique<SceneResources>();
  resources->scene_id = scene_id;
  resources->mesh = std::make_shared<const SceneMesh>(std::move(mesh));
  BN_ASSIGN_OR_RETURN(resources->render, RenderScene::Build(resources->mesh));
  NavMeshCacheOptions cache;
  cache.cache_dir = setup.cache_dir;
  auto nav = LoadOrBuildNavMesh(*resources->mesh, settings, cache);
  if (!nav.ok()) return WithUpAxisHint(nav.status(), report);
  resources->navmesh = std::move(*nav);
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
      std::filesystem::exists(path, ec) ? LoadSceneResources(scene_id, path, settings_, setup_)
                                        : Result<std::unique_ptr<SceneResources>>(NotFound(
                                              "scene file " + path + " not found (scene_id '" + scene_id + "' " +
                                              (scenes_dir_.empty() ? std::string("taken as is: no scenes folder is set")
                                                                   : "joined onto the scenes folder " + scenes_dir_) +
                                              "; set dataset.scenes_dir to the folder that holds the scenes)"));
  load_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!loaded.ok()) {
    const Status& why = loaded.status();
    // LoadScene's messages start with the path already.
    Status error(why.code(), why.code() == StatusCode::kNotFound
                                 ? why.message()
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
