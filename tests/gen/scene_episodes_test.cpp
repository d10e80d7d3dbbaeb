// Bring your own building: gen-episodes, eval and scene-info on small buildings exported the way users have
// them (tests/common/building_scenes.h): scene edits, up axis, storeys, recorded semantics, the navmesh cache
// never touching the scene's folder, and the per-category report.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "src/data/episode_io.h"
#include "src/gen/scene_episodes.h"
#include "src/nav/navmesh.h"
#include "src/scene/scene_loader.h"
#include "src/scene/scene_record.h"
#include "src/sim/episode_source.h"
#include "tests/common/building_scenes.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

std::string Dir(const std::string& name) { return testing::ScratchDir("scene_episodes", name); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// <dir>/house/house.glb (y-up or z-up file frame) and the node-name map elsewhere (<dir>/maps/house_map.yaml),
// so it is only used when passed explicitly.
struct HouseFiles {
  std::string scene, map;
};

HouseFiles WriteHouse(const testing::Building& b, const std::string& dir, bool y_up) {
  HouseFiles f;
  fs::create_directories(dir + "/house");
  fs::create_directories(dir + "/maps");
  f.scene = dir + "/house/house.glb";
  f.map = dir + "/maps/house_map.yaml";
  EXPECT_TRUE(b.WriteGlb(f.scene, y_up).ok());
  b.WriteSemanticsMap(f.map);
  return f;
}

SceneEpisodesConfig Config(const HouseFiles& f, const std::string& out, int episodes,
                           std::vector<std::string> categories) {
  SceneEpisodesConfig c;
  c.scene_path = f.scene;
  c.load.semantics_path = f.map;
  c.out_dir = out;
  c.episodes.episodes = episodes;
  c.episodes.seed = 5;
  c.episodes.categories = std::move(categories);
  c.episodes.visibility_rays = 16;
  return c;
}

Dataset Generate(const SceneEpisodesConfig& c, SceneEpisodesResult* result = nullptr) {
  SceneEpisodesResult local;
  SceneEpisodesResult& r = result ? *result : local;
  const Status s = GenerateSceneEpisodes(c, &r);
  EXPECT_TRUE(s.ok()) << s.ToString();
  auto d = LoadDataset(c.out_dir + "/episodes/" + c.split + "/" + c.split + ".json.gz");
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? std::move(*d) : Dataset{};
}

Vec3f Start(const Episode& e) { return ToVec3f(e.start_position); }

TEST(SceneEpisodes, DoorLeafSplitsTheHouseUntilItIsRemoved) {
  const HouseFiles f = WriteHouse(testing::TwoRoomHouse(), Dir("door"), true);
  SceneEpisodesConfig c = Config(f, Dir("door-out"), 16, {"chair"});
  c.load.up_axis = UpAxis::kY;
  const Dataset closed = Generate(c);
  ASSERT_EQ(closed.episodes.size(), 16u);
  for (const Episode& e : closed.episodes) EXPECT_GT(Start(e).x, 4.1f) << "start in room A behind the closed door";

  c.out_dir = Dir("door-open");
  c.load.remove = {"^Door"};
  c.episodes.episodes = 40;
  SceneEpisodesResult r;
  const Dataset open = Generate(c, &r);
  ASSERT_EQ(open.episodes.size(), 40u);
  int in_a = 0, in_b = 0;
  for (const Episode& e : open.episodes) (Start(e).x < 4.0f ? in_a : in_b)++;
  EXPECT_GT(in_a, 0);
  EXPECT_GT(in_b, 0);  // fewer: from room B the chair is mostly in plain view (the easy-episode filter)
  EXPECT_GT(r.load.removed_triangles, 0u);
  ASSERT_EQ(r.load.remove.size(), 1u);
  EXPECT_EQ(r.load.remove[0].nodes, 1);
}

TEST(SceneEpisodes, NoStartOrViewPointOnTerrainRoofOrCounter) {
  const HouseFiles f = WriteHouse(testing::TwoRoomHouse(), Dir("outside"), true);
  SceneEpisodesConfig c = Config(f, Dir("outside-out"), 24, {"chair", "plant"});
  c.load.up_axis = UpAxis::kY;
  c.load.remove = {"^Door"};
  SceneEpisodesResult r;
  const Dataset d = Generate(c, &r);
  ASSERT_EQ(d.episodes.size(), 24u);
  auto inside_on_floor = [](const Vec3f& p) {
    return p.x > 0 && p.x < 7.1f && p.z > 0 && p.z < 4 && p.y > -0.05f && p.y < 0.3f;
  };
  std::set<std::string> categories;
  for (const Episode& e : d.episodes) {
    EXPECT_TRUE(inside_on_floor(Start(e)))
        << e.object_category << " start " << Start(e).x << " " << Start(e).y << " " << Start(e).z;
    categories.insert(e.object_category);
  }
  EXPECT_EQ(categories, (std::set<std::string>{"chair", "plant"}));
  // Goals: the chair in room B and the plant on the counter, seen from the floor; the garden plant and the chair
  // on the roof have no view point (terrain and roof are outdoors), and nothing stands on the counter top.
  int goals = 0;
  for (const auto& [key, list] : d.goals_by_category) {
    for (const ObjectGoal& g : list) {
      ++goals;
      EXPECT_LT(g.position[1], 2.0) << g.object_name.value_or("");  // not the roof chair
      EXPECT_LT(g.position[0], 9.0) << g.object_name.value_or("");  // not the garden plant
      for (const ViewPoint& vp : g.view_points)
        EXPECT_TRUE(inside_on_floor(ToVec3f(vp.position))) << g.object_name.value_or("");
    }
  }
  EXPECT_EQ(goals, 2);
  // The counter top and the roof are walkable islands that the old radius rule (>= 1.5 m) let through.
  EXPECT_NE(r.stats.islands.find("no storey floor"), std::string::npos) << r.stats.islands;
  EXPECT_NE(r.report.find("plant: "), std::string::npos);
}

TEST(SceneEpisodes, NonWalkableTerrainRoofAndCounterLeaveOnlyTheFloors) {
  const HouseFiles f = WriteHouse(testing::TwoRoomHouse(), Dir("non-walkable"), true);
  SceneLoadOptions load;
  load.up_axis = UpAxis::kY;
  load.semantics_path = f.map;
  load.non_walkable = {"terrain", "^Roof$", "counter"};  // a category, a node name, a category
  SceneLoadReport report;
  auto mesh = LoadScene(f.scene, load, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_GT(report.non_walkable_triangles, 0u);
  EXPECT_NE(mesh->geometry_edits.find("non-walkable"), std::string::npos);
  auto nav = NavMesh::Build(*mesh, NavMeshSettings{});
  ASSERT_TRUE(nav.ok());
  const NavMeshTriangles tris = (*nav)->Triangles();
  ASSERT_FALSE(tris.triangle_island.empty());
  for (const Vec3f& v : tris.vertices) {
    EXPECT_TRUE(v.x > 0 && v.x < 8.1f && v.z > 0 && v.z < 4 && v.y < 0.5f) << v.x << " " << v.y << " " << v.z;
  }
}

TEST(SceneEpisodes, YUpGlbWithUpFlagGivesTheEpisodesOfZUpWithAStageConfig) {
  const testing::Building house = testing::TwoRoomHouse();
  const HouseFiles y = WriteHouse(house, Dir("yup"), true);
  const HouseFiles z = WriteHouse(house, Dir("zup"), false);
  std::ofstream(z.scene.substr(0, z.scene.size() - 4) + ".stage_config.json")
      << "{\"render_asset\": \"house.glb\", \"up\": [0, 0, 1], \"front\": [0, 1, 0]}\n";

  // Habitat's default reads the y-up file as z-up: the building lies on its side, and the loader says so.
  SceneLoadOptions plain;
  plain.semantics_path = y.map;
  SceneLoadReport report;
  ASSERT_TRUE(LoadScene(y.scene, plain, &report).ok());
  EXPECT_EQ(report.up_axis, "z");
  EXPECT_EQ(report.better_up, "y");
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_NE(report.warnings.back().find("--up y"), std::string::npos) << report.warnings.back();

  SceneEpisodesConfig cy = Config(y, Dir("yup-out"), 12, {"chair", "plant"});
  cy.load.up_axis = UpAxis::kY;
  cy.load.remove = {"^Door"};
  SceneEpisodesConfig cz = Config(z, Dir("zup-out"), 12, {"chair", "plant"});
  cz.load.remove = {"^Door"};
  SceneEpisodesResult rz;
  Generate(cy);
  Generate(cz, &rz);
  EXPECT_NE(rz.load.up_source.find("stage_config.json"), std::string::npos) << rz.load.up_source;
  for (const char* file : {"/episodes/val/val.json.gz", "/episodes/val/content/house.json.gz"}) {
    EXPECT_EQ(ReadFile(cy.out_dir + file), ReadFile(cz.out_dir + file)) << file;
  }
}

TEST(SceneEpisodes, RecordedSemanticsAndEditsAreUsedByEval) {
  const HouseFiles f = WriteHouse(testing::TwoRoomHouse(), Dir("record"), true);
  SceneEpisodesConfig c = Config(f, Dir("record-out"), 6, {"chair"});
  c.load.up_axis = UpAxis::kY;
  c.load.remove = {"^Door"};
  const Dataset d = Generate(c);
  ASSERT_EQ(d.episodes.size(), 6u);

  // The record and Habitat's forms beside the linked scene.
  auto records = ReadSceneRecords(c.out_dir + "/episodes/val/val.scenes.yaml");
  ASSERT_TRUE(records.ok()) << records.status().ToString();
  ASSERT_EQ(records->size(), 1u);
  EXPECT_EQ((*records)[0].scene_id, "house/house.glb");
  EXPECT_EQ((*records)[0].semantics, "yaml");
  EXPECT_EQ((*records)[0].options.up_axis, UpAxis::kY);
  EXPECT_EQ((*records)[0].options.remove, std::vector<std::string>{"^Door"});
  // A hard link (same file system): inside the dataset for eval's path confinement, the user's bytes shared.
  EXPECT_FALSE(fs::is_symlink(c.out_dir + "/scenes/house/house.glb"));
  EXPECT_TRUE(fs::equivalent(c.out_dir + "/scenes/house/house.glb", f.scene));
  EXPECT_TRUE(fs::exists(c.out_dir + "/scenes/house/house.semantics.yaml"));
  EXPECT_TRUE(fs::exists(c.out_dir + "/scenes/house/house.stage_config.json"));

  // eval's scene pool sees the objects of the explicit map and the removed door.
  SceneSetup setup;
  ASSERT_TRUE(ReadDatasetSceneRecord(c.out_dir + "/episodes/val/val.json.gz", &setup).ok());
  ScenePool pool(NavMeshSettings{}, setup);
  auto scene = pool.Acquire("house/house.glb", ResolveScenePath("house/house.glb", c.out_dir + "/scenes"));
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  int chairs = 0, doors = 0;
  for (const SceneObject& o : (*scene)->mesh->objects) {
    chairs += o.category == "chair";
    doors += o.category == "door";
  }
  EXPECT_EQ(chairs, 2);
  EXPECT_EQ(doors, 0);

  // And an evaluation run reaches every goal (starts in room A need the removed door).
  auto result = testing::RunOracleOnDataset(c.out_dir, Dir("record-eval"), 3);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.episodes, 6);
  EXPECT_EQ(result->summary.errors, 0);
  EXPECT_EQ(result->summary.success_rate, 1.0);
}

TEST(SceneEpisodes, NavmeshBesideTheSceneStaysUntouched) {
  const std::string dir = Dir("own-navmesh");
  const testing::Building house = testing::TwoRoomHouse();
  const HouseFiles f = WriteHouse(house, dir, true);
  // The dataset's own navmesh, with other settings than the run's: it must be left exactly as it is.
  SceneLoadOptions load;
  load.up_axis = UpAxis::kY;
  auto mesh = LoadScene(f.scene, load);
  ASSERT_TRUE(mesh.ok());
  NavMeshSettings other;
  other.agent_radius_m = 0.1f;
  auto own = NavMesh::Build(*mesh, other);
  ASSERT_TRUE(own.ok());
  const std::string own_path = dir + "/house/house.navmesh";
  ASSERT_TRUE((*own)->Save(own_path).ok());
  const std::string bytes = ReadFile(own_path);
  const auto mtime = fs::last_write_time(own_path);
  auto listing = [&] {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir + "/house")) names.insert(e.path().filename().string());
    return names;
  };
  const std::set<std::string> before = listing();

  SceneEpisodesConfig c = Config(f, Dir("own-navmesh-out"), 4, {"chair"});
  c.load.up_axis = UpAxis::kY;
  SceneEpisodesResult r;
  Generate(c, &r);
  EXPECT_NE(r.navmesh.source, NavMeshCacheInfo::Source::kDataset);  // built now, or by an earlier test: cached
  auto result = testing::RunOracleOnDataset(c.out_dir, Dir("own-navmesh-eval"), 2);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 0);

  EXPECT_EQ(ReadFile(own_path), bytes);
  EXPECT_EQ(fs::last_write_time(own_path), mtime);
  EXPECT_EQ(listing(), before);
}

TEST(SceneEpisodes, StoreysJoinedByAStairGetEpisodesOnBoth) {
  const HouseFiles f = WriteHouse(testing::TwoStoreyHouse(true), Dir("storeys"), true);
  SceneEpisodesConfig c = Config(f, Dir("storeys-out"), 12, {"chair"});
  c.load.up_axis = UpAxis::kY;
  SceneEpisodesResult r;
  const Dataset d = Generate(c, &r);
  ASSERT_EQ(d.episodes.size(), 12u);
  EXPECT_NE(r.stats.storeys.find("2 storeys"), std::string::npos) << r.stats.storeys;
  EXPECT_NE(r.stats.storeys.find("storeys 0-1 connected by the navmesh"), std::string::npos) << r.stats.storeys;
  int ground = 0, upper = 0;
  for (const Episode& e : d.episodes) (Start(e).y < 1.5f ? ground : upper)++;
  EXPECT_EQ(ground, 6);
  EXPECT_EQ(upper, 6);

  const HouseFiles g = WriteHouse(testing::TwoStoreyHouse(false), Dir("storeys-apart"), true);
  SceneEpisodesConfig ca = Config(g, Dir("storeys-apart-out"), 12, {"chair"});
  ca.load.up_axis = UpAxis::kY;
  Generate(ca, &r);
  EXPECT_NE(r.stats.storeys.find("storeys 0-1 not connected by the navmesh"), std::string::npos) << r.stats.storeys;
}

TEST(SceneEpisodes, ObjExportWithoutNodeNamesSaysWhatToDo) {
  const std::string dir = Dir("obj");
  const testing::Building house = testing::TwoRoomHouse();
  house.WriteObjWithoutNames(dir + "/house.obj");
  house.WriteSemanticsMap(dir + "/house_map.yaml");
  SceneEpisodesConfig c;
  c.scene_path = dir + "/house.obj";
  c.load.semantics_path = dir + "/house_map.yaml";
  c.out_dir = Dir("obj-out");
  c.episodes.episodes = 4;
  SceneEpisodesResult r;
  const Status s = GenerateSceneEpisodes(c, &r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no object of the goal categories"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("--semantics"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("The file has " + std::to_string(r.load.nodes) + " nodes"), std::string::npos)
      << s.message();
  bool warned = false;
  for (const std::string& w : r.load.warnings) warned = warned || w.find("labels no object") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_FALSE(fs::exists(c.out_dir + "/episodes"));
}

TEST(SceneEpisodes, ExistingFilesBatchnavDidNotWriteAreNotReplaced) {
  const HouseFiles f = WriteHouse(testing::TwoRoomHouse(), Dir("foreign"), true);
  SceneEpisodesConfig c = Config(f, Dir("foreign-out"), 4, {"chair"});
  c.load.up_axis = UpAxis::kY;
  fs::create_directories(c.out_dir + "/episodes/val");
  std::ofstream(c.out_dir + "/episodes/val/val.json.gz") << "someone else's";
  SceneEpisodesResult r;
  const Status s = GenerateSceneEpisodes(c, &r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("was not written by batchnav"), std::string::npos) << s.message();
  EXPECT_EQ(ReadFile(c.out_dir + "/episodes/val/val.json.gz"), "someone else's");
  // A second run into a folder batchnav wrote replaces its own files.
  c.out_dir = Dir("rerun-out");
  Generate(c);
  c.episodes.seed = 6;
  Generate(c);
}

TEST(SceneSetup, ARecordedSceneKeepsItsOptionsUnlessTheConfigSetsTheKey) {
  SceneSetup setup;
  setup.load.up_axis = UpAxis::kZ;
  setup.load.remove = {"lamp"};
  SceneLoadOptions recorded;
  recorded.up_axis = UpAxis::kY;
  recorded.remove = {"^Door"};
  recorded.non_walkable = {"terrain"};
  setup.recorded["house/house.glb"] = recorded;
  SceneLoadOptions o = SceneLoadOptionsFor(setup, "house/house.glb");
  EXPECT_EQ(o.up_axis, UpAxis::kY);
  EXPECT_EQ(o.remove, std::vector<std::string>{"^Door"});
  EXPECT_EQ(SceneLoadOptionsFor(setup, "other/other.glb").remove, std::vector<std::string>{"lamp"});
  setup.explicit_keys = {"scene.remove"};
  o = SceneLoadOptionsFor(setup, "house/house.glb");
  EXPECT_EQ(o.remove, std::vector<std::string>{"lamp"});
  EXPECT_EQ(o.up_axis, UpAxis::kY);
  EXPECT_EQ(o.non_walkable, std::vector<std::string>{"terrain"});
}

TEST(EpisodeRules, EasyEpisodeKeepProbabilityIsHabitats) {
  EXPECT_DOUBLE_EQ(EasyEpisodeKeepProbability(1.10, 1.05), 1.0);
  EXPECT_DOUBLE_EQ(EasyEpisodeKeepProbability(1.05, 1.05), 1.0);
  EXPECT_NEAR(EasyEpisodeKeepProbability(1.00, 1.05), 0.008, 1e-12);
  EXPECT_NEAR(EasyEpisodeKeepProbability(1.04, 1.05), 0.072, 1e-12);
  EXPECT_DOUBLE_EQ(EasyEpisodeKeepProbability(0.98, 1.05), 0.0);
  // Below 0.98 the probability grows again (the view point nearer than the object centre), up to always.
  EXPECT_NEAR(EasyEpisodeKeepProbability(0.90, 1.05), 0.128, 1e-12);
  EXPECT_DOUBLE_EQ(EasyEpisodeKeepProbability(0.70, 1.05), 1.0);
}

}  // namespace
}  // namespace bn
