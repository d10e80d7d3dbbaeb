#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "src/core/parallel.h"
#include "src/data/episode_io.h"
#include "src/gen/house_dataset.h"
#include "src/gen/scene_episodes.h"
#include "src/nav/navmesh.h"
#include "src/render/renderer.h"
#include "src/scene/scene_loader.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

std::string TmpDir(const std::string& name) { return testing::ScratchDir("gen", name); }

// 2 houses x 10 episodes, seed 7 (the evaluator tests' dataset).
const std::string& SmallDataset() {
  static const std::string path = testing::CachedHouseDataset(2, 10, 7);
  return path;
}

std::map<std::string, std::string> ReadTree(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    files[fs::relative(entry.path(), root).string()] =
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return files;
}

HouseDatasetConfig Config(const std::string& out, uint64_t seed) {
  HouseDatasetConfig config;
  config.out_dir = out;
  config.scenes = 2;
  config.episodes_per_scene = 6;
  config.seed = seed;
  config.house_config_path = std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml";
  return config;
}

TEST(HouseDataset, SameSeedSameBytesOtherSeedDiffers) {
  const std::string a = TmpDir("gen-a"), b = TmpDir("gen-b"), c = TmpDir("gen-c");
  ASSERT_TRUE(GenerateHouseDataset(Config(a, 11)).ok());
  {
    ThreadLimit one(1);  // the dataset must not depend on how houses are spread over threads
    ASSERT_TRUE(GenerateHouseDataset(Config(b, 11)).ok());
  }
  ASSERT_TRUE(GenerateHouseDataset(Config(c, 12)).ok());
  const auto ta = ReadTree(a), tb = ReadTree(b), tc = ReadTree(c);
  EXPECT_EQ(ta, tb);
  EXPECT_NE(ta.at("episodes/val/val.json.gz"), std::string());
  EXPECT_NE(ta, tc);
  // The HM3D layout of ARCHITECTURE §4, plus the synthetic-data README.
  EXPECT_TRUE(ta.count("README.md"));
  size_t glbs = 0, navmeshes = 0, semantic_txt = 0, contents = 0;
  for (const auto& [path, bytes] : ta) {
    glbs += path.size() > 13 && path.substr(path.size() - 4) == ".glb" && path.find(".semantic.") == std::string::npos;
    navmeshes += path.find(".navmesh") != std::string::npos;
    semantic_txt += path.find(".semantic.txt") != std::string::npos;
    contents += path.rfind("episodes/val/content/", 0) == 0;
  }
  EXPECT_EQ(glbs, 2u);
  EXPECT_EQ(navmeshes, 2u);
  EXPECT_EQ(semantic_txt, 2u);
  EXPECT_EQ(contents, 2u);
}

TEST(HouseDataset, EpisodesFollowTheGenerationRules) {
  const std::string root = SmallDataset();
  auto dataset = LoadDataset(root + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ASSERT_EQ(dataset->episodes.size(), 20u);
  EXPECT_TRUE(ValidateDataset(*dataset).ok());
  std::map<std::string, std::shared_ptr<NavMesh>> navmeshes;
  for (const Episode& e : dataset->episodes) {
    const std::string scene = ResolveScenePath(e.scene_id, root + "/scenes");
    auto& nav = navmeshes[scene];
    if (!nav) {
      auto loaded = NavMesh::Load(scene.substr(0, scene.size() - 4) + ".navmesh");
      ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
      nav = *loaded;
    }
    const auto view_points = EpisodeViewPointPositions(*dataset, e);
    ASSERT_FALSE(view_points.empty());
    const Vec3f start = ToVec3f(e.start_position);
    int closest = -1;
    const float d = nav->GeodesicDistance(start, view_points.data(), view_points.size(), &closest);
    EXPECT_GE(d, 1.0f - 1e-3f);
    EXPECT_LE(d, 30.0f);
    EXPECT_NEAR(d, *e.info->geodesic_distance_m, 1e-3);
    EXPECT_EQ(nav->IslandId(start), nav->IslandId(view_points[static_cast<size_t>(closest)]));
    EXPECT_GE(nav->IslandRadius(nav->IslandId(start)), 1.5f);
    // closest_goal_object_id is one of the goals.
    bool found = false;
    for (const auto& g : *EpisodeGoals(*dataset, e)) found = found || g.object_id == *e.info->closest_goal_object_id;
    EXPECT_TRUE(found);
  }
}

// The first N episodes of a scene (dataset.episodes_per_scene) must cover its categories: in file order the
// categories take turns (round r holds the r-th episode of every category that has one), ids count up.
TEST(HouseDataset, CategoriesTakeTurnsInFileOrder) {
  auto dataset = LoadDataset(SmallDataset() + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  std::map<std::string, std::vector<const Episode*>> by_scene;
  for (const Episode& e : dataset->episodes) by_scene[e.scene_id].push_back(&e);
  ASSERT_EQ(by_scene.size(), 2u);
  for (const auto& [scene, episodes] : by_scene) {
    std::map<std::string, int> seen;  // category -> episodes so far
    int previous_round = 0;
    for (size_t i = 0; i < episodes.size(); ++i) {
      EXPECT_EQ(episodes[i]->episode_id, std::to_string(i)) << scene;
      const int round = seen[episodes[i]->object_category]++;
      EXPECT_GE(round, previous_round) << scene << " episode " << i << " (" << episodes[i]->object_category << ")";
      previous_round = round;
    }
    ASSERT_GE(seen.size(), 2u) << scene;
    // So the first |categories| episodes are one of each.
    std::set<std::string> first;
    for (size_t i = 0; i < seen.size(); ++i) first.insert(episodes[i]->object_category);
    EXPECT_EQ(first.size(), seen.size()) << scene;
  }
}

TEST(HouseDataset, ViewPointsSeeTheirObject) {
  const std::string root = SmallDataset();
  auto dataset = LoadDataset(root + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok());
  const Episode& e = dataset->episodes[0];
  auto mesh = LoadScene(ResolveScenePath(e.scene_id, root + "/scenes"));
  ASSERT_TRUE(mesh.ok());
  auto shared = std::make_shared<const SceneMesh>(std::move(*mesh));
  auto render = RenderScene::Build(shared);
  ASSERT_TRUE(render.ok());
  for (const auto& goal : *EpisodeGoals(*dataset, e)) {
    const SceneObject* object = shared->FindObject(static_cast<int32_t>(goal.object_id));
    ASSERT_NE(object, nullptr);
    EXPECT_EQ(object->category, e.object_category);
    ASSERT_FALSE(goal.view_points.empty());
    for (const auto& vp : goal.view_points) {
      const Vec3f p = ToVec3f(vp.position);
      const float dx = std::max({object->bounds.min.x - p.x, 0.f, p.x - object->bounds.max.x});
      const float dz = std::max({object->bounds.min.z - p.z, 0.f, p.z - object->bounds.max.z});
      EXPECT_LE(std::sqrt(dx * dx + dz * dz), 1.0f + 1e-3f);
      EXPECT_GT(*vp.iou, 0.0);
    }
  }
}

TEST(HouseDataset, GenEpisodesForOneScene) {
  const std::string root = SmallDataset();
  std::string scene;
  for (const auto& entry : fs::directory_iterator(root + "/scenes")) {
    scene = entry.path().string() + "/" + entry.path().filename().string() + ".glb";
    break;
  }
  SceneEpisodesConfig config;
  config.scene_path = scene;
  config.out_dir = TmpDir("gen-episodes");
  config.episodes.episodes = 12;
  config.episodes.seed = 3;
  SceneEpisodesResult result;
  const Status status = GenerateSceneEpisodes(config, &result);
  ASSERT_TRUE(status.ok()) << status.ToString();
  auto dataset = LoadDataset(config.out_dir + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_EQ(dataset->episodes.size(), 12u);
  const std::string name = fs::path(scene).stem().string();
  EXPECT_EQ(dataset->episodes[0].scene_id, name + "/" + name + ".glb");
  // Balanced over the categories present: no category gets more than one episode above another.
  std::map<std::string, int> per_category;
  for (const auto& e : dataset->episodes) per_category[e.object_category]++;
  int lo = 1000, hi = 0;
  for (const auto& [category, n] : per_category) {
    lo = std::min(lo, n);
    hi = std::max(hi, n);
  }
  EXPECT_LE(hi - lo, 1);
}

TEST(HouseDataset, BadArgumentsAreErrors) {
  HouseDatasetConfig config = Config(TmpDir("bad-gen"), 1);
  config.scenes = 0;
  EXPECT_FALSE(GenerateHouseDataset(config).ok());
  config = Config(TmpDir("bad-gen2"), 1);
  config.house_config_path = "/nonexistent/house_rooms.yaml";
  Status s = GenerateHouseDataset(config);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/house_rooms.yaml"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace bn
