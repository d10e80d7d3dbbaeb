// The evaluator as a hostile user meets it: broken scenes, re-runs into old folders, mismatched resumes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "src/data/episode_io.h"
#include "src/eval/episode_source.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

namespace fs = std::filesystem;
using testing::ReadLines;
using testing::SmallDataset;
using testing::TmpDir;

// A private copy of the small dataset (scenes copied, so one can be broken without touching the others).
std::string CopyOfSmallDataset(const std::string& name) {
  const std::string root = TmpDir(name);
  fs::copy(SmallDataset(), root, fs::copy_options::recursive);
  return root;
}

Result<EvalResult> RunOracle(const std::string& dataset_root, const std::string& out, int64_t episodes = -1,
                             std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), {"dataset.path=" + dataset_root, "camera.width=64", "camera.height=48"});
  return testing::RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml", overrides), out, 2, 4,
                                episodes);
}

size_t Count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// The scene ids of the dataset, in file order of their first episode.
std::vector<std::string> SceneIds(const std::string& root) {
  auto ds = LoadDataset(root + "/episodes/val/val.json.gz");
  EXPECT_TRUE(ds.ok());
  std::vector<std::string> ids;
  for (const auto& e : ds->episodes) {
    if (ids.empty() || ids.back() != e.scene_id) ids.push_back(e.scene_id);
  }
  return ids;
}

// Regression (issue 11 + 12): a scene that does not load was reloaded for each of its episodes and reported
// once per episode, with its path twice in every message.
TEST(ScenePoolErrors, BrokenSceneIsLoadedOnceAndReportedOnce) {
  const std::string root = CopyOfSmallDataset("broken-scene");
  const std::string broken = SceneIds(root).at(0);
  const std::string path = root + "/scenes/" + broken;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << "this is not a glb";
  ::testing::internal::CaptureStderr();
  auto result = RunOracle(root, TmpDir("broken-scene-out"));
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 10);
  EXPECT_EQ(result->summary.episodes, 10);
  EXPECT_EQ(Count(log, path), 1u) << log;
  for (const auto& line : ReadLines(result->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok());
    if (row->scene_id != broken) continue;
    ASSERT_TRUE(row->error.has_value());
    EXPECT_EQ(Count(*row->error, path), 1u) << *row->error;
  }
}

TEST(ScenePoolErrors, MissingSceneNamesItsPathOnceAndTheScenesDirKey) {
  const std::string root = CopyOfSmallDataset("missing-scene");
  const std::string missing = SceneIds(root).at(1);
  const std::string path = root + "/scenes/" + missing;
  fs::remove(path);
  ::testing::internal::CaptureStderr();
  auto result = RunOracle(root, TmpDir("missing-scene-out"));
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 10);
  EXPECT_EQ(Count(log, path), 1u) << log;
  EXPECT_NE(log.find("dataset.scenes_dir"), std::string::npos) << log;
  for (const auto& line : ReadLines(result->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok());
    if (row->scene_id != missing) continue;
    ASSERT_TRUE(row->error.has_value());
    EXPECT_EQ(Count(*row->error, path), 1u) << *row->error;
    EXPECT_NE(row->error->find("dataset.scenes_dir"), std::string::npos) << *row->error;
  }
}

TEST(ScenePoolErrors, AFailedSceneIsRememberedNotRetried) {
  const std::string dir = TmpDir("pool-memo");
  const std::string path = dir + "/broken.glb";
  std::ofstream(path) << "not a scene";
  ScenePool pool(NavMeshSettings{}, dir);
  ::testing::internal::CaptureStderr();
  auto first = pool.Acquire("broken.glb", path);
  // Even once the file is fixed on disk, the run keeps its first verdict (the episodes must agree).
  fs::remove(path);
  auto second = pool.Acquire("broken.glb", path);
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_FALSE(first.ok());
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(first.status().message(), second.status().message());
  EXPECT_EQ(Count(log, path), 1u) << log;
}


// A copy of the small dataset whose first three episodes name their scene by an absolute path, by "../" and
// through a symlink that leaves the scenes folder; the scene file itself is a valid copy outside the dataset.
struct OutsideDataset {
  std::string root, outside_dir;
};
OutsideDataset WriteOutsideDataset(const std::string& name) {
  OutsideDataset d;
  d.root = CopyOfSmallDataset(name);
  d.outside_dir = TmpDir(name + "-elsewhere");
  auto ds = LoadDataset(d.root + "/episodes/val/val.json.gz");
  EXPECT_TRUE(ds.ok());
  const std::string scene_id = ds->episodes[0].scene_id;  // "<id>/<id>.glb"
  const std::string file = fs::path(scene_id).filename().string();
  fs::copy_file(d.root + "/scenes/" + scene_id, d.outside_dir + "/" + file);
  fs::create_directory_symlink(d.outside_dir, d.root + "/scenes/link");
  const std::string up = fs::relative(d.outside_dir, d.root + "/scenes").string();
  // The goals key is basename(scene_id)_category, so the goals still match.
  ds->episodes[0].scene_id = d.outside_dir + "/" + file;
  ds->episodes[1].scene_id = up + "/" + file;
  ds->episodes[2].scene_id = "link/" + file;
  ds->files.clear();
  fs::remove_all(d.root + "/episodes");
  EXPECT_TRUE(SaveDataset(*ds, d.root + "/episodes/val/val.json.gz").ok());
  return d;
}

// Regression: a scene_id that is absolute, climbs out with ../ or follows a symlink out of the scenes folder was
// read (and a navmesh written beside it). Now each such episode is an error row naming the path.
TEST(PathConfinement, SceneIdsOutsideTheScenesFolderAreErrorRows) {
  const OutsideDataset d = WriteOutsideDataset("outside-scenes");
  auto ds = LoadDataset(d.root + "/episodes/val/val.json.gz");
  ASSERT_TRUE(ds.ok());
  auto result = RunOracle(d.root, TmpDir("outside-scenes-out"), 3);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 3);
  for (const auto& line : ReadLines(result->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok());
    ASSERT_TRUE(row->error.has_value()) << line;
    EXPECT_NE(row->error->find("outside " + d.root + "/scenes"), std::string::npos) << *row->error;
    EXPECT_NE(row->error->find("dataset.allow_outside_paths"), std::string::npos) << *row->error;
    EXPECT_NE(row->error->find(row->scene_id), std::string::npos) << *row->error;
  }
  // Nothing was read or written there: the folder holds only the scene copy.
  EXPECT_EQ(std::distance(fs::directory_iterator(d.outside_dir), fs::directory_iterator{}), 1);
}

TEST(PathConfinement, AllowOutsidePathsLiftsTheCheck) {
  const OutsideDataset d = WriteOutsideDataset("outside-allowed");
  auto result = RunOracle(d.root, TmpDir("outside-allowed-out"), 3, {"dataset.allow_outside_paths=true"});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 0);
  EXPECT_EQ(result->summary.episodes, 3);
}

TEST(PathConfinement, ContentScenesPathOutsideTheSplitFolderIsALoadError) {
  const std::string dir = TmpDir("outside-content");
  fs::create_directories(dir + "/val");
  std::ofstream(dir + "/val/val.json") << R"({"episodes": [], "content_scenes_path": "/etc/{scene}"})";
  auto ds = LoadDataset(dir + "/val/val.json");
  ASSERT_FALSE(ds.ok());
  EXPECT_NE(ds.status().message().find("content_scenes_path '/etc/{scene}'"), std::string::npos) << ds.status().message();
  EXPECT_NE(ds.status().message().find("outside " + dir + "/val"), std::string::npos) << ds.status().message();
  std::ofstream(dir + "/val/val.json") << R"({"episodes": [], "content_scenes_path": "{data_path}/../../{scene}.json"})";
  EXPECT_FALSE(LoadDataset(dir + "/val/val.json").ok());
  LoadOptions allow;
  allow.allow_outside_paths = true;
  std::ofstream(dir + "/val/val.json") << R"({"episodes": [], "content_scenes_path": "{data_path}/../elsewhere/{scene}.json"})";
  EXPECT_TRUE(LoadDataset(dir + "/val/val.json", allow).ok());
}

}  // namespace
}  // namespace bn
