// The evaluator as a hostile user meets it: broken scenes, re-runs into old folders, mismatched resumes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/eval/run_manifest.h"
#include "src/sim/episode_source.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

namespace fs = std::filesystem;
using testing::FileText;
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

// The error of each row of `scene` in episodes.jsonl; a row that does not parse or has no error is a failure.
std::vector<std::string> ErrorsOfScene(const std::string& episodes_path, const std::string& scene) {
  std::vector<std::string> errors;
  for (const auto& line : ReadLines(episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (!row.ok() || row->scene_id != scene) continue;
    EXPECT_TRUE(row->error.has_value()) << line;
    if (row->error) errors.push_back(*row->error);
  }
  return errors;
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
  for (const std::string& error : ErrorsOfScene(result->episodes_path, broken)) {
    EXPECT_EQ(Count(error, path), 1u) << error;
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
  for (const std::string& error : ErrorsOfScene(result->episodes_path, missing)) {
    EXPECT_EQ(Count(error, path), 1u) << error;
    EXPECT_NE(error.find("dataset.scenes_dir"), std::string::npos) << error;
  }
}

TEST(ScenePoolErrors, AFailedSceneIsRememberedNotRetried) {
  const std::string dir = TmpDir("pool-memo");
  const std::string path = dir + "/broken.glb";
  std::ofstream(path) << "not a scene";
  ScenePool pool(NavMeshSettings{}, SceneSetup{}, dir);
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

// Regression: a semantic .txt with instance id 2147483647 aborted the whole eval; now that scene's episodes are
// error rows naming the file and line, and the other scene's episodes run.
TEST(ScenePoolErrors, HugeSemanticIdFailsOnlyItsScene) {
  const std::string root = CopyOfSmallDataset("huge-id");
  const std::string scene = SceneIds(root).at(0);
  const std::string txt = root + "/scenes/" + scene.substr(0, scene.size() - 4) + ".semantic.txt";
  std::vector<std::string> lines = ReadLines(txt);
  ASSERT_GT(lines.size(), 2u);
  lines[1] = "2147483647" + lines[1].substr(lines[1].find(','));
  std::ofstream out(txt, std::ios::trunc);
  for (const auto& l : lines) out << l << "\n";
  out.close();
  auto result = RunOracle(root, TmpDir("huge-id-out"));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 10);
  EXPECT_EQ(result->summary.episodes, 10);
  for (const auto& line : ReadLines(result->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok());
    if (row->scene_id != scene) continue;
    ASSERT_TRUE(row->error.has_value());
    EXPECT_NE(row->error->find(txt + ":2: instance id '2147483647'"), std::string::npos) << *row->error;
  }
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
  EXPECT_NE(ds.status().message().find("content_scenes_path '/etc/{scene}'"), std::string::npos)
      << ds.status().message();
  EXPECT_NE(ds.status().message().find("outside " + dir + "/val"), std::string::npos) << ds.status().message();
  std::ofstream(dir + "/val/val.json")
      << R"({"episodes": [], "content_scenes_path": "{data_path}/../../{scene}.json"})";
  EXPECT_FALSE(LoadDataset(dir + "/val/val.json").ok());
  LoadOptions allow;
  allow.allow_outside_paths = true;
  std::ofstream(dir + "/val/val.json")
      << R"({"episodes": [], "content_scenes_path": "{data_path}/../elsewhere/{scene}.json"})";
  EXPECT_TRUE(LoadDataset(dir + "/val/val.json", allow).ok());
}

Result<EvalResult> RunConfig(const std::string& config_file, const std::string& out, std::vector<std::string> overrides,
                             bool resume, bool overwrite, int64_t episodes = 5, int threads = 2, int batch = 4) {
  overrides.insert(overrides.begin(), {"dataset.path=" + SmallDataset(), "camera.width=64", "camera.height=48"});
  return testing::RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/" + config_file, overrides), out, threads,
                                batch, episodes, resume, std::nullopt, overwrite);
}

// Regression: a re-run whose setup then failed (an unknown llm.model) had already truncated episodes.jsonl.
TEST(ResultsSafety, ARunThatCannotStartLeavesEarlierResultsUntouched) {
  const std::string out = TmpDir("setup-fails");
  ASSERT_TRUE(RunConfig("configs/oracle.yaml", out, {}, false, false).ok());
  const std::string rows = FileText(out + "/episodes.jsonl"), summary = FileText(out + "/summary.json");
  ASSERT_EQ(ReadLines(out + "/episodes.jsonl").size(), 5u);
  for (bool resume : {false, true}) {
    auto failed = RunConfig("configs/shf.yaml", out, {"llm.model=no-such-model"}, resume, !resume);
    ASSERT_FALSE(failed.ok());
    EXPECT_NE(failed.status().message().find("no-such-model"), std::string::npos) << failed.status().message();
    EXPECT_EQ(FileText(out + "/episodes.jsonl"), rows);
    EXPECT_EQ(FileText(out + "/summary.json"), summary);
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 3);  // rows, summary, run.json
}

TEST(ResultsSafety, AFreshRunRefusesANonEmptyFolder) {
  const std::string out = TmpDir("non-empty");
  ASSERT_TRUE(RunConfig("configs/oracle.yaml", out, {}, false, false).ok());
  const std::string rows = FileText(out + "/episodes.jsonl");
  auto again = RunConfig("configs/oracle.yaml", out, {}, false, false);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find(out + " is not empty"), std::string::npos) << again.status().message();
  EXPECT_NE(again.status().message().find("--resume"), std::string::npos);
  EXPECT_NE(again.status().message().find("--overwrite"), std::string::npos);
  EXPECT_EQ(FileText(out + "/episodes.jsonl"), rows);
  // Anything at all in the folder counts: a typo'd --out pointing at someone's folder is refused too.
  const std::string other = TmpDir("foreign");
  std::ofstream(other + "/notes.txt") << "mine";
  EXPECT_FALSE(RunConfig("configs/oracle.yaml", other, {}, false, false).ok());
  EXPECT_FALSE(RunConfig("configs/oracle.yaml", out, {}, true, true).ok());  // --resume with --overwrite
}

TEST(ResultsSafety, OverwriteMovesEarlierResultsAsideAndLeavesOtherFiles) {
  const std::string out = TmpDir("overwrite");
  ASSERT_TRUE(RunConfig("configs/random.yaml", out, {}, false, false, 3).ok());
  std::ofstream(out + "/notes.txt") << "mine";
  const std::string rows = FileText(out + "/episodes.jsonl"), summary = FileText(out + "/summary.json");
  const std::string manifest = FileText(out + "/run.json");
  auto fresh = RunConfig("configs/oracle.yaml", out, {}, false, true, 4);
  ASSERT_TRUE(fresh.ok()) << fresh.status().ToString();
  EXPECT_EQ(ReadLines(out + "/episodes.jsonl").size(), 4u);
  EXPECT_EQ(FileText(out + "/notes.txt"), "mine");
  std::vector<fs::path> aside;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().filename().string().rfind("replaced-", 0) == 0) aside.push_back(e.path());
  }
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(FileText((aside[0] / "episodes.jsonl").string()), rows);
  EXPECT_EQ(FileText((aside[0] / "summary.json").string()), summary);
  EXPECT_EQ(FileText((aside[0] / "run.json").string()), manifest);
  EXPECT_FALSE(fs::exists(aside[0] / "notes.txt"));
}

// Regression: --resume into a folder made by another policy or config silently mixed their rows.
TEST(RunManifestCheck, ResumeRefusesAnotherConfigNamingTheKeys) {
  const std::string out = TmpDir("resume-mismatch");
  ASSERT_TRUE(RunConfig("configs/oracle.yaml", out, {}, false, false, 3).ok());
  const std::string rows = FileText(out + "/episodes.jsonl");
  auto other_policy = RunConfig("configs/random.yaml", out, {}, true, false, 5);
  ASSERT_FALSE(other_policy.ok());
  EXPECT_NE(other_policy.status().message().find("policy.name: \"oracle\" in the folder, \"random\" now"),
            std::string::npos)
      << other_policy.status().message();
  auto other_key = RunConfig("configs/oracle.yaml", out, {"sim.max_steps=100", "sim.seed=3"}, true, false, 5);
  ASSERT_FALSE(other_key.ok());
  EXPECT_NE(other_key.status().message().find("2 keys differ"), std::string::npos) << other_key.status().message();
  EXPECT_NE(other_key.status().message().find("sim.max_steps: 500 in the folder, 100 now"), std::string::npos)
      << other_key.status().message();
  EXPECT_NE(other_key.status().message().find("sim.seed"), std::string::npos);
  EXPECT_EQ(FileText(out + "/episodes.jsonl"), rows);
  // Keys that cannot change a row may differ: threads, batch, where the dataset lives.
  auto same = RunConfig("configs/oracle.yaml", out, {"eval.threads=1", "eval.batch=3"}, true, false, 5, 1, 3);
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  EXPECT_EQ(same->summary.episodes, 5);
}

TEST(RunManifestCheck, ResumeRefusesOtherEpisodesAndAShrinkingSelection) {
  const std::string out = TmpDir("resume-episodes");
  ASSERT_TRUE(RunConfig("configs/oracle.yaml", out, {}, false, false, 4).ok());
  auto fewer = RunConfig("configs/oracle.yaml", out, {}, true, false, 2);
  ASSERT_FALSE(fewer.ok());
  EXPECT_NE(fewer.status().message().find("over 4 episodes; this run selects 2"), std::string::npos)
      << fewer.status().message();
  // Another dataset with the same scene and episode ids is told apart by the episodes' content.
  const std::string other = testing::CachedHouseDataset(2, 10, 8);
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml",
                           {"dataset.path=" + other, "camera.width=64", "camera.height=48"});
  auto moved = testing::RunEvalConfig(config, out, 2, 4, 6, /*resume=*/true);
  ASSERT_FALSE(moved.ok());
  EXPECT_NE(moved.status().message().find("other episodes"), std::string::npos) << moved.status().message();
  // The same dataset at another path is the same run (paths are not part of the run's identity).
  const std::string copy = CopyOfSmallDataset("resume-copy");
  auto copied = testing::RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml",
                                                  {"dataset.path=" + copy, "camera.width=64", "camera.height=48"}),
                                       out, 2, 4, 6, /*resume=*/true);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->summary.episodes, 6);
}

TEST(RunManifestCheck, ResultsWithoutAManifestAreNotResumed) {
  const std::string out = TmpDir("no-manifest");
  ASSERT_TRUE(RunConfig("configs/oracle.yaml", out, {}, false, false, 2).ok());
  fs::remove(out + "/run.json");
  auto resumed = RunConfig("configs/oracle.yaml", out, {}, true, false, 3);
  ASSERT_FALSE(resumed.ok());
  EXPECT_NE(resumed.status().message().find("no run.json"), std::string::npos) << resumed.status().message();
  // An empty or missing folder resumes as a fresh run.
  EXPECT_TRUE(RunConfig("configs/oracle.yaml", TmpDir("resume-empty"), {}, true, false, 1).ok());
}

TEST(RunManifestCheck, ManifestRecordsHashSelectionAndRevision) {
  const std::string out = TmpDir("manifest");
  auto result = RunConfig("configs/oracle.yaml", out, {}, false, false, 3);
  ASSERT_TRUE(result.ok());
  auto manifest = ReadRunManifest(out);
  ASSERT_TRUE(manifest.ok() && manifest->has_value()) << manifest.status().ToString();
  const RunManifest& m = **manifest;
  EXPECT_EQ(m.episode_count, 3);
  EXPECT_EQ(m.episodes_in_split, 20);
  EXPECT_EQ(m.config_hash.size(), 64u);
  EXPECT_EQ(m.config_hash, ConfigHash(m.config_json));
  EXPECT_FALSE(m.git_revision.empty());
  EXPECT_FALSE(m.batchnav_version.empty());
  EXPECT_NE(FileText(out + "/summary.json").find("\"config_hash\": \"" + m.config_hash + "\""), std::string::npos);
}

TEST(RunManifestUnit, HashAndDiffSkipResultNeutralKeys) {
  const std::string a = R"({"eval": {"threads": 1, "batch": 8}, "sim": {"max_steps": 500}, "dataset": {"path": "/a"}})";
  const std::string b =
      R"({"eval": {"threads": 2, "batch": 32}, "sim": {"max_steps": 500}, "dataset": {"path": "/b"}})";
  const std::string c = R"({"eval": {"threads": 1, "batch": 8}, "sim": {"max_steps": 499}, "dataset": {"path": "/a"}})";
  EXPECT_EQ(ConfigHash(a), ConfigHash(b));
  EXPECT_NE(ConfigHash(a), ConfigHash(c));
  EXPECT_TRUE(DifferingConfigKeys(a, b).empty());
  EXPECT_EQ(DifferingConfigKeys(a, b, nullptr, /*include_neutral=*/true),
            (std::vector<std::string>{"dataset.path", "eval.batch", "eval.threads"}));
  EXPECT_EQ(DifferingConfigKeys(a, c), std::vector<std::string>{"sim.max_steps"});
  // A key only one side has: different, unless it sits at the schema's default (added by a newer batchnav).
  const ConfigSchema schema = DefaultSchema();
  const std::string newer = R"({"sim": {"max_steps": 500, "seed": 0}})", older = R"({"sim": {"max_steps": 500}})";
  EXPECT_EQ(DifferingConfigKeys(older, newer), std::vector<std::string>{"sim.seed"});
  EXPECT_TRUE(DifferingConfigKeys(older, newer, &schema).empty());
  EXPECT_EQ(DifferingConfigKeys(older, R"({"sim": {"max_steps": 500, "seed": 4}})", &schema),
            std::vector<std::string>{"sim.seed"});
  for (const std::string& key : ResultNeutralConfigKeys()) EXPECT_NE(schema.Find(key), nullptr) << key;
}

// Negative, zero and huge --batch/--threads/--episodes were ignored, ran nothing or aborted with bad_alloc.
TEST(CliRanges, OutOfRangeFlagsAreErrors) {
  const std::string out = TmpDir("cli-ranges");
  const std::string base = std::string(BN_BATCHNAV_BIN) + " eval --config " + BN_SOURCE_DIR +
                           "/configs/oracle.yaml --set dataset.path=" + SmallDataset() + " --quiet --out " + out +
                           "/o ";
  for (const std::string flags : {"--batch 2000000000", "--batch -1", "--batch 0", "--threads -2", "--threads 100000",
                                  "--episodes 0", "--episodes -5"}) {
    const std::string log = out + "/stderr.txt";
    const int rc = std::system((base + flags + " > /dev/null 2> " + log).c_str());
    EXPECT_NE(rc, 0) << flags;
    EXPECT_EQ(WEXITSTATUS(rc), 2) << flags;  // fatal input, not an abort
    const std::string text = FileText(log);
    const std::string flag = flags.substr(0, flags.find(' '));
    EXPECT_NE(text.find(flag + " must be"), std::string::npos) << flags << ": " << text;
    EXPECT_FALSE(fs::exists(out + "/o")) << flags;  // nothing was written
  }
}

}  // namespace
}  // namespace bn
