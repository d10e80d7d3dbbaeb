#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "src/data/episode_io.h"
#include "src/sim/episode_source.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

using testing::ComparableLines;
using testing::ReadLines;
using testing::RunCli;
using testing::RunSmall;
using testing::SmallDataset;
using testing::TmpDir;

TEST(Evaluator, OracleSolvesGeneratedEpisodes) {
  auto result = RunSmall("configs/oracle.yaml", TmpDir("oracle"), 2, 8);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.episodes, 20);
  EXPECT_EQ(result->summary.errors, 0);
  EXPECT_GE(result->summary.success_rate, 0.95);
  EXPECT_GT(result->summary.spl, 0.8);
  EXPECT_GT(result->summary.aspl, 0.8);
  EXPECT_TRUE(result->privileged_controller);
  const auto lines = ReadLines(result->episodes_path);
  EXPECT_EQ(lines.size(), 20u);
  EXPECT_NE(lines[0].find("\"failure_cause\":\"success\""), std::string::npos);
}

TEST(Evaluator, RandomIsFarBelowOracle) {
  auto oracle = RunSmall("configs/oracle.yaml", TmpDir("oracle2"), 2, 8);
  auto random = RunSmall("configs/random.yaml", TmpDir("random"), 2, 8);
  ASSERT_TRUE(oracle.ok() && random.ok());
  EXPECT_FALSE(random->privileged_controller);
  EXPECT_LT(random->summary.success_rate, 0.3);
  EXPECT_LT(random->summary.success_rate + 0.5, oracle->summary.success_rate);
}

TEST(Evaluator, ResultsIndependentOfThreadsAndBatch) {
  for (const char* config : {"configs/oracle.yaml", "configs/random.yaml"}) {
    auto a = RunSmall(config, TmpDir("det-a"), 1, 1);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    const auto lines_a = ComparableLines(a->episodes_path);
    auto b = RunSmall(config, TmpDir("det-b"), 2, 7);
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    EXPECT_EQ(lines_a, ComparableLines(b->episodes_path)) << config;
    EXPECT_EQ(lines_a.size(), 20u);
  }
}

// The distinct scene/episode keys of episodes.jsonl lines (a failure for each line that does not parse).
std::set<std::string> EpisodeKeys(const std::vector<std::string>& lines) {
  std::set<std::string> keys;
  for (const auto& line : lines) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (row.ok()) keys.insert(row->scene_id + "/" + row->episode_id);
  }
  return keys;
}

TEST(Evaluator, ResumeRunsEveryEpisodeExactlyOnce) {
  const std::string out = TmpDir("resume");
  ASSERT_TRUE(RunSmall("configs/oracle.yaml", out, 2, 4, {}, 7).ok());
  EXPECT_EQ(ReadLines(out + "/episodes.jsonl").size(), 7u);
  // A crash can leave a torn last line: it is dropped and that episode runs again.
  {
    std::ofstream torn(out + "/episodes.jsonl", std::ios::app);
    torn << "{\"scene_id\":\"proc";
  }
  auto resumed = RunSmall("configs/oracle.yaml", out, 2, 4, {}, -1, /*resume=*/true);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  const auto lines = ReadLines(out + "/episodes.jsonl");
  EXPECT_EQ(lines.size(), 20u);
  EXPECT_EQ(EpisodeKeys(lines).size(), 20u);
  EXPECT_EQ(resumed->summary.episodes, 20);
  // And the resumed set equals an uninterrupted run.
  auto full = RunSmall("configs/oracle.yaml", TmpDir("resume-full"), 2, 4);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(ComparableLines(out + "/episodes.jsonl"), ComparableLines(full->episodes_path));
}

TEST(Evaluator, KilledCliRunResumes) {
  const std::string out = TmpDir("kill");
  const std::string bin = BN_BATCHNAV_BIN;
  const std::string common =
      " eval --config " + std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml --set dataset.path=" + SmallDataset() +
      " --set camera.width=160 --set camera.height=120 --batch 2 --threads 1 --quiet --out " + out;
  // Kill the run as soon as the first few episodes are written (or after 60 s at the latest).
  const std::string killer = "( " + bin + common +
                             " > /dev/null 2>&1 & pid=$!; for i in $(seq 600); do "
                             "n=$(cat " +
                             out +
                             "/episodes.jsonl 2>/dev/null | wc -l); [ \"$n\" -ge 3 ] && break; sleep 0.1; done; "
                             "kill -9 $pid; wait $pid 2>/dev/null ) ";
  ASSERT_EQ(std::system(("bash -c '" + killer + "'").c_str()) >= 0, true);
  const size_t partial = ReadLines(out + "/episodes.jsonl").size();
  EXPECT_GE(partial, 3u);
  ASSERT_EQ(std::system((bin + common + " --resume > /dev/null 2>&1").c_str()), 0);
  const auto lines = ReadLines(out + "/episodes.jsonl");
  EXPECT_EQ(lines.size(), 20u);
  EXPECT_EQ(EpisodeKeys(lines).size(), 20u);
}

// dataset.episodes_per_scene: the first N of each scene in file order, then --episodes of those.
TEST(Evaluator, EpisodesPerSceneSelectsTheFirstOfEachScene) {
  auto dataset = LoadDataset(SmallDataset() + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok());
  std::vector<std::string> expected;  // scene/episode ids of the first 3 per scene, file order
  std::map<std::string, int> seen;
  for (const Episode& e : dataset->episodes) {
    if (seen[e.scene_id]++ < 3) expected.push_back(e.scene_id + "/" + e.HabitatEpisodeId());
  }
  ASSERT_EQ(expected.size(), 6u);
  auto ids = [](const std::vector<RunEpisode>& episodes) {
    std::vector<std::string> out;
    for (const RunEpisode& r : episodes) out.push_back(r.spec.scene_id + "/" + r.spec.episode_id);
    return out;
  };
  auto per_scene = BuildRunEpisodes(*dataset, SmallDataset() + "/scenes", -1, /*allow_outside_paths=*/false, 3);
  ASSERT_TRUE(per_scene.ok());
  EXPECT_EQ(ids(*per_scene), expected);
  auto capped = BuildRunEpisodes(*dataset, SmallDataset() + "/scenes", 4, /*allow_outside_paths=*/false, 3);
  ASSERT_TRUE(capped.ok());
  EXPECT_EQ(ids(*capped), std::vector<std::string>(expected.begin(), expected.begin() + 4));
  auto all = BuildRunEpisodes(*dataset, SmallDataset() + "/scenes", -1, /*allow_outside_paths=*/false, 0);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), dataset->episodes.size());

  auto result = RunSmall("configs/oracle.yaml", TmpDir("per-scene"), 2, 4, {"dataset.episodes_per_scene=2"});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  std::vector<std::string> rows;
  for (const EpisodeRow& r : testing::EpisodeRows(result->episodes_path))
    rows.push_back(r.scene_id + "/" + r.episode_id);
  std::vector<std::string> want;
  seen.clear();
  for (const Episode& e : dataset->episodes) {
    if (seen[e.scene_id]++ < 2) want.push_back(e.scene_id + "/" + e.HabitatEpisodeId());
  }
  std::sort(want.begin(), want.end());
  std::sort(rows.begin(), rows.end());
  EXPECT_EQ(rows, want);
}

TEST(Evaluator, PerEpisodeProblemsBecomeErrorRows) {
  // Copy the small dataset and move one episode's start far off the navmesh and drop another's goals.
  auto dataset = LoadDataset(SmallDataset() + "/episodes/val/val.json.gz");
  ASSERT_TRUE(dataset.ok());
  dataset->episodes[1].start_position[0] += 100.0;
  dataset->episodes[2].object_category = "bathtub";  // no goals of that category in the file
  const std::string root = TmpDir("bad-episodes");
  std::filesystem::create_directories(root + "/episodes/val");
  std::filesystem::create_directory_symlink(SmallDataset() + "/scenes", root + "/scenes");
  dataset->files.clear();
  ASSERT_TRUE(SaveDataset(*dataset, root + "/episodes/val/val.json.gz").ok());
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml",
                           {"dataset.path=" + root, "camera.width=64", "camera.height=48"});
  ASSERT_TRUE(config.ok());
  auto options = EvalOptionsFromConfig(*config);
  ASSERT_TRUE(options.ok());
  options->out_dir = TmpDir("bad-episodes-out");
  options->max_episodes = 5;
  options->progress = false;
  auto result = RunEvaluation(*options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.errors, 2);
  EXPECT_EQ(result->summary.episodes, 3);
  int errors = 0;
  for (const auto& line : ReadLines(result->episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok());
    if (!row->error) continue;
    ++errors;
    EXPECT_EQ(row->failure_cause, "error");
    EXPECT_NE(row->error->find("episode"), std::string::npos) << *row->error;
  }
  EXPECT_EQ(errors, 2);
}

TEST(Evaluator, FatalInputIsAnError) {
  auto missing = RunSmall("configs/oracle.yaml", TmpDir("missing"), 1, 1, {"dataset.path=/nonexistent/dataset"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/dataset"), std::string::npos) << missing.status().message();

  auto bad_key = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml", {"sim.bogus_key=1"});
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.status().message().find("sim.bogus_key"), std::string::npos);

  // The CLI exits non-zero and names the key.
  const std::string cmd = std::string(BN_BATCHNAV_BIN) + " eval --config " + BN_SOURCE_DIR +
                          "/configs/oracle.yaml --set sim.max_steps=-3 --quiet > /dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
}

std::string SmallEvalArgs(const std::string& out) {
  return "eval --config " + std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml --set dataset.path=" + SmallDataset() +
         " --set camera.width=64 --set camera.height=48 --threads 1 --out " + out;
}

TEST(Evaluator, NoEpisodeWithMetricsIsNullAndExitsNonZero) {
  // Every scene missing: every episode an error row.
  const std::string out = TmpDir("all-errors");
  std::string stdout_text, stderr_text;
  const std::string args = SmallEvalArgs(out) + " --set dataset.scenes_dir=/nonexistent/scenes --episodes 3 --quiet";
  EXPECT_EQ(RunCli(args, &stdout_text, &stderr_text), 3);
  EXPECT_NE(stderr_text.find("batchnav eval: error: all 3 episodes failed: "), std::string::npos) << stderr_text;
  // The rows' error names what to fix.
  EXPECT_NE(stderr_text.find("set dataset.scenes_dir to the folder that holds the scenes"), std::string::npos)
      << stderr_text;
  EXPECT_NE(stdout_text.find("| oracle (GT follower) | 0 | 3 | no episodes |"), std::string::npos) << stdout_text;
  std::ifstream in(out + "/summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_TRUE(summary["success_rate"].is_null());
  EXPECT_TRUE(summary["spl_ci"][1].is_null());
  EXPECT_EQ(summary["errors"], 3);
  EXPECT_EQ(summary["failure_causes"]["error"], 3);
  // --allow-errors keeps exit 0 and still says why.
  EXPECT_EQ(RunCli(args + " --overwrite --allow-errors", &stdout_text, &stderr_text), 0);
  EXPECT_NE(stderr_text.find("batchnav eval: warning: all 3 episodes failed"), std::string::npos) << stderr_text;
  // No episode at all: a split file that holds none.
  const std::string empty_split = TmpDir("empty-split") + "/val.json";
  std::ofstream(empty_split) << "{\"episodes\": []}\n";
  EXPECT_EQ(RunCli(SmallEvalArgs(TmpDir("zero")) + " --set dataset.episodes=" + empty_split + " --quiet", &stdout_text,
                   &stderr_text),
            3);
  EXPECT_NE(stderr_text.find("the split file " + empty_split + " holds no episodes"), std::string::npos) << stderr_text;
  EXPECT_NE(stdout_text.find("| oracle (GT follower) | 0 | 0 | no episodes |"), std::string::npos) << stdout_text;
}

TEST(Evaluator, ProgressLinesShowElapsedTimeAndTheFinalLineOnce) {
  // stdout is not a terminal here, so progress lines are whole lines; with no interval between them one is due
  // after every step. The first (no episode finished yet) has no ETA, and the final line comes exactly once.
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml",
                           {"dataset.path=" + SmallDataset(), "camera.width=64", "camera.height=48"});
  ASSERT_TRUE(config.ok());
  auto options = EvalOptionsFromConfig(*config);
  ASSERT_TRUE(options.ok());
  options->out_dir = TmpDir("progress");
  options->max_episodes = 4;
  options->batch = 2;
  options->progress = true;
  options->progress_interval_s = 0;
  ::testing::internal::CaptureStdout();
  auto result = RunEvaluation(*options);
  const std::string stdout_text = ::testing::internal::GetCapturedStdout();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  std::vector<std::string> progress;
  std::istringstream lines(stdout_text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("episodes ", 0) == 0) progress.push_back(line);
  }
  ASSERT_GE(progress.size(), 3u) << stdout_text;
  EXPECT_EQ(progress[0].rfind("episodes 0/4  SR -  SPL -  ", 0), 0u) << progress[0];
  EXPECT_NE(progress[0].find("ETA -"), std::string::npos) << progress[0];
  for (const std::string& line : progress) EXPECT_NE(line.find("  elapsed "), std::string::npos) << line;
  EXPECT_EQ(progress.back().rfind("episodes 4/4  SR ", 0), 0u) << progress.back();
  EXPECT_EQ(std::count_if(progress.begin(), progress.end(),
                          [](const std::string& l) { return l.rfind("episodes 4/4", 0) == 0; }),
            1)
      << stdout_text;
}

TEST(Evaluator, SummaryIntervalsIndependentOfThreadsAndBatch) {
  auto a = RunSmall("configs/oracle.yaml", TmpDir("ci-a"), 1, 1, {}, 12);
  auto b = RunSmall("configs/oracle.yaml", TmpDir("ci-b"), 2, 5, {}, 12);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(a->summary.spl_ci.lo, a->summary.spl_ci.hi);
  EXPECT_EQ(a->summary.spl_ci.lo, b->summary.spl_ci.lo);
  EXPECT_EQ(a->summary.spl_ci.hi, b->summary.spl_ci.hi);
  EXPECT_EQ(a->summary.soft_spl_ci.lo, b->summary.soft_spl_ci.lo);
}

}  // namespace
}  // namespace bn
