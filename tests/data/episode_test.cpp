#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/data/episode.h"
#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "tests/common/error_cases.h"
#include "tests/data/test_util.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

std::string RealDir(int version) {
  return std::string(BN_SHARED_DIR) + "/data/third_party/habitat-challenge/objectnav_hm3d_v" + std::to_string(version) +
         "_val_mini";
}
std::string RealSplit(int version) { return RealDir(version) + "/val_mini.json.gz"; }

nlohmann::json ParseGz(const std::string& path) {
  auto text = ReadMaybeGzipFile(path);
  EXPECT_TRUE(text.ok()) << text.status().ToString();
  return nlohmann::json::parse(*text);
}

// ---------------------------------------------------------------------------------------------------------
// The real habitat-challenge val_mini files.

class RealDataset : public ::testing::TestWithParam<int> {};

TEST_P(RealDataset, LoadsThirtyEpisodesInSortedSceneOrder) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ(ds->episodes.size(), 30u);
  ASSERT_EQ(ds->files.size(), 3u);
  EXPECT_EQ(ds->files[0].content_name, "");
  EXPECT_EQ(ds->files[0].num_episodes, 0u);
  EXPECT_FALSE(ds->files[0].has_goals_by_category);
  EXPECT_EQ(ds->files[1].content_name, "TEEsavR23oF");
  EXPECT_EQ(ds->files[2].content_name, "wcojb4TFT35");
  for (int f = 1; f <= 2; ++f) {
    EXPECT_EQ(ds->files[f].num_episodes, 15u);
    EXPECT_EQ(ds->files[f].first_episode, 15u * (f - 1));
  }
  for (size_t i = 0; i < 30; ++i) {
    const Episode& ep = ds->episodes[i];
    EXPECT_EQ(SceneName(ep.scene_id), i < 15 ? "TEEsavR23oF" : "wcojb4TFT35");
    EXPECT_EQ(ep.index_in_file, static_cast<int64_t>(i % 15));
    EXPECT_EQ(ep.HabitatEpisodeId(), std::to_string(i % 15));
    EXPECT_EQ(ep.file_index, i < 15 ? 1 : 2);
  }
}

TEST_P(RealDataset, CategoryMapsAreTheSixHm3dCategories) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  const std::vector<std::pair<std::string, int64_t>> expected = {{"chair", 0},  {"bed", 1},        {"plant", 2},
                                                                 {"toilet", 3}, {"tv_monitor", 4}, {"sofa", 5}};
  EXPECT_EQ(ds->category_to_task_category_id.entries, expected);
  EXPECT_EQ(ds->category_to_scene_annotation_category_id.entries, expected);
  EXPECT_FALSE(ds->mp3d_category_key);
  ASSERT_NE(ds->category_to_task_category_id.Find("tv_monitor"), nullptr);
  EXPECT_EQ(*ds->category_to_task_category_id.Find("tv_monitor"), 4);
  EXPECT_EQ(ds->category_to_task_category_id.Find("table"), nullptr);
  for (const auto& ep : ds->episodes) {
    EXPECT_NE(ds->category_to_task_category_id.Find(ep.object_category), nullptr) << ep.object_category;
  }
}

TEST_P(RealDataset, EveryEpisodeIsValidAndItsClosestGoalIsAmongItsGoals) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  EXPECT_TRUE(ValidateDataset(*ds).ok()) << ValidateDataset(*ds).ToString();
  for (size_t i = 0; i < ds->episodes.size(); ++i) {
    const Episode& ep = ds->episodes[i];
    const auto* goals = EpisodeGoals(*ds, ep);
    ASSERT_NE(goals, nullptr) << EpisodeLabel(*ds, i);
    ASSERT_TRUE(ep.info.has_value());
    ASSERT_TRUE(ep.info->closest_goal_object_id.has_value());
    ASSERT_TRUE(ep.info->geodesic_distance_m.has_value());
    ASSERT_TRUE(ep.info->euclidean_distance_m.has_value());
    bool found = false;
    size_t view_points = 0;
    for (const auto& g : *goals) {
      found |= g.object_id == *ep.info->closest_goal_object_id;
      EXPECT_EQ(g.object_category, ep.object_category);
      view_points += g.view_points.size();
    }
    EXPECT_TRUE(found) << EpisodeLabel(*ds, i);
    const auto vps = EpisodeViewPointPositions(*ds, ep);
    EXPECT_EQ(vps.size(), view_points);
    EXPECT_GT(vps.size(), 0u);
    // Rotations are unit and yaw-only.
    const Quatd& q = ep.start_rotation;
    EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-4);
    EXPECT_EQ(q[0], 0.0);
    EXPECT_EQ(q[2], 0.0);
  }
}

TEST_P(RealDataset, YawMatchesAnIndependentQuaternionRotation) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  for (const auto& ep : ds->episodes) {
    const Quatd& q = ep.start_rotation;
    const Eigen::Quaterniond eq(q[3], q[0], q[1], q[2]);  // Eigen takes (w, x, y, z)
    const Eigen::Vector3d f = eq.normalized() * Eigen::Vector3d(0, 0, -1);
    const Vec3f ours = ForwardOf(static_cast<float>(ep.start_yaw_rad));
    EXPECT_NEAR(ours.x, f.x(), 1e-5);
    EXPECT_NEAR(ours.z, f.z(), 1e-5);
    EXPECT_GT(ep.start_yaw_rad, -M_PI - 1e-12);
    EXPECT_LE(ep.start_yaw_rad, M_PI + 1e-12);
  }
}

TEST_P(RealDataset, FieldsMatchAnIndependentJsonParse) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  size_t e = 0;
  for (const char* scene : {"TEEsavR23oF", "wcojb4TFT35"}) {
    const nlohmann::json j = ParseGz(RealDir(GetParam()) + "/content/" + scene + ".json.gz");
    for (const auto& je : j["episodes"]) {
      const Episode& ep = ds->episodes[e++];
      EXPECT_EQ(ep.episode_id, je["episode_id"].get<std::string>());
      EXPECT_EQ(ep.scene_id, je["scene_id"].get<std::string>());
      EXPECT_EQ(ep.scene_dataset_config, je["scene_dataset_config"].get<std::string>());
      EXPECT_EQ(ep.object_category, je["object_category"].get<std::string>());
      for (int k = 0; k < 3; ++k) EXPECT_EQ(ep.start_position[k], je["start_position"][k].get<double>());
      for (int k = 0; k < 4; ++k) EXPECT_EQ(ep.start_rotation[k], je["start_rotation"][k].get<double>());
      EXPECT_EQ(*ep.info->geodesic_distance_m, je["info"]["geodesic_distance"].get<double>());
      EXPECT_EQ(*ep.info->euclidean_distance_m, je["info"]["euclidean_distance"].get<double>());
      EXPECT_EQ(*ep.info->closest_goal_object_id, je["info"]["closest_goal_object_id"].get<int64_t>());
      EXPECT_TRUE(ep.info->extra.empty());
      EXPECT_TRUE(ep.goals.empty());
      EXPECT_TRUE(ep.start_room.is_null());
      EXPECT_TRUE(ep.shortest_paths.is_null());
      EXPECT_TRUE(ep.extra.empty());
    }
    for (const auto& [key, jgoals] : j["goals_by_category"].items()) {
      auto it = ds->goals_by_category.find(key);
      ASSERT_NE(it, ds->goals_by_category.end()) << key;
      ASSERT_EQ(it->second.size(), jgoals.size());
      for (size_t g = 0; g < jgoals.size(); ++g) {
        const ObjectGoal& goal = it->second[g];
        const auto& jg = jgoals[g];
        EXPECT_EQ(goal.object_id, jg["object_id"].get<int64_t>());
        EXPECT_EQ(*goal.object_name, jg["object_name"].get<std::string>());
        EXPECT_EQ(goal.object_category, jg["object_category"].get<std::string>());
        EXPECT_FALSE(goal.radius.has_value());
        EXPECT_TRUE(goal.room_id.is_null());
        ASSERT_EQ(goal.view_points.size(), jg["view_points"].size());
        for (size_t v = 0; v < goal.view_points.size(); ++v) {
          const auto& jv = jg["view_points"][v];
          for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(goal.view_points[v].position[k], jv["agent_state"]["position"][k].get<double>());
          }
          for (int k = 0; k < 4; ++k) {
            EXPECT_EQ(goal.view_points[v].rotation[k], jv["agent_state"]["rotation"][k].get<double>());
          }
          EXPECT_EQ(*goal.view_points[v].iou, jv["iou"].get<double>());
        }
      }
    }
  }
  EXPECT_EQ(e, 30u);
}

TEST_P(RealDataset, RoundTripsAtTheJsonValueLevel) {
  auto ds = LoadDataset(RealSplit(GetParam()));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  const std::string out = testing::FreshDir("real_roundtrip_v" + std::to_string(GetParam()));
  ASSERT_TRUE(SaveDataset(*ds, out + "/val_mini.json.gz").ok());
  for (const std::string rel : {"val_mini.json.gz", "content/TEEsavR23oF.json.gz", "content/wcojb4TFT35.json.gz"}) {
    const nlohmann::json original = ParseGz(RealDir(GetParam()) + "/" + rel);
    const nlohmann::json written = ParseGz(out + "/" + rel);
    // nlohmann compares 0 (int, as in the files' start_rotation) and 0.0 (ours) as equal numbers.
    EXPECT_EQ(original, written) << rel;
    // Same key order as habitat's files, at the top level and inside episodes.
    auto text_a = ReadMaybeGzipFile(RealDir(GetParam()) + "/" + rel);
    auto text_b = ReadMaybeGzipFile(out + "/" + rel);
    const auto oa = nlohmann::ordered_json::parse(*text_a), ob = nlohmann::ordered_json::parse(*text_b);
    std::vector<std::string> ka, kb;
    for (const auto& [k, v] : oa.items()) ka.push_back(k);
    for (const auto& [k, v] : ob.items()) kb.push_back(k);
    EXPECT_EQ(ka, kb) << rel;
    if (!oa["episodes"].empty()) {
      ka.clear();
      kb.clear();
      for (const auto& [k, v] : oa["episodes"][0].items()) ka.push_back(k);
      for (const auto& [k, v] : ob["episodes"][0].items()) kb.push_back(k);
      EXPECT_EQ(ka, kb) << rel;
    }
  }
  // And once written by us, load -> save is byte-for-byte stable.
  auto again = LoadDataset(out + "/val_mini.json.gz");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  const std::string out2 = testing::FreshDir("real_roundtrip2_v" + std::to_string(GetParam()));
  ASSERT_TRUE(SaveDataset(*again, out2 + "/val_mini.json.gz").ok());
  for (const std::string rel : {"val_mini.json.gz", "content/TEEsavR23oF.json.gz", "content/wcojb4TFT35.json.gz"}) {
    auto a = ReadFileBytes(out + "/" + rel);
    auto b = ReadFileBytes(out2 + "/" + rel);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(*a == *b) << rel << " differs after a second round trip";
  }
}

TEST_P(RealDataset, ContentScenesSubset) {
  LoadOptions options;
  options.content_scenes = {"wcojb4TFT35"};
  auto ds = LoadDataset(RealSplit(GetParam()), options);
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ(ds->episodes.size(), 15u);
  for (const auto& ep : ds->episodes) EXPECT_EQ(SceneName(ep.scene_id), "wcojb4TFT35");
  options.content_scenes = {"NoSuchScene"};
  auto missing = LoadDataset(RealSplit(GetParam()), options);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("content/NoSuchScene.json.gz"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Hm3dValMini, RealDataset, ::testing::Values(1, 2),
                         [](const auto& info) { return "v" + std::to_string(info.param); });

TEST(RealDatasetFacts, V2TeesavHas31GoalsWith6330ViewPoints) {
  auto ds = LoadDataset(RealSplit(2));
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  size_t goals = 0, vps = 0;
  for (const auto& key : ds->files[1].goal_keys) {
    for (const auto& g : ds->goals_by_category.at(key)) {
      ++goals;
      vps += g.view_points.size();
    }
  }
  EXPECT_EQ(goals, 31u);
  EXPECT_EQ(vps, 6330u);
  const Episode& first = ds->episodes[0];
  EXPECT_EQ(first.episode_id, "7");
  EXPECT_EQ(first.scene_id, "hm3d_v0.2/minival/00800-TEEsavR23oF/TEEsavR23oF.basis.glb");
  EXPECT_EQ(GoalsKey(first), "TEEsavR23oF.basis.glb_bed");
  // w < 0 in the file: [0, 0.86832, 0, -0.49601] is a yaw of 2*atan2(0.86832, -0.49601) - 2*pi.
  EXPECT_NEAR(first.start_yaw_rad, 2 * std::atan2(0.86832, -0.49601) - 2 * M_PI, 1e-9);
}

// ---------------------------------------------------------------------------------------------------------
// Datasets built in memory (as gen-episodes will).

ObjectGoal MakeGoal(int64_t id, const std::string& category, double x) {
  ObjectGoal g;
  g.position = {x, 1.0, -2.0};
  g.object_id = id;
  g.object_name = category + "_" + std::to_string(id);
  g.object_category = category;
  for (int k = 0; k < 3; ++k) {
    ViewPoint vp;
    vp.position = {x + 0.1 * k, 0.0, -1.0};
    vp.rotation = QuaternionFromYaw(0.3 * k);
    vp.iou = 0.5 + 0.125 * k;
    g.view_points.push_back(vp);
  }
  return g;
}

Episode MakeEpisode(const std::string& id, const std::string& scene, const std::string& category, double yaw) {
  Episode ep;
  ep.episode_id = id;
  ep.scene_id = LayoutSceneId(scene);
  ep.start_position = {0.5, 0.0, 1.0 / 3};
  ep.start_rotation = QuaternionFromYaw(yaw);
  ep.start_yaw_rad = yaw;
  ep.object_category = category;
  EpisodeInfo info;
  info.geodesic_distance_m = 4.25;
  info.euclidean_distance_m = 3.5;
  info.closest_goal_object_id = 7;
  ep.info = info;
  return ep;
}

Dataset SmallDataset() {
  Dataset ds;
  ds.category_to_task_category_id.entries = {{"chair", 0}, {"bed", 1}};
  ds.category_to_scene_annotation_category_id.entries = {{"chair", 3}, {"bed", 11}};
  // Scene "b" first in memory: the derived layout sorts scenes.
  ds.episodes.push_back(MakeEpisode("0", "house_b", "bed", 1.0));
  ds.episodes.push_back(MakeEpisode("1", "house_a", "chair", -2.5));
  ds.episodes.push_back(MakeEpisode("2", "house_a", "bed", 3.0));
  ds.goals_by_category["house_a.glb_chair"] = {MakeGoal(7, "chair", 1.0), MakeGoal(8, "chair", 2.0)};
  ds.goals_by_category["house_a.glb_bed"] = {MakeGoal(7, "bed", -1.0)};
  ds.goals_by_category["house_b.glb_bed"] = {MakeGoal(7, "bed", 5.0)};
  return ds;
}

TEST(SavedDataset, WritesHabitatLayoutAndLoadsBack) {
  const std::string dir = testing::FreshDir("save_small");
  const DatasetPaths paths = LayoutPaths(dir, "val");
  ASSERT_TRUE(SaveDataset(SmallDataset(), paths.split_file).ok());
  EXPECT_TRUE(fs::exists(dir + "/episodes/val/val.json.gz"));
  EXPECT_TRUE(fs::exists(dir + "/episodes/val/content/house_a.json.gz"));
  EXPECT_TRUE(fs::exists(dir + "/episodes/val/content/house_b.json.gz"));
  auto ds = LoadDataset(paths.split_file);
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ(ds->episodes.size(), 3u);
  EXPECT_EQ(ds->episodes[0].episode_id, "1");  // house_a first
  EXPECT_EQ(ds->episodes[1].episode_id, "2");
  EXPECT_EQ(ds->episodes[2].episode_id, "0");
  EXPECT_EQ(ds->episodes[2].index_in_file, 0);
  EXPECT_EQ(ds->episodes[1].index_in_file, 1);
  EXPECT_EQ(ds->episodes[0].start_position[2], 1.0 / 3);  // exact double round trip
  EXPECT_NEAR(ds->episodes[0].start_yaw_rad, -2.5, 1e-12);
  EXPECT_EQ(ds->goals_by_category.size(), 3u);
  EXPECT_EQ(ds->files[1].goal_keys, (std::vector<std::string>{"house_a.glb_bed", "house_a.glb_chair"}));
  EXPECT_EQ(ds->files[2].goal_keys, (std::vector<std::string>{"house_b.glb_bed"}));
  EXPECT_EQ(*ds->goals_by_category.at("house_a.glb_chair")[1].view_points[2].iou, 0.75);
  EXPECT_TRUE(ValidateDataset(*ds).ok()) << ValidateDataset(*ds).ToString();
  // Split file: no episodes, the category maps only, like habitat's val split files.
  const auto split = ParseGz(paths.split_file);
  EXPECT_EQ(split["episodes"].size(), 0u);
  EXPECT_FALSE(split.contains("goals_by_category"));
  EXPECT_EQ(split["category_to_scene_annotation_category_id"]["bed"], 11);
}

TEST(SavedDataset, FilesWeWroteRoundTripByteForByte) {
  const std::string a = testing::FreshDir("bytes_a"), b = testing::FreshDir("bytes_b");
  ASSERT_TRUE(SaveDataset(SmallDataset(), a + "/val.json.gz").ok());
  auto ds = LoadDataset(a + "/val.json.gz");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_TRUE(SaveDataset(*ds, b + "/val.json.gz").ok());
  for (const std::string rel : {"val.json.gz", "content/house_a.json.gz", "content/house_b.json.gz"}) {
    auto x = ReadFileBytes(a + "/" + rel);
    auto y = ReadFileBytes(b + "/" + rel);
    ASSERT_TRUE(x.ok() && y.ok()) << rel;
    EXPECT_TRUE(*x == *y) << rel;
  }
}

TEST(SavedDataset, TextIsPythonJsonDumpsStyle) {
  Dataset ds = SmallDataset();
  ASSERT_TRUE(AssignContentLayout(&ds).ok());
  auto text = DatasetFileJson(ds, 0);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, R"({"episodes": [], "category_to_task_category_id": {"chair": 0, "bed": 1}, )"
                   R"("category_to_scene_annotation_category_id": {"chair": 3, "bed": 11}})");
  auto content = DatasetFileJson(ds, 2);  // house_b
  ASSERT_TRUE(content.ok());
  EXPECT_EQ(content->rfind(
                R"({"goals_by_category": {"house_b.glb_bed": [{"position": [5.0, 1.0, -2.0], "radius": null, )"
                R"("object_id": 7, "object_name": "bed_7", "object_name_id": null, "object_category": "bed", )"
                R"("room_id": null, "room_name": null, "view_points": [{"agent_state": {"position": [5.0, 0.0, -1.0], )"
                R"("rotation": [0.0, 0.0, 0.0, 1.0]}, "iou": 0.5}, )",
                0),
            0u)
      << content->substr(0, 400);
  EXPECT_NE(content->find(R"("episodes": [{"episode_id": "0", "scene_id": "house_b/house_b.glb", )"
                          R"("scene_dataset_config": "default", "additional_obj_config_paths": [], )"
                          R"("start_position": [0.5, 0.0, 0.3333333333333333], )"),
            std::string::npos);
  EXPECT_NE(
      content->find(R"("info": {"geodesic_distance": 4.25, "euclidean_distance": 3.5, "closest_goal_object_id": 7}, )"
                    R"("goals": [], "start_room": null, "shortest_paths": null, "object_category": "bed"}])"),
      std::string::npos);
}

TEST(SavedDataset, UnknownKeysSurviveARoundTrip) {
  const std::string dir = testing::FreshDir("extras");
  // A plain-JSON split file with inline episodes (no content folder), MP3D-style map name and extra keys.
  const std::string text = R"({"episodes": [{"episode_id": "a", "scene_id": "mp3d/x/x.glb",
      "start_position": [1, 2, 3], "start_rotation": [0, 0, 0, 1],
      "info": {"geodesic_distance": 2, "navigation_bounds": [[-1.5, 0], [2, 1e-7]], "best_viewpoint_position": [1, 2, 3]},
      "goals": [], "shortest_paths": [[{"position": null, "rotation": null, "action": 1}]],
      "object_category": "chair", "my_note": {"k": "\u00e9"}}],
    "goals_by_category": {"x.glb_chair": [{"position": [0, 0, 0], "object_id": 3, "object_category": "chair",
      "view_points": [{"agent_state": {"position": [0, 0, 1], "rotation": [0, 0, 0, 1], "sensor": 5}, "iou": null, "note": true}],
      "extra_goal_key": "x"}]},
    "category_to_task_category_id": {"chair": 0}, "category_to_mp3d_category_id": {"chair": 3},
    "producer": "test"})";
  ASSERT_TRUE(WriteFileBytes(dir + "/in.json", text).ok());
  auto ds = LoadDataset(dir + "/in.json");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ(ds->episodes.size(), 1u);
  const Episode& ep = ds->episodes[0];
  EXPECT_TRUE(ds->mp3d_category_key);
  ASSERT_EQ(ep.info->extra.size(), 2u);
  EXPECT_EQ(ep.info->extra[0].first, "navigation_bounds");
  EXPECT_EQ(ep.info->extra[0].second.text, "[[-1.5, 0], [2, 1e-07]]");
  EXPECT_EQ(ep.shortest_paths.text, R"([[{"position": null, "rotation": null, "action": 1}]])");
  ASSERT_EQ(ep.extra.size(), 1u);
  EXPECT_EQ(ep.extra[0].second.text, R"({"k": "\u00e9"})");
  EXPECT_EQ(ep.scene_dataset_config, "default");  // habitat's default for a missing key
  const auto& vp = ds->goals_by_category.at("x.glb_chair")[0].view_points[0];
  EXPECT_FALSE(vp.iou.has_value());
  ASSERT_EQ(vp.agent_state_extra.size(), 1u);
  EXPECT_EQ(ds->files[0].extra.size(), 1u);
  EXPECT_TRUE(ValidateDataset(*ds).ok()) << ValidateDataset(*ds).ToString();

  ASSERT_TRUE(SaveDataset(*ds, dir + "/out.json").ok());
  auto original = nlohmann::json::parse(text);
  auto written = ParseGz(dir + "/out.json");
  // Keys we add with habitat's defaults are the only difference.
  for (auto* j : {&written}) {
    auto& e = (*j)["episodes"][0];
    EXPECT_EQ(e["scene_dataset_config"], "default");
    e.erase("scene_dataset_config");
    e.erase("additional_obj_config_paths");
    e.erase("start_room");
    auto& g = (*j)["goals_by_category"]["x.glb_chair"][0];
    for (const char* k : {"radius", "object_name", "object_name_id", "room_id", "room_name"}) g.erase(k);
  }
  EXPECT_EQ(original, written) << written.dump();
}

TEST(SavedDataset, InlineGoalsAreDedupedLikeHabitatAndStayInline) {
  const std::string dir = testing::FreshDir("inline_goals");
  const std::string text = R"({"episodes": [
      {"episode_id": "0", "scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1],
       "goals": [{"position": [1, 0, 0], "object_id": 1, "object_category": "bed",
                  "view_points": [{"agent_state": {"position": [1, 0, 1], "rotation": [0, 0, 0, 1]}, "iou": 1}]}],
       "object_category": "bed"},
      {"episode_id": "1", "scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1],
       "goals": [{"position": [2, 0, 0], "object_id": 2, "object_category": "bed",
                  "view_points": [{"agent_state": {"position": [2, 0, 1], "rotation": [0, 0, 0, 1]}, "iou": 1}]}],
       "object_category": "bed"}],
    "category_to_task_category_id": {"bed": 0}, "category_to_scene_annotation_category_id": {"bed": 0}})";
  ASSERT_TRUE(WriteFileBytes(dir + "/val.json", text).ok());
  auto ds = LoadDataset(dir + "/val.json");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  // habitat's dedup_goals keeps the first episode's goals for the key, for both episodes.
  for (const auto& ep : ds->episodes) {
    const auto* goals = EpisodeGoals(*ds, ep);
    ASSERT_NE(goals, nullptr);
    ASSERT_EQ(goals->size(), 1u);
    EXPECT_EQ((*goals)[0].object_id, 1);
  }
  EXPECT_FALSE(ds->files[0].has_goals_by_category);
  ASSERT_TRUE(SaveDataset(*ds, dir + "/again.json").ok());
  const auto written = ParseGz(dir + "/again.json");
  EXPECT_FALSE(written.contains("goals_by_category"));
  EXPECT_EQ(written["episodes"][1]["goals"][0]["object_id"], 2);
}

TEST(SavedDataset, ContentScenesPathOverrideIsFollowed) {
  const std::string dir = testing::FreshDir("content_path");
  Dataset ds = SmallDataset();
  ds.content_scenes_path = "{data_path}/per_scene/{scene}.json.gz";
  ASSERT_TRUE(SaveDataset(ds, dir + "/val.json.gz").ok());
  EXPECT_TRUE(fs::exists(dir + "/per_scene/house_a.json.gz"));
  EXPECT_FALSE(fs::exists(dir + "/content"));
  auto back = LoadDataset(dir + "/val.json.gz");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->episodes.size(), 3u);
  EXPECT_EQ(back->content_scenes_path, ds.content_scenes_path);
}

TEST(SavedDataset, RefusesAFolderWithAForeignContentFile) {
  const std::string dir = testing::FreshDir("stale");
  ASSERT_TRUE(WriteFileBytes(dir + "/content/old_scene.json.gz", "x").ok());
  const Status s = SaveDataset(SmallDataset(), dir + "/val.json.gz");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("old_scene.json.gz"), std::string::npos) << s.message();
}

TEST(SavedDataset, GoalsKeyWithoutASceneIsAnError) {
  Dataset ds = SmallDataset();
  ds.goals_by_category["house_z.glb_bed"] = {MakeGoal(1, "bed", 0)};
  const Status s = SaveDataset(ds, testing::FreshDir("orphan_key") + "/val.json.gz");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("house_z.glb_bed"), std::string::npos) << s.message();
}

TEST(SavedDataset, NonFiniteNumberIsAnErrorNamingTheField) {
  Dataset ds = SmallDataset();
  ds.episodes[1].start_position[1] = std::numeric_limits<double>::quiet_NaN();
  const Status s = SaveDataset(ds, testing::FreshDir("nan") + "/val.json.gz");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("start_position"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("house_a"), std::string::npos) << s.message();
}

// ---------------------------------------------------------------------------------------------------------
// Bad input: one test per case.

// Writes a split file plus one content file whose text is `content` (gzip'd).
std::string WriteWithContent(const std::string& name, const std::string& content) {
  const std::string dir = testing::FreshDir(name);
  EXPECT_TRUE(WriteMaybeGzipFile(dir + "/val.json.gz",
                                 R"({"episodes": [], "category_to_task_category_id": {"bed": 0}, )"
                                 R"("category_to_scene_annotation_category_id": {"bed": 1}})")
                  .ok());
  EXPECT_TRUE(WriteMaybeGzipFile(dir + "/content/s.json.gz", content).ok());
  return dir;
}

const char kGoodEpisode[] =
    R"({"episode_id": "e0", "scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "object_category": "bed"})";
const char kGoals[] =
    R"("goals_by_category": {"s.glb_bed": [{"position": [1, 0, 0], "object_id": 1, "object_category": "bed",
       "view_points": [{"agent_state": {"position": [1, 0, 1], "rotation": [0, 0, 0, 1]}, "iou": 1}]}]})";

TEST(BadInput, MissingSplitFileIsNotFoundNamingThePath) {
  const std::string path = testing::FreshDir("missing") + "/val.json.gz";
  auto ds = LoadDataset(path);
  ASSERT_FALSE(ds.ok());
  EXPECT_EQ(ds.status().code(), StatusCode::kNotFound);
  EXPECT_NE(ds.status().message().find(path), std::string::npos) << ds.status().message();
}

TEST(BadInput, TruncatedGzipContentFile) {
  // The folder's name must not hold the word the message is checked for.
  const std::string dir = WriteWithContent("short_gzip", std::string("{\"episodes\": [") + kGoodEpisode + "]}");
  auto bytes = ReadFileBytes(dir + "/content/s.json.gz");
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(WriteFileBytes(dir + "/content/s.json.gz", bytes->substr(0, bytes->size() - 10)).ok());
  auto ds = LoadDataset(dir + "/val.json.gz");
  ASSERT_FALSE(ds.ok());
  EXPECT_EQ(ds.status().code(), StatusCode::kParseError);
  EXPECT_NE(ds.status().message().find("content/s.json.gz"), std::string::npos) << ds.status().message();
  EXPECT_NE(ds.status().message().find("truncated"), std::string::npos) << ds.status().message();
}

TEST(BadInput, NonGzipGarbageSplitFile) {
  const std::string dir = testing::FreshDir("garbage");
  ASSERT_TRUE(WriteFileBytes(dir + "/val.json.gz", std::string("\x89PNG\r\n\x1a\n\x00\x01", 10)).ok());
  auto ds = LoadDataset(dir + "/val.json.gz");
  ASSERT_FALSE(ds.ok());
  EXPECT_EQ(ds.status().code(), StatusCode::kParseError);
  EXPECT_NE(ds.status().message().find(dir + "/val.json.gz"), std::string::npos);
  EXPECT_NE(ds.status().message().find("not gzip"), std::string::npos) << ds.status().message();
}

// Content files that must not load, by what the error names (and its code, where a case checks one).
const testing::ErrorCase kBadContents[] = {
    {"JsonThatDoesNotParse",
     "{\"episodes\": [ {\"episode_id\": ",
     {"content/s.json.gz", "JSON does not parse"},
     StatusCode::kParseError},
    {"TopLevelNotAnObject", "[1, 2]", {"top level must be a JSON object"}},
    {"MissingEpisodesKey", "{\"goals_by_category\": {}}", {"field 'episodes' is missing"}},
    {"MissingRequiredEpisodeFieldNamesFileIndexAndField",
     std::string("{\"episodes\": [") + kGoodEpisode +
         R"(, {"episode_id": "e1", "scene_id": "s/s.glb", "start_rotation": [0, 0, 0, 1], "object_category": "bed"}]})",
     {"content/s.json.gz", "episodes[1]", "\"e1\"", "'start_position' is missing"},
     StatusCode::kParseError},
    {"MissingEpisodeIdNamesTheIndex",
     R"({"episodes": [{"scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "object_category": "bed"}]})",
     {"episodes[0]: field 'episode_id' is missing"}},
    {"WrongTypeStartRotation",
     R"({"episodes": [{"episode_id": "e0", "scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 1], "object_category": "bed"}]})",
     {"'start_rotation' must be an array of 4 numbers"}},
    {"GoalMissingObjectIdNamesTheGoal",
     std::string(
         R"({"goals_by_category": {"s.glb_bed": [{"position": [1, 0, 0], "object_category": "bed", "view_points": []}]}, "episodes": [)") +
         kGoodEpisode + "]}",
     {"goals_by_category['s.glb_bed'][0]: field 'object_id' is missing"}},
    {"ViewPointWithoutAgentStateNamesTheViewPoint",
     std::string(
         R"({"goals_by_category": {"s.glb_bed": [{"position": [1, 0, 0], "object_id": 2, "object_category": "bed", "view_points": [{"iou": 1}]}]}, "episodes": [)") +
         kGoodEpisode + "]}",
     {"view_points[0]: field 'agent_state' is missing"}},
};

class BadInputContent : public ::testing::TestWithParam<testing::ErrorCase> {};

TEST_P(BadInputContent, IsRejected) {
  const testing::ErrorCase& c = GetParam();
  testing::ExpectErrorHas(LoadDataset(WriteWithContent(c.name, c.input) + "/val.json.gz"), c.code, c.message_has);
}

INSTANTIATE_TEST_SUITE_P(BadInput, BadInputContent, ::testing::ValuesIn(kBadContents),
                         testing::CaseName<testing::ErrorCase>);

TEST(BadInput, CategoryMapsThatDifferBetweenFiles) {
  const std::string dir = WriteWithContent(
      "maps_differ",
      std::string("{") + kGoals + ", \"episodes\": [" + kGoodEpisode +
          R"(], "category_to_task_category_id": {"bed": 5}, "category_to_scene_annotation_category_id": {"bed": 1}})");
  auto ds = LoadDataset(dir + "/val.json.gz");
  ASSERT_FALSE(ds.ok());
  EXPECT_NE(ds.status().message().find("content/s.json.gz"), std::string::npos);
  EXPECT_NE(ds.status().message().find("differ from those in " + dir + "/val.json.gz"), std::string::npos)
      << ds.status().message();
}

TEST(BadInput, CategoryMapsWithDifferentNames) {
  const std::string dir = testing::FreshDir("maps_names");
  ASSERT_TRUE(WriteFileBytes(dir + "/val.json", R"({"episodes": [], "category_to_task_category_id": {"bed": 0},
      "category_to_scene_annotation_category_id": {"chair": 0}})")
                  .ok());
  auto ds = LoadDataset(dir + "/val.json");
  ASSERT_FALSE(ds.ok());
  EXPECT_NE(ds.status().message().find("same category names"), std::string::npos) << ds.status().message();
}

TEST(BadInput, GoalsKeyInTwoFiles) {
  const std::string dir =
      WriteWithContent("dup_key", std::string("{") + kGoals + ", \"episodes\": [" + kGoodEpisode + "]}");
  ASSERT_TRUE(WriteMaybeGzipFile(dir + "/content/t.json.gz", std::string("{") + kGoals + ", \"episodes\": []}").ok());
  auto ds = LoadDataset(dir + "/val.json.gz");
  ASSERT_FALSE(ds.ok());
  EXPECT_NE(ds.status().message().find("key 's.glb_bed' is also in " + dir + "/content/s.json.gz"), std::string::npos)
      << ds.status().message();
}

// Per-episode problems load fine and are reported per episode.

TEST(EpisodeValidation, CategoryWithoutGoalsNamesTheEpisode) {
  const std::string dir = WriteWithContent(
      "no_goals",
      std::string("{") + kGoals + ", \"episodes\": [" + kGoodEpisode +
          R"(, {"episode_id": "e1", "scene_id": "other/other.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "object_category": "bed"}]})");
  auto ds = LoadDataset(dir + "/val.json.gz");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  const auto errors = ValidateEpisodes(*ds);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "");
  EXPECT_NE(errors[1].find("content/s.json.gz: episodes[1] (episode_id \"e1\")"), std::string::npos) << errors[1];
  EXPECT_NE(errors[1].find("no goals for key 'other.glb_bed'"), std::string::npos) << errors[1];
  EXPECT_EQ(EpisodeGoals(*ds, ds->episodes[1]), nullptr);
  EXPECT_TRUE(EpisodeViewPointPositions(*ds, ds->episodes[1]).empty());
  const Status s = ValidateDataset(*ds);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), errors[1]);
}

// One defect per case in SmallDataset()'s first episode, and what ValidateEpisode must say of it.
const testing::SpoiledCase<Dataset> kBadEpisodes[] = {
    {"CategoryMissingFromTheTaskMap",
     [](Dataset& ds) {
       ds.episodes[0].object_category = "sofa";
       ds.goals_by_category["house_b.glb_sofa"] = {MakeGoal(1, "sofa", 0)};
     },
     "'sofa' is not in category_to_task_category_id"},
    {"GoalsWithoutViewPoints", [](Dataset& ds) { ds.goals_by_category["house_b.glb_bed"][0].view_points.clear(); },
     "no view points"},
    {"NonUnitRotation",
     [](Dataset& ds) {
       ds.episodes[0].start_rotation = {0, 0.5, 0, 0.5};
     },
     "not a unit quaternion"},
    {"TiltedRotation",
     [](Dataset& ds) {
       const double h = std::sqrt(0.5);
       ds.episodes[0].start_rotation = {h, 0, 0, h};  // 90 degrees about x
     },
     "not a pure rotation about +y"},
};

class EpisodeValidationBad : public ::testing::TestWithParam<testing::SpoiledCase<Dataset>> {};

TEST_P(EpisodeValidationBad, IsNamed) {
  Dataset ds = SmallDataset();
  GetParam().spoil(ds);
  const std::string why = ValidateEpisode(ds, 0);
  EXPECT_NE(why.find(GetParam().what), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(EpisodeValidation, EpisodeValidationBad, ::testing::ValuesIn(kBadEpisodes),
                         testing::CaseName<testing::SpoiledCase<Dataset>>);

// ---------------------------------------------------------------------------------------------------------
// Scene paths and rotations.

TEST(ScenePaths, HabitatRuleStripsTheDefaultPrefix) {
  EXPECT_EQ(ResolveScenePath("data/scene_datasets/hm3d/val/a/a.basis.glb", "/d/scenes"),
            "/d/scenes/hm3d/val/a/a.basis.glb");
  EXPECT_EQ(ResolveScenePath("hm3d/val/a/a.basis.glb", "/d/scenes/"), "/d/scenes/hm3d/val/a/a.basis.glb");
  EXPECT_EQ(ResolveScenePath("other/data/scene_datasets/x.glb", "s"), "s/other/data/scene_datasets/x.glb");
  EXPECT_EQ(ResolveScenePath("/abs/x.glb", "/d/scenes"), "/abs/x.glb");
  EXPECT_EQ(ResolveScenePath("data/scene_datasets/x.glb", ""), "x.glb");
}

TEST(ScenePaths, OwnLayout) {
  const DatasetPaths p = LayoutPaths("data/proc-val/", "val");
  EXPECT_EQ(p.split_file, "data/proc-val/episodes/val/val.json.gz");
  EXPECT_EQ(p.scenes_dir, "data/proc-val/scenes");
  EXPECT_EQ(LayoutSceneId("house_003"), "house_003/house_003.glb");
  EXPECT_EQ(ResolveScenePath(LayoutSceneId("house_003"), p.scenes_dir), "data/proc-val/scenes/house_003/house_003.glb");
  EXPECT_EQ(SceneName(LayoutSceneId("house_003")), "house_003");
  EXPECT_EQ(SceneName("hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb"), "TEEsavR23oF");
}

TEST(Rotations, YawRoundTripsAndNormalises) {
  for (double yaw : {0.0, 0.5, -0.5, 3.0, -3.0, M_PI}) {
    EXPECT_NEAR(YawFromQuaternion(QuaternionFromYaw(yaw)), yaw, 1e-12) << yaw;
  }
  EXPECT_NEAR(YawFromQuaternion(QuaternionFromYaw(4.0)), 4.0 - 2 * M_PI, 1e-12);
  // -q is the same rotation.
  Quatd q = QuaternionFromYaw(1.25);
  for (double& c : q) c = -c;
  EXPECT_NEAR(YawFromQuaternion(q), 1.25, 1e-12);
  // Not normalised: the direction is what counts.
  EXPECT_NEAR(YawFromQuaternion({0, 2 * std::sin(0.3), 0, 2 * std::cos(0.3)}), 0.6, 1e-12);
}

}  // namespace
}  // namespace bn
