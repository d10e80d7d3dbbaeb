#include "src/gen/house_dataset.h"

#include <atomic>
#include <filesystem>
#include <mutex>

#include "src/core/parallel.h"
#include "src/data/episode_io.h"
#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"
#include "src/gen/house_writer.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_cache.h"
#include "src/render/renderer.h"
#include "src/scene/scene_loader.h"

namespace bn {

namespace fs = std::filesystem;

void SetHm3dCategoryMaps(Dataset* dataset) {
  const char* names[] = {"chair", "bed", "plant", "toilet", "tv_monitor", "sofa"};
  for (int64_t i = 0; i < 6; ++i) {
    dataset->category_to_task_category_id.entries.push_back({names[i], i});
    dataset->category_to_scene_annotation_category_id.entries.push_back({names[i], i});
  }
}

namespace {

struct HouseOutput {
  Status status;
  Dataset dataset;  // this house's goals and episodes
  std::string line;
};

HouseOutput MakeHouse(const HouseDatasetConfig& config, const HouseConfig& house_config, int index) {
  HouseOutput out;
  auto house = GenerateHouse(house_config, config.seed, index);
  if (!house.ok()) {
    out.status = house.status().With("house " + std::to_string(index));
    return out;
  }
  const std::string id = house->id;
  const fs::path scene_dir = fs::path(config.out_dir) / "scenes" / id;
  out.status = WriteHouseFiles(*house, scene_dir.string(), id);
  if (!out.status.ok()) return out;
  // Load the files back exactly as an evaluation will, so the navmesh and episodes match what is run.
  const std::string glb = (scene_dir / (id + ".glb")).string();
  auto mesh = LoadScene(glb);
  if (!mesh.ok()) {
    out.status = mesh.status();
    return out;
  }
  auto shared_mesh = std::make_shared<const SceneMesh>(std::move(*mesh));
  auto nav = NavMesh::Build(*shared_mesh, config.navmesh);
  if (!nav.ok()) {
    out.status = nav.status().With(glb);
    return out;
  }
  out.status = (*nav)->Save(NavMeshPathFor(glb));
  if (!out.status.ok()) return out;
  auto render = RenderScene::Build(shared_mesh);
  if (!render.ok()) {
    out.status = render.status();
    return out;
  }
  SetHm3dCategoryMaps(&out.dataset);
  EpisodeGenConfig episodes = config.episodes;
  episodes.episodes = config.episodes_per_scene;
  episodes.seed = config.seed;
  EpisodeGenStats stats;
  out.status = GenerateEpisodes(*shared_mesh, **render, **nav, LayoutSceneId(id), episodes, &out.dataset, &stats);
  if (out.status.ok() && static_cast<int>(out.dataset.episodes.size()) < episodes.episodes) {
    std::string why;
    for (const std::string& line : stats.CategoryLines(episodes)) why += "; " + line;
    out.status = InvalidArgument("scene " + id + ": only " + std::to_string(out.dataset.episodes.size()) + " of " +
                                 std::to_string(episodes.episodes) + " episodes satisfy the rules" + why);
  }
  out.line = id + ": " + std::to_string(house->rooms.size()) + " rooms, " +
             std::to_string(shared_mesh->NumTriangles()) + " triangles, " +
             std::to_string(static_cast<int>((*nav)->NavigableArea())) + " m2 navigable, " +
             std::to_string(stats.goals - stats.dropped_goals) + " goals, " + std::to_string(stats.view_points) +
             " view points, " + std::to_string(out.dataset.episodes.size()) + " episodes";
  return out;
}

}  // namespace

Status GenerateHouseDataset(const HouseDatasetConfig& config,
                            const std::function<void(int, int, const std::string&)>& progress) {
  if (config.scenes <= 0)
    return InvalidArgument("--scenes must be positive (got " + std::to_string(config.scenes) + ")");
  if (config.episodes_per_scene <= 0) {
    return InvalidArgument("--episodes-per-scene must be positive (got " + std::to_string(config.episodes_per_scene) +
                           ")");
  }
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(config.navmesh, "navmesh settings"));
  BN_ASSIGN_OR_RETURN(HouseConfig house_config, LoadHouseConfig(config.house_config_path));
  house_config.detail_edge_m = config.detail_edge_m;
  std::error_code ec;
  fs::create_directories(config.out_dir, ec);
  if (ec) return IoError("cannot create " + config.out_dir + ": " + ec.message());

  std::vector<HouseOutput> outputs(static_cast<size_t>(config.scenes));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  ParallelFor(outputs.size(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      outputs[i] = MakeHouse(config, house_config, static_cast<int>(i));
      const int n = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(n, config.scenes, outputs[i].status.ok() ? outputs[i].line : outputs[i].status.message());
      }
    }
  });

  Dataset dataset;
  SetHm3dCategoryMaps(&dataset);
  SyntheticDatasetInfo info;
  info.seed = config.seed;
  info.config_path = config.house_config_path;
  info.split = config.split;
  info.episodes_per_scene = config.episodes_per_scene;
  info.detail_edge_m = config.detail_edge_m;
  for (size_t i = 0; i < outputs.size(); ++i) {
    BN_RETURN_IF_ERROR(outputs[i].status);
    Dataset& d = outputs[i].dataset;
    for (auto& e : d.episodes) dataset.episodes.push_back(std::move(e));
    for (auto& [key, goals] : d.goals_by_category) dataset.goals_by_category[key] = std::move(goals);
    info.scene_ids.push_back(HouseSceneId(config.seed, static_cast<int>(i)));
  }
  BN_RETURN_IF_ERROR(AssignContentLayout(&dataset));
  const DatasetPaths paths = LayoutPaths(config.out_dir, config.split);
  BN_RETURN_IF_ERROR(SaveDataset(dataset, paths.split_file));
  return WriteSyntheticDatasetReadme(config.out_dir, info);
}

}  // namespace bn
