// Bring your own building with scene files nobody here made: habitat-sim's test scenes
// (/work/shared/data/third_party/habitat-sim, see its SOURCE.md), copied into a scratch "user" folder that
// the tests then check is left exactly as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "src/eval/config.h"
#include "src/gen/scene_episodes.h"
#include "src/nav/navmesh.h"
#include "src/scene/scene_loader.h"
#include "src/sim/episode_source.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

const std::string kScenes = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/scenes/";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Copies `files` of habitat-sim's scenes into a fresh scratch folder and returns it.
std::string UserFolder(const std::string& name, const std::vector<std::string>& files) {
  const std::string dir = testing::ScratchDir("real_scenes", name);
  for (const std::string& f : files) fs::copy_file(kScenes + f, dir + "/" + f, fs::copy_options::overwrite_existing);
  return dir;
}

// Every file of a folder with its bytes and time stamp.
std::map<std::string, std::pair<std::string, fs::file_time_type>> Snapshot(const std::string& dir) {
  std::map<std::string, std::pair<std::string, fs::file_time_type>> s;
  for (const auto& e : fs::directory_iterator(dir)) {
    s[e.path().filename().string()] = {ReadFile(e.path().string()), fs::last_write_time(e.path())};
  }
  return s;
}

TEST(RealScenes, AYUpGlbWithoutItsStageConfigIsFlaggedNamingTheUpFlag) {
  // stage_floor1.glb is y-up; Habitat (and batchnav) read a .glb without a stage config as z-up.
  const std::string alone = UserFolder("floor-alone", {"stage_floor1.glb"});
  SceneLoadReport report;
  ASSERT_TRUE(LoadScene(alone + "/stage_floor1.glb", {}, &report).ok());
  EXPECT_EQ(report.up_axis, "z");
  EXPECT_EQ(report.better_up, "y");
  bool named = false;
  for (const std::string& w : report.warnings) named = named || w.find("--up y (scene.up: y)") != std::string::npos;
  EXPECT_TRUE(named) << ::testing::PrintToString(report.warnings);

  // Read z-up it has no floor: gen-episodes' and eval's errors repeat the flag, not only the warning.
  SceneEpisodesConfig c;
  c.scene_path = alone + "/stage_floor1.glb";
  c.out_dir = testing::ScratchDir("real_scenes", "floor-alone-out");
  c.episodes.episodes = 2;
  const Status gen = GenerateSceneEpisodes(c, nullptr);
  ASSERT_FALSE(gen.ok());
  EXPECT_NE(gen.message().find("the up axis looks wrong: set --up y (scene.up: y)"), std::string::npos)
      << gen.message();
  ScenePool pool(NavMeshSettings{});
  auto acquired = pool.Acquire("stage_floor1.glb", c.scene_path);
  ASSERT_FALSE(acquired.ok());
  EXPECT_NE(acquired.status().message().find("the up axis looks wrong: set --up y (scene.up: y)"), std::string::npos)
      << acquired.status().message();

  // With its stage config: up and scale (2) come from the config, and nothing is flagged.
  const std::string with = UserFolder("floor-config", {"stage_floor1.glb", "stage_floor1.stage_config.json"});
  ASSERT_TRUE(LoadScene(with + "/stage_floor1.glb", {}, &report).ok());
  EXPECT_EQ(report.up_axis, "y");
  EXPECT_EQ(report.up_source, with + "/stage_floor1.stage_config.json");
  EXPECT_EQ(report.scale_source, with + "/stage_floor1.stage_config.json");
  EXPECT_FLOAT_EQ(report.file_scale.x, 2.f);
  EXPECT_TRUE(report.better_up.empty());

  // --up y on the lone file gives the config's orientation (at scale 1).
  SceneLoadOptions up_y;
  up_y.up_axis = UpAxis::kY;
  ASSERT_TRUE(LoadScene(alone + "/stage_floor1.glb", up_y, &report).ok());
  EXPECT_TRUE(report.better_up.empty());
  EXPECT_EQ(report.up_source, "override (--up / scene.up)");
}

TEST(RealScenes, NoSemanticsSuggestsTheFlagAndShowsTheNodes) {
  const std::string dir = UserFolder("room-nosem", {"simple_room.glb", "simple_room.stage_config.json"});
  SceneEpisodesConfig c;
  c.scene_path = dir + "/simple_room.glb";
  c.out_dir = testing::ScratchDir("real_scenes", "room-nosem-out");
  c.episodes.episodes = 4;
  c.episodes.seed = 1;
  const Status s = GenerateSceneEpisodes(c, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("pass --semantics FILE"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("nodes (e.g. 'Cube.006'"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(c.out_dir + "/episodes"));
}

TEST(RealScenes, ASemanticMapPatternThatMatchesNoNodeIsNamed) {
  const std::string dir = UserFolder("room-map", {"simple_room.glb", "simple_room.stage_config.json"});
  std::ofstream(dir + "/map.yaml") << "- pattern: '^Cube\\.002$'\n  category: table\n"
                                      "- pattern: '^Sofa'\n  category: sofa\n";
  SceneLoadOptions options;
  options.semantics_path = dir + "/map.yaml";
  SceneLoadReport report;
  auto mesh = LoadScene(dir + "/simple_room.glb", options, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(report.semantic_rules.size(), 2u);
  EXPECT_EQ(report.semantic_rules[0].nodes, 1);
  EXPECT_EQ(report.semantic_rules[0].objects, 1);
  EXPECT_EQ(report.semantic_rules[1].nodes, 0);
  bool named = false;
  for (const std::string& w : report.warnings)
    named = named || w.find("pattern '^Sofa' (sofa) matches no node") != std::string::npos;
  EXPECT_TRUE(named) << ::testing::PrintToString(report.warnings);
}

TEST(RealScenes, ItsOwnNavmeshIsUsedReadOnlyAndLeftByteIdenticalByGenEpisodesAndEval) {
  const std::string dir = UserFolder("room-own", {"simple_room.glb", "simple_room.stage_config.json"});
  // The user's own navmesh (habitat's format and default settings), and a semantics map in the same folder.
  auto mesh = LoadScene(dir + "/simple_room.glb");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  auto own = NavMesh::Build(*mesh, NavMeshSettings());
  ASSERT_TRUE(own.ok());
  ASSERT_TRUE((*own)->Save(dir + "/simple_room.navmesh").ok());
  std::ofstream(dir + "/table_map.yaml") << "- pattern: '^Cube\\.00[2-6]$'\n  category: table\n";
  const auto before = Snapshot(dir);

  SceneEpisodesConfig c;
  c.scene_path = dir + "/simple_room.glb";
  c.load.semantics_path = dir + "/table_map.yaml";
  c.out_dir = testing::ScratchDir("real_scenes", "room-own-out");
  c.cache_dir = testing::ScratchDir("real_scenes", "room-own-cache");
  c.episodes.episodes = 5;
  c.episodes.seed = 3;
  c.episodes.categories = {"table"};
  c.episodes.visibility_rays = 16;
  SceneEpisodesResult r;
  const Status s = GenerateSceneEpisodes(c, &r);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(r.episodes, 5);
  EXPECT_EQ(r.navmesh.source, NavMeshCacheInfo::Source::kDataset);
  EXPECT_EQ(r.navmesh.path, dir + "/simple_room.navmesh");
  EXPECT_EQ(r.load.up_source, dir + "/simple_room.stage_config.json");

  auto result = testing::RunOracleOnDataset(c.out_dir, testing::ScratchDir("real_scenes", "room-own-eval"), 2,
                                            {"dataset.cache_dir=" + c.cache_dir});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.episodes, 5);
  EXPECT_EQ(result->summary.errors, 0);
  EXPECT_EQ(result->summary.success_rate, 1.0);

  // Neither built a navmesh (the cache stays empty), and the user's folder is exactly as it was.
  EXPECT_FALSE(fs::exists(c.cache_dir + "/navmesh"));
  EXPECT_EQ(Snapshot(dir), before);
}

}  // namespace
}  // namespace bn
