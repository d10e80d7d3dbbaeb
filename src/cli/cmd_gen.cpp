// batchnav gen-houses --out DIR --scenes N --episodes-per-scene M --seed S [--split val]
// batchnav gen-episodes --scene FILE [--semantics FILE] --out DIR --episodes M --seed S [--up y|z] [--scale S]
//                       [--remove RE]... [--non-walkable RE]... [rule flags] [--strict]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "src/cli/command.h"
#include "src/core/repo_paths.h"
#include "src/gen/house_dataset.h"
#include "src/gen/scene_episodes.h"
#include "src/nav/navmesh_settings.h"

namespace bn::cli {
namespace {

namespace fs = std::filesystem;

struct NavArgs {
  std::string navmesh_settings;  // a YAML or habitat JSON file; empty = the ObjectNav agent's defaults
};

Result<NavMeshSettings> Settings(const NavArgs& args) {
  if (args.navmesh_settings.empty()) return NavMeshSettings{};
  return LoadNavMeshSettings(args.navmesh_settings);
}

struct HousesArgs : NavArgs {
  HouseDatasetConfig config;
  std::string house_config = "configs/house_rooms.yaml";
};

int RunHouses(HousesArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  auto settings = Settings(args);
  if (!settings.ok()) return FatalInput("gen-houses", settings.status().message());
  args.config.navmesh = *settings;
  args.config.house_config_path = FindRepoFile(args.house_config);
  Status status = GenerateHouseDataset(args.config, [](int done, int total, const std::string& line) {
    std::printf("[%d/%d] %s\n", done, total, line.c_str());
    std::fflush(stdout);
  });
  if (!status.ok()) return FatalInput("gen-houses", status.message());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %d houses x %d episodes to %s in %.1f s\n", args.config.scenes, args.config.episodes_per_scene,
              args.config.out_dir.c_str(), seconds);
  return 0;
}

RunFn SetupHouses(CLI::App& sub) {
  auto args = std::make_shared<HousesArgs>();
  sub.add_option("--out", args->config.out_dir, "dataset root to write")->required();
  sub.add_option("--scenes", args->config.scenes, "number of houses")->required();
  sub.add_option("--episodes-per-scene", args->config.episodes_per_scene, "episodes per house")->required();
  sub.add_option("--seed", args->config.seed, "generator seed")->required();
  sub.add_option("--split", args->config.split, "split name (default val)");
  sub.add_option("--house-config", args->house_config, "room/furniture table (default configs/house_rooms.yaml)");
  sub.add_option("--navmesh-settings", args->navmesh_settings, "navmesh settings file (YAML or habitat JSON)");
  sub.add_option("--detail-edge-m", args->config.detail_edge_m,
                 "split every face into cells of at most this many metres, curved parts to match (0 = off; 0.05 gives "
                 "HM3D-sized meshes of 0.5-1.5M triangles); the same houses and objects");
  return [args] { return RunHouses(*args); };
}

struct EpisodesArgs : NavArgs {
  SceneEpisodesConfig config;
  std::vector<std::string> categories;
  std::string up = "auto";
  bool strict = false;
};

// The eval command for the new dataset, with absolute paths so it works from any folder.
std::string EvalCommand(const SceneEpisodesConfig& c, const SceneEpisodesResult& result) {
  std::error_code ec;
  std::string cmd = "batchnav eval --config " + fs::absolute(FindRepoFile("configs/fpe.yaml"), ec).string() +
                    " --set dataset.path=" + fs::absolute(c.out_dir, ec).lexically_normal().string();
  if (c.split != "val") cmd += " --set dataset.split=" + c.split;
  if (!c.cache_dir.empty()) cmd += " --set dataset.cache_dir=" + fs::absolute(c.cache_dir, ec).string();
  // The navmesh settings eval has keys for; gen-episodes' others are not reproducible from a config.
  const NavMeshSettings d;
  const std::pair<const char*, std::pair<float, float>> keys[] = {
      {"navmesh.cell_size_m", {c.navmesh.cell_size_m, d.cell_size_m}},
      {"navmesh.cell_height_m", {c.navmesh.cell_height_m, d.cell_height_m}},
      {"navmesh.agent_radius_m", {c.navmesh.agent_radius_m, d.agent_radius_m}},
      {"navmesh.agent_height_m", {c.navmesh.agent_height_m, d.agent_height_m}},
      {"navmesh.agent_max_climb_m", {c.navmesh.agent_max_climb_m, d.agent_max_climb_m}},
      {"navmesh.agent_max_slope_deg", {c.navmesh.agent_max_slope_deg, d.agent_max_slope_deg}}};
  for (const auto& [key, values] : keys) {
    if (values.first != values.second) cmd += " --set " + std::string(key) + "=" + std::to_string(values.first);
  }
  // A symbolic link into the user's folder resolves outside the dataset (hard links and copies do not).
  if (result.symlinked) cmd += " --set dataset.allow_outside_paths=true";
  return cmd;
}

int RunEpisodes(EpisodesArgs& args) {
  auto settings = Settings(args);
  if (!settings.ok()) return FatalInput("gen-episodes", settings.status().message());
  args.config.navmesh = *settings;
  auto up = ParseUpAxis(args.up);
  if (!up.ok()) return FatalInput("gen-episodes", up.status().message());
  args.config.load.up_axis = *up;
  if (!args.categories.empty()) args.config.episodes.categories = args.categories;
  SceneEpisodesResult result;
  Status status = GenerateSceneEpisodes(args.config, &result);
  for (const std::string& line : result.category_lines) std::fprintf(stderr, "gen-episodes: %s\n", line.c_str());
  if (!status.ok()) return FatalInput("gen-episodes", status.message());
  std::printf("%s", result.report.c_str());
  std::printf("wrote %s\nevaluate with:\n  %s\n", result.split_file.c_str(), EvalCommand(args.config, result).c_str());
  bool short_category = result.stats.ShortOfRequest();
  for (const CategoryGenStats& c : result.stats.categories)
    short_category = short_category || (c.objects > 0 && c.goals == 0);
  if (args.strict && short_category) {
    return FatalInput("gen-episodes", "--strict: a category fell short of its share (see the lines above)");
  }
  return 0;
}

RunFn SetupEpisodes(CLI::App& sub) {
  auto args = std::make_shared<EpisodesArgs>();
  EpisodeGenConfig& e = args->config.episodes;
  sub.add_option("--scene", args->config.scene_path, "scene file (any format assimp reads)")->required();
  sub.add_option(
      "--semantics", args->config.load.semantics_path,
      "semantics file (HM3D .semantic.txt, MP3D .house, YAML node-name map); default: found beside the scene");
  sub.add_option("--out", args->config.out_dir, "dataset root to write (scenes/, episodes/<split>/)")->required();
  sub.add_option("--episodes", e.episodes, "number of episodes")->required();
  sub.add_option("--seed", e.seed, "generator seed")->required();
  sub.add_option("--split", args->config.split, "split name (default val)");
  sub.add_option("--categories", args->categories, "goal categories (default the 6 HM3D ones)")->delimiter(',');
  sub.add_option("--navmesh-settings", args->navmesh_settings, "navmesh settings file (YAML or habitat JSON)");
  sub.add_option("--up", args->up,
                 "up axis of the file: auto (Habitat's rule: a stage config, else z-up for .glb), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  sub.add_option("--scale", args->config.load.scale,
                 "metres per file unit, e.g. 0.01 for centimetres (default: the stage config's, else 1)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option(
      "--remove", args->config.load.remove,
      "regex over node names and categories to remove from rendering and navmesh (repeatable), e.g. '^Door'");
  sub.add_option("--non-walkable", args->config.load.non_walkable,
                 "regex over node names and categories kept but never walkable (repeatable): terrain, roofs, counters");
  sub.add_option("--cache-dir", args->config.cache_dir, "navmesh cache folder (default $XDG_CACHE_HOME/batchnav)");
  sub.add_flag("--copy-scene", args->config.copy_scene, "copy the scene's files into --out instead of linking them");
  sub.add_flag("--strict", args->strict, "exit non-zero when any category falls short of its share");
  sub.add_option("--min-geodesic", e.min_geodesic_m, "shortest start-to-goal path, m (Habitat GEN-v2 HM3D: 1)");
  sub.add_option("--max-geodesic", e.max_geodesic_m, "longest start-to-goal path, m (30)");
  sub.add_option("--easy-ratio", e.easy_ratio,
                 "geodesic/Euclidean ratio below which a draw is kept with probability 20 (r - 0.98)^2 (1.05)");
  sub.add_option("--island-min-area", e.island_min_area_m2,
                 "indoor walkable area an island needs for starts and view points, m2 (5; Habitat has no such rule)");
  sub.add_option("--island-min-radius", e.island_radius_min_m, "island radius a view point needs, m (Habitat: 1.5)");
  sub.add_option("--view-point-distance", e.view_point_max_distance_m,
                 "view points within this of the object, m (1.0)");
  return [args] { return RunEpisodes(*args); };
}

const bool kHouses =
    RegisterCommand({"gen-houses", "generate the synthetic house dataset (HM3D layout)", &SetupHouses});
const bool kEpisodes = RegisterCommand({"gen-episodes", "generate ObjectNav episodes for a scene", &SetupEpisodes});

}  // namespace
}  // namespace bn::cli
