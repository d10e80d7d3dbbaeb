#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "src/eval/compare.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

using testing::RunCli;
using testing::TmpDir;

EpisodeRow Row(const std::string& scene, int id, double success, const std::string& cause) {
  EpisodeRow r;
  r.scene_id = scene;
  r.episode_id = std::to_string(id);
  r.object_category = id % 2 ? "chair" : "bed";
  r.success = success;
  r.spl = success * (0.5 + 0.04 * id);
  r.soft_spl = 0.3 + 0.05 * id;
  r.aspl = success * 0.8;
  r.steps = 100 + id;
  r.failure_cause = success > 0 ? "success" : cause;
  return r;
}

// A run folder as eval writes it: episodes.jsonl and summary.json.
std::string WriteRun(const std::string& dir, const std::vector<EpisodeRow>& rows, const std::string& method) {
  std::filesystem::create_directories(dir);
  std::ofstream jsonl(dir + "/episodes.jsonl");
  for (const auto& r : rows) jsonl << EpisodeRowToJson(r) << "\n";
  RunRecord info;
  info.method = method;
  std::ofstream(dir + "/summary.json") << SummaryJson(Summarize(rows, 12.5), info);
  return dir;
}

// Baseline A: episodes 0..11, successes 0..5. Run B: episodes 0..9 (9 an error row) plus one of its own;
// successes 0 and 6. Shared without error: 0..8, so A-only successes 1..5 and B-only success 6.
std::vector<std::string> TwoRuns(const std::string& root) {
  std::vector<EpisodeRow> a, b;
  for (int i = 0; i < 12; ++i) a.push_back(Row("s", i, i <= 5 ? 1 : 0, "bad_stop"));
  for (int i = 0; i < 10; ++i)
    b.push_back(Row("s", i, (i == 0 || i == 6) ? 1 : 0, i % 2 ? "timeout" : "never_saw_target"));
  b[9].error = "episode 9: start is off the navmesh";
  b[9].failure_cause = "error";
  b.push_back(Row("t", 0, 1, ""));
  return {WriteRun(root + "/a", a, "fpe"), WriteRun(root + "/b", b, "shf")};
}

TEST(Compare, PairsOnSharedEpisodesWithTests) {
  auto runs = LoadRunFolders(TwoRuns(TmpDir("cmp-basic")));
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  EXPECT_EQ((*runs)[0].name, "a");
  EXPECT_EQ((*runs)[0].method, "fpe");
  EXPECT_DOUBLE_EQ((*runs)[0].wall_s, 12.5);
  auto c = CompareRuns(*runs, {});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->baseline, 0u);
  EXPECT_EQ(c->shared, 9);
  EXPECT_EQ(c->shared_with_errors, 1);
  EXPECT_EQ(c->not_shared, (std::vector<int64_t>{3, 2}));
  EXPECT_EQ(c->errors, (std::vector<int64_t>{0, 1}));
  const GroupComparison& all = c->all;
  EXPECT_NEAR(all.runs[0].success_rate.estimate, 6.0 / 9, 1e-12);
  EXPECT_NEAR(all.runs[1].success_rate.estimate, 2.0 / 9, 1e-12);
  const RunDifferences& d = all.vs_baseline[1];
  EXPECT_NEAR(d.success_rate.diff.estimate, -4.0 / 9, 1e-12);
  EXPECT_LT(d.success_rate.diff.lo, d.success_rate.diff.estimate);
  EXPECT_GT(d.success_rate.diff.hi, d.success_rate.diff.estimate);
  EXPECT_EQ(d.only_run, 1);
  EXPECT_EQ(d.only_baseline, 5);
  EXPECT_NEAR(d.success_rate.p_value, 14.0 / 64.0, 1e-12);  // exact McNemar, 1 vs 5
  // SPL differences are 9 non-zero values: 2^9 sign vectors are enumerated.
  std::vector<double> spl_diff;
  for (int i = 0; i < 9; ++i) spl_diff.push_back(Row("s", i, (i == 0 || i == 6), "").spl - Row("s", i, i <= 5, "").spl);
  EXPECT_EQ(d.spl.p_value, stats::SignFlipTest(spl_diff).p_value);
  EXPECT_EQ(d.spl.diff.lo, stats::BootstrapMeanCi(spl_diff).lo);
  // Per category: bed = even ids 0..8 (5 episodes), chair = odd (4).
  ASSERT_EQ(c->categories.size(), 2u);
  EXPECT_EQ(c->categories[0].category, "bed");
  EXPECT_EQ(c->categories[0].episodes, 5);
  EXPECT_EQ(c->categories[1].episodes, 4);
  // Flips: B lost 1..5 (its causes: odd timeout, even never_saw_target) and gained 6 (A's cause bad_stop).
  ASSERT_EQ(c->lost[1].size(), 5u);
  EXPECT_EQ(c->lost[1][0].episode_id, "1");
  EXPECT_EQ(c->lost[1][0].cause, "timeout");
  EXPECT_EQ(c->lost[1][1].cause, "never_saw_target");
  ASSERT_EQ(c->gained[1].size(), 1u);
  EXPECT_EQ(c->gained[1][0].episode_id, "6");
  EXPECT_EQ(c->gained[1][0].cause, "bad_stop");

  const std::string md = ComparisonToMarkdown(*c);
  EXPECT_NE(md.find("Runs on the 9 episodes all 2 runs share"), std::string::npos) << md;
  EXPECT_NE(md.find("1 shared episodes are an error row in some run"), std::string::npos) << md;
  EXPECT_NE(md.find("| a (baseline) | fpe | 12 | 0 | 3 | 66.7 ["), std::string::npos) << md;
  EXPECT_NE(md.find("| b | -44.4 ["), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.219 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| b | 5 (never_saw_target 2, timeout 3) | 1 (bad_stop 1) |"), std::string::npos) << md;
  const std::string csv = ComparisonToCsv(*c);
  EXPECT_EQ(csv.rfind("section,category,run,baseline,metric,episodes,value,ci_lo,ci_hi,p_value,test\n", 0), 0u);
  // 3 groups (all, bed, chair) x (2 runs x 4 metrics + 1 difference x 4 metrics).
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 12);
  EXPECT_NE(csv.find("difference,all,b,a,success_rate,9,-0.4444444444,"), std::string::npos) << csv;
  const auto j = nlohmann::json::parse(ComparisonToJson(*c, *runs));
  EXPECT_EQ(j["shared_episodes"], 9);
  EXPECT_EQ(j["baseline"], "a");
  EXPECT_EQ(j["all"]["differences"][0]["success_rate"]["test"], "mcnemar_exact");
  EXPECT_EQ(j["flips"][0]["lost"]["by_cause"]["timeout"], 3);
  EXPECT_EQ(j["runs"][1]["all_rows"]["errors"], 1);
  EXPECT_EQ(j["runs"][1]["all_rows"]["episodes"], 10);
  EXPECT_EQ(j["runs"][1]["no_metric_reason"], "");
  // all_rows is the summary of every row: the same numbers as the run's summary.json.
  std::ifstream in((*runs)[1].path + "/summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(j["runs"][1]["all_rows"]["spl_ci"], summary["spl_ci"]);
  EXPECT_EQ(j["runs"][1]["all_rows"]["failure_causes"], summary["failure_causes"]);
}

TEST(Compare, BaselineByNameAndUnknownBaseline) {
  auto runs = LoadRunFolders(TwoRuns(TmpDir("cmp-baseline")));
  ASSERT_TRUE(runs.ok());
  CompareOptions o;
  o.baseline = "b";
  auto c = CompareRuns(*runs, o);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->baseline, 1u);
  EXPECT_NEAR(c->all.vs_baseline[0].success_rate.diff.estimate, 4.0 / 9, 1e-12);
  o.baseline = "nope";
  auto bad = CompareRuns(*runs, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "--baseline nope is not one of the runs (a, b)");
}

TEST(Compare, FoldersThatAreNotRunsAreNamed) {
  const std::string root = TmpDir("cmp-bad");
  std::filesystem::create_directories(root + "/empty");
  auto missing = LoadRunFolder(root + "/empty");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), root +
                                            "/empty is not a batchnav run: no summary.json (a run folder holds the "
                                            "summary.json and episodes.jsonl that `batchnav eval` writes)");
  std::ofstream(root + "/empty/episodes.jsonl") << "";
  EXPECT_NE(LoadRunFolder(root + "/empty").status().message().find("has episodes.jsonl but no summary.json"),
            std::string::npos);
  std::filesystem::create_directories(root + "/nojsonl");
  std::ofstream(root + "/nojsonl/summary.json") << "{\"episodes\": 3}";
  EXPECT_NE(
      LoadRunFolder(root + "/nojsonl").status().message().find("nojsonl is not a batchnav run: no episodes.jsonl"),
      std::string::npos);
  std::filesystem::create_directories(root + "/other");
  std::ofstream(root + "/other/summary.json") << "{\"loss\": 0.1}";
  std::ofstream(root + "/other/episodes.jsonl") << "";
  EXPECT_NE(LoadRunFolder(root + "/other").status().message().find("has no numeric \"episodes\" field"),
            std::string::npos);
  EXPECT_EQ(LoadRunFolder(root + "/nowhere").status().message(), root + "/nowhere: no such folder");
  EXPECT_NE(LoadRunFolder(root + "/other/summary.json").status().message().find("not a folder"), std::string::npos);
  // The same episode twice.
  const std::string dup = WriteRun(root + "/dup", {Row("s", 1, 1, ""), Row("s", 2, 0, "x"), Row("s", 1, 0, "x")}, "");
  EXPECT_EQ(LoadRunFolder(dup).status().message(),
            dup + "/episodes.jsonl: episode 1 of scene s appears twice (rows 1 and 3)");
  // A bad middle line names file:line; a torn last line is skipped.
  const std::string torn = WriteRun(root + "/torn", {Row("s", 1, 1, "")}, "");
  std::ofstream(torn + "/episodes.jsonl", std::ios::app) << "{\"scene_id\": \"s\", \"episo";
  auto t = LoadRunFolder(torn);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->rows.size(), 1u);
  std::ofstream(torn + "/episodes.jsonl", std::ios::app) << "\n" << EpisodeRowToJson(Row("s", 2, 1, "")) << "\n";
  EXPECT_EQ(LoadRunFolder(torn).status().message().find(torn + "/episodes.jsonl:2: "), 0u);
}

TEST(Compare, RunsWithTheSameFolderNameAreNamedByPath) {
  const std::string root = TmpDir("cmp-names");
  const std::string x = WriteRun(root + "/one/fpe", {Row("s", 1, 1, "")}, "fpe");
  const std::string y = WriteRun(root + "/two/fpe/", {Row("s", 1, 0, "bad_stop")}, "fpe");
  auto runs = LoadRunFolders({x, y});
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ((*runs)[0].name, x);
  EXPECT_EQ((*runs)[1].name, y);
  auto single = LoadRunFolders({y});
  ASSERT_TRUE(single.ok());
  EXPECT_EQ((*single)[0].name, "fpe");
}

TEST(Compare, NothingSharedHasNoDifferences) {
  const std::string root = TmpDir("cmp-none");
  auto runs = LoadRunFolders(
      {WriteRun(root + "/a", {Row("s", 1, 1, "")}, ""), WriteRun(root + "/b", {Row("u", 1, 1, "")}, "")});
  ASSERT_TRUE(runs.ok());
  auto c = CompareRuns(*runs, {});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->shared, 0);
  EXPECT_TRUE(std::isnan(c->all.runs[0].success_rate.estimate));
  EXPECT_TRUE(std::isnan(c->all.vs_baseline[1].spl.diff.estimate));
  const std::string md = ComparisonToMarkdown(*c);
  EXPECT_NE(md.find("no shared episodes: nothing to compare"), std::string::npos) << md;
  EXPECT_NE(md.find("| b | - | - |"), std::string::npos) << md;
  EXPECT_TRUE(nlohmann::json::parse(ComparisonToJson(*c, *runs))["all"]["differences"][0]["spl"]["diff"].is_null());
}

// A study folder as `batchnav study` writes it: study.json (cells in grid order, the baseline arm) and cells/.
std::string WriteStudy(const std::string& root, bool with_study_json) {
  WriteRun(root + "/cells/zeta__x", {Row("s", 1, 1, ""), Row("s", 2, 0, "timeout")}, "zeta__x");
  WriteRun(root + "/cells/alpha__x", {Row("s", 1, 0, "bad_stop"), Row("s", 2, 0, "timeout")}, "alpha__x");
  if (with_study_json) {
    std::ofstream(root + "/study.json") << R"({"study": "s", "baseline": "alpha", "cells": [
        {"cell": "zeta__x", "arm": "zeta"}, {"cell": "alpha__x", "arm": "alpha"}]})";
  }
  return root;
}

TEST(Compare, StudyFolderStandsForItsCellsWithItsBaseline) {
  const std::string study = WriteStudy(TmpDir("cmp-study"), true);
  auto runs = LoadRunFolders({study});
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_EQ(runs->size(), 2u);
  EXPECT_EQ((*runs)[0].name, "zeta__x");  // the study's cell order, not the names'
  EXPECT_EQ((*runs)[1].name, "alpha__x");
  EXPECT_EQ((*runs)[0].study, study);
  EXPECT_TRUE((*runs)[1].study_baseline);
  auto c = CompareRuns(*runs, {});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->baseline, 1u);  // the baseline arm's cell
  EXPECT_EQ(c->shared, 2);
  EXPECT_EQ(nlohmann::json::parse(ComparisonToJson(*c, *runs))["runs"][0]["study"], study);
  CompareOptions o;
  o.baseline = "zeta__x";  // --baseline still wins
  EXPECT_EQ(CompareRuns(*runs, o)->baseline, 0u);
  // With a run given beside it, and on the command line as the only argument.
  const std::string other = WriteRun(TmpDir("cmp-study-run") + "/extra", {Row("s", 1, 1, "")}, "extra");
  auto mixed = LoadRunFolders({other, study});
  ASSERT_TRUE(mixed.ok());
  EXPECT_EQ(mixed->size(), 3u);
  EXPECT_EQ(CompareRuns(*mixed, {})->baseline, 2u);
  std::string out, err;
  EXPECT_EQ(RunCli("compare " + study, &out, &err), 0) << err;
  EXPECT_NE(out.find("| alpha__x (baseline) | alpha__x |"), std::string::npos) << out;

  // Before study.json is written (the study still runs): the cells by name; an unfinished cell is named.
  const std::string running = WriteStudy(TmpDir("cmp-study-running"), false);
  auto by_name = LoadRunFolders({running});
  ASSERT_TRUE(by_name.ok()) << by_name.status().ToString();
  EXPECT_EQ((*by_name)[0].name, "alpha__x");
  EXPECT_FALSE((*by_name)[0].study_baseline || (*by_name)[1].study_baseline);
  std::filesystem::create_directories(running + "/cells/mid__x");
  std::ofstream(running + "/cells/mid__x/episodes.jsonl") << EpisodeRowToJson(Row("s", 1, 1, "")) << "\n";
  auto unfinished = LoadRunFolders({running});
  ASSERT_FALSE(unfinished.ok());
  EXPECT_EQ(unfinished.status().message().find("study " + running + ", cell mid__x: " + running +
                                               "/cells/mid__x is not a batchnav run: it has episodes.jsonl but no "
                                               "summary.json"),
            0u)
      << unfinished.status().message();
  const std::string empty = TmpDir("cmp-study-empty");
  std::filesystem::create_directories(empty + "/cells");
  EXPECT_EQ(LoadRunFolders({empty}).status().message(), "study folder " + empty + " holds no cells (cells/ is empty)");
}

TEST(Compare, ShardsNotMergedYetSuggestMerge) {
  const std::string root = TmpDir("cmp-shards");
  WriteRun(root + "/shards/0-of-2", {Row("s", 1, 1, "")}, "fpe");
  WriteRun(root + "/shards/1-of-2", {Row("s", 2, 1, "")}, "fpe");
  auto run = LoadRunFolder(root);
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().message(), root +
                                        " is not a batchnav run: it holds the shards of a sharded run (shards/0-of-2, "
                                        "...) but not their merge; `batchnav merge " +
                                        root +
                                        "` merges them into one run there (a run folder holds the summary.json and "
                                        "episodes.jsonl that `batchnav eval` writes)");
  // Once merged (summary.json and episodes.jsonl beside shards/) it is a run.
  WriteRun(root, {Row("s", 1, 1, ""), Row("s", 2, 1, "")}, "fpe");
  EXPECT_TRUE(LoadRunFolder(root).ok());
}

TEST(Compare, RunsWithPrivilegedInformationAreFlagged) {
  const std::string root = TmpDir("cmp-privileged");
  const std::string a = WriteRun(root + "/fpe", {Row("s", 1, 1, ""), Row("s", 2, 0, "timeout")}, "fpe");
  const std::string gt = root + "/gt";
  std::filesystem::create_directories(gt);
  std::ofstream(gt + "/episodes.jsonl") << EpisodeRowToJson(Row("s", 1, 1, "")) << "\n"
                                        << EpisodeRowToJson(Row("s", 2, 1, "")) << "\n";
  RunRecord record;
  record.method = "instructnav_gt";
  record.privileged_controller = true;
  std::ofstream(gt + "/summary.json") << SummaryJson(Summarize({Row("s", 1, 1, ""), Row("s", 2, 1, "")}, 1), record);
  auto runs = LoadRunFolders({a, gt});
  ASSERT_TRUE(runs.ok());
  auto c = CompareRuns(*runs, {});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->privileged, (std::vector<bool>{false, true}));
  const std::string md = ComparisonToMarkdown(*c);
  EXPECT_NE(md.find("Privileged information: gt used the ground-truth navmesh follower"), std::string::npos) << md;
  EXPECT_NE(md.find("| gt (GT follower) | instructnav_gt |"), std::string::npos) << md;
  EXPECT_EQ(md.find("fpe (GT follower)"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(ComparisonToJson(*c, *runs));
  EXPECT_EQ(j["runs"][1]["privileged_controller"], true);
  EXPECT_EQ(j["runs"][0]["privileged_controller"], false);
  // Without a privileged run there is no such line.
  auto plain = CompareRuns(*LoadRunFolders({a, a + "/"}), {});
  EXPECT_EQ(ComparisonToMarkdown(*plain).find("Privileged information"), std::string::npos);
}

TEST(Compare, CommandLine) {
  const auto dirs = TwoRuns(TmpDir("cmp-cli"));
  std::string out, err;
  EXPECT_EQ(RunCli("compare " + dirs[0] + " " + dirs[1], &out, &err), 0) << err;
  EXPECT_NE(out.find("Paired differences vs the baseline a"), std::string::npos) << out;
  EXPECT_EQ(RunCli("compare " + dirs[0] + " " + dirs[1] + " --baseline b --format json --seed 3", &out, &err), 0)
      << err;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["baseline"], "b");
  EXPECT_EQ(j["statistics"]["seed"], 3);
  EXPECT_EQ(RunCli("compare " + dirs[0] + " " + dirs[1] + " --format csv", &out, &err), 0) << err;
  EXPECT_EQ(out.rfind("section,category,run", 0), 0u);
  EXPECT_EQ(RunCli("compare " + dirs[0], &out, &err), 2);
  EXPECT_NE(err.find("give at least two run folders (or a study folder with two cells)"), std::string::npos) << err;
  EXPECT_EQ(RunCli("compare " + dirs[0] + " " + dirs[1] + " --baseline zzz", &out, &err), 2);
  EXPECT_NE(err.find("--baseline zzz is not one of the runs"), std::string::npos) << err;
  const std::string root = TmpDir("cmp-cli-none");
  const std::string a = WriteRun(root + "/a", {Row("s", 1, 1, "")}, ""),
                    b = WriteRun(root + "/b", {Row("u", 1, 1, "")}, "");
  EXPECT_EQ(RunCli("compare " + a + " " + b, &out, &err), 3);
  EXPECT_NE(err.find("share no episode"), std::string::npos) << err;
}

}  // namespace
}  // namespace bn
