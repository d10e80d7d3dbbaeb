// batchnav gen-houses --out DIR --scenes N --episodes-per-scene M --seed S [--split val]
// batchnav gen-episodes --scene FILE [--semantics FILE] --out DIR --episodes M --seed S
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

#include "src/cli/command.h"
#include "src/gen/house_dataset.h"
#include "src/core/repo_paths.h"
#include "src/data/episode.h"
#include "src/nav/navmesh_settings.h"

namespace bn::cli {
namespace {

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
};

int RunEpisodes(EpisodesArgs& args) {
  auto settings = Settings(args);
  if (!settings.ok()) return FatalInput("gen-episodes", settings.status().message());
  args.config.navmesh = *settings;
  if (!args.categories.empty()) args.config.episodes.categories = args.categories;
  std::string summary;
  Status status = GenerateSceneEpisodes(args.config, &summary);
  if (!status.ok()) return FatalInput("gen-episodes", status.message());
  // The episodes name the scene by the path given to --scene; eval reads scene paths outside the working folder
  // only when told to (dataset.allow_outside_paths).
  const bool outside = !PathInside(args.config.scene_path, "");
  std::printf("%s\nevaluate with: batchnav eval --config configs/fpe.yaml --set dataset.episodes=%s/%s.json.gz%s\n",
              summary.c_str(), args.config.out_dir.c_str(), args.config.split.c_str(),
              outside ? " --set dataset.allow_outside_paths=true" : "");
  return 0;
}

RunFn SetupEpisodes(CLI::App& sub) {
  auto args = std::make_shared<EpisodesArgs>();
  sub.add_option("--scene", args->config.scene_path, "scene file (any format assimp reads)")->required();
  sub.add_option("--semantics", args->config.semantics_path, "semantics file (HM3D .semantic.txt, MP3D .house, YAML map)");
  sub.add_option("--out", args->config.out_dir, "folder for <split>.json.gz and content/")->required();
  sub.add_option("--episodes", args->config.episodes.episodes, "number of episodes")->required();
  sub.add_option("--seed", args->config.episodes.seed, "generator seed")->required();
  sub.add_option("--split", args->config.split, "split name (default val)");
  sub.add_option("--categories", args->categories, "goal categories (default the 6 HM3D ones)")->delimiter(',');
  sub.add_option("--navmesh-settings", args->navmesh_settings, "navmesh settings file (YAML or habitat JSON)");
  return [args] { return RunEpisodes(*args); };
}

const bool kHouses = RegisterCommand({"gen-houses", "generate the synthetic house dataset (HM3D layout)", &SetupHouses});
const bool kEpisodes = RegisterCommand({"gen-episodes", "generate ObjectNav episodes for a scene", &SetupEpisodes});

}  // namespace
}  // namespace bn::cli
