// `batchnav study`: spec errors name file, line and key; cells are the arms x levels grid with the layered
// configs; a 2x2 study end to end (tables, paired tests, main effects and the interaction checked against
// the cells' own rows); SIGKILL mid-run and --resume (every cell complete, no episode run twice); a cell whose
// config changed and an existing study without --resume are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "src/eval/results.h"
#include "src/eval/study.h"
#include "src/eval/study_report.h"
#include "tests/common/test_datasets.h"
#include "tests/common/text_file.h"

namespace bn {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Tmp(const std::string& name) { return testing::ScratchDir("study", name); }

using testing::WriteTextFile;

std::string Repo(const std::string& rel) { return std::string(BN_SOURCE_DIR) + "/" + rel; }

// 2 houses x 10 episodes; cells take the first 3 of each scene at 160 x 120.
const std::string& Dataset() {
  static const std::string path = testing::CachedHouseDataset(2, 10, 7);
  return path;
}

std::string Common() {
  return "set: [dataset.path=" + Dataset() +
         ", camera.width=160, camera.height=120]\n"
         "dataset: {episodes_per_scene: 3}\n";
}

// oracle / random x max_steps 500 / 40: a 2x2 whose cells finish in a second.
std::string TwoByTwo() {
  return "name: two_by_two\n" + Common() +
         "arms:\n"
         "  - {name: oracle, config: " +
         Repo("configs/oracle.yaml") +
         "}\n"
         "  - {name: random, config: " +
         Repo("configs/random.yaml") +
         "}\n"
         "factors:\n"
         "  steps:\n"
         "    - {name: long, set: [sim.max_steps=500]}\n"
         "    - {name: short, set: [sim.max_steps=40]}\n"
         "baseline: oracle\n"
         "statistics: {resamples: 500, permutations: 2000}\n";
}

std::string ErrorOf(const std::string& spec_text) {
  const std::string dir = Tmp("spec-errors");
  auto spec = LoadStudySpec(WriteTextFile(dir, "bad.yaml", spec_text));
  EXPECT_FALSE(spec.ok());
  return spec.ok() ? "" : spec.status().message();
}

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(StudySpec, BadSpecsNameFileLineAndKey) {
  const std::string arm = "  - {name: fpe, config: " + Repo("configs/fpe.yaml") + "}\n";
  std::string m = ErrorOf("arms:\n  - {name: fpe, confg: x.yaml}\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "bad.yaml:2: unknown key 'arms[0].confg'")) << m;
  m = ErrorOf("arms:\n" + arm + "factors:\n  perception: []\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "bad.yaml:4: factors.perception: expected a non-empty list of levels")) << m;
  m = ErrorOf("arms:\n" + arm + "baseline: shf\n");
  EXPECT_TRUE(Has(m, "bad.yaml:3: baseline: 'shf' is not one of the arms (fpe)")) << m;
  m = ErrorOf("arms:\n  - {name: fpe, config: nowhere.yaml}\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "bad.yaml:2: arms[0].config: config file")) << m;
  EXPECT_TRUE(Has(m, "nowhere.yaml not found")) << m;
  m = ErrorOf("arms:\n" + arm + arm + "baseline: fpe\n");
  EXPECT_TRUE(Has(m, "arms[1].name: arm 'fpe' is named twice")) << m;
  m = ErrorOf("arms:\n" + arm + "factors:\n  perception: [gt, glee]\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "factors.perception[1]: level 'glee' names no preset (configs/perception/glee.yaml not found)"))
      << m;
  m = ErrorOf("arms:\n" + arm + "baseline: fpe\nmethods: 3\n");
  EXPECT_TRUE(Has(m, "bad.yaml:4: unknown key 'methods'")) << m;
  m = ErrorOf("arms:\n  - {name: a__b, config: " + Repo("configs/fpe.yaml") + "}\nbaseline: a__b\n");
  EXPECT_TRUE(Has(m, "must not contain '__'")) << m;
  m = ErrorOf("arms: []\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "arms: expected a non-empty list")) << m;
  m = ErrorOf("arms:\n" + arm + "statistics: {confidence: 1.5}\nbaseline: fpe\n");
  EXPECT_TRUE(Has(m, "statistics.confidence: must be in (0")) << m;
}

TEST(StudySpec, CellsAreTheGridWithLayeredConfigs) {
  const std::string dir = Tmp("cells");
  const std::string path = WriteTextFile(dir, "grid.yaml",
                                         "set: [sim.max_steps=300]\n"
                                         "dataset: {episodes_per_scene: 10, episodes: 50}\n"
                                         "arms:\n"
                                         "  - {name: fpe, config: " +
                                             Repo("configs/fpe.yaml") +
                                             "}\n"
                                             "  - {name: shf_k1, config: " +
                                             Repo("configs/shf.yaml") +
                                             ", set: [policy.k=1, sim.max_steps=200]}\n"
                                             "factors:\n"
                                             "  perception: [gt, glee_like]\n"
                                             "  steps:\n"
                                             "    - {name: s100, set: [sim.max_steps=100]}\n"
                                             "    - {name: default, set: [eval.batch=8]}\n"
                                             "baseline: fpe\n");
  auto spec = LoadStudySpec(path);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->name, "grid");
  EXPECT_EQ(spec->episodes, 50);
  auto cells = BuildStudyCells(*spec);
  ASSERT_TRUE(cells.ok()) << cells.status().ToString();
  ASSERT_EQ(cells->size(), 8u);
  const std::vector<std::string> names = {
      "fpe__gt__s100",    "fpe__gt__default",    "fpe__glee_like__s100",    "fpe__glee_like__default",
      "shf_k1__gt__s100", "shf_k1__gt__default", "shf_k1__glee_like__s100", "shf_k1__glee_like__default"};
  for (size_t i = 0; i < cells->size(); ++i) {
    EXPECT_EQ((*cells)[i].name, names[i]);
    EXPECT_EQ(StudyCellIndex(*spec, (*cells)[i].arm, (*cells)[i].levels), i);
    EXPECT_EQ((*cells)[i].config.get<int64_t>("dataset.episodes_per_scene"), 10);
  }
  const auto& c = *cells;
  EXPECT_EQ(c[0].config.get<std::string>("policy.name"), "fpe");
  EXPECT_EQ(c[4].config.get<std::string>("policy.name"), "shf");
  EXPECT_EQ(c[4].config.get<int>("policy.k"), 1);
  EXPECT_EQ(c[0].config.get<std::string>("perception.detector"), "gt");
  EXPECT_EQ(c[2].config.get<std::string>("perception.detector"), "noisy");  // the level's preset file
  EXPECT_EQ(c[2].config.get<double>("perception.frame_dropout"), 0.1);
  // Overrides in order: the study's, the arm's, the levels'.
  EXPECT_EQ(c[0].config.get<int>("sim.max_steps"), 100);
  EXPECT_EQ(c[1].config.get<int>("sim.max_steps"), 300);
  EXPECT_EQ(c[5].config.get<int>("sim.max_steps"), 200);
  EXPECT_EQ(c[5].config.get<int>("eval.batch"), 8);
  // The command line's --set comes after everything the spec says, in every cell.
  StudySpec with_set = *spec;
  with_set.command_line_set = {"sim.max_steps=77", "dataset.episodes_per_scene=2"};
  auto overridden = BuildStudyCells(with_set);
  ASSERT_TRUE(overridden.ok()) << overridden.status().ToString();
  for (const StudyCell& cell : *overridden) {
    EXPECT_EQ(cell.config.get<int>("sim.max_steps"), 77) << cell.name;
    EXPECT_EQ(cell.config.get<int64_t>("dataset.episodes_per_scene"), 2) << cell.name;
  }
  with_set.command_line_set = {"sim.max_stepz=1"};
  auto bad = BuildStudyCells(with_set);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(Has(bad.status().message(), "max_stepz")) << bad.status().message();
}

// The cells' rows by episode key, for checking the report's contrasts by hand.
std::map<std::pair<std::string, std::string>, EpisodeRow> Rows(const std::string& dir) {
  std::map<std::pair<std::string, std::string>, EpisodeRow> out;
  for (const std::string& line : testing::ReadLines(dir + "/episodes.jsonl")) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (row.ok()) out[row->Key()] = *row;
  }
  return out;
}

TEST(Study, TwoByTwoEndToEnd) {
  const std::string dir = Tmp("2x2");
  StudyOptions options;
  options.spec_path = WriteTextFile(dir, "two_by_two.yaml", TwoByTwo());
  options.out_dir = dir + "/out";
  options.threads = 2;
  options.progress = false;
  auto result = RunStudy(options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->cells.size(), 4u);
  for (const StudyCellRun& c : result->cells) EXPECT_FALSE(c.skipped);
  std::ifstream in(result->json_path);
  const json j = json::parse(in);
  ASSERT_EQ(j["cells"].size(), 4u);
  const std::vector<std::string> cells = {"oracle__long", "oracle__short", "random__long", "random__short"};
  std::vector<std::map<std::pair<std::string, std::string>, EpisodeRow>> rows;
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(j["cells"][i]["cell"], cells[i]);
    EXPECT_EQ(j["cells"][i]["episodes"], 6);
    rows.push_back(Rows(options.out_dir + "/cells/" + cells[i]));
    EXPECT_EQ(rows.back().size(), 6u);
  }
  // Cell means with intervals that contain them; the baseline has no paired entry, the others do.
  const json& oracle = j["cells"][0];
  EXPECT_GE(oracle["success_rate"]["estimate"].get<double>(), 0.8);
  EXPECT_LE(oracle["success_rate"]["lo"].get<double>(), oracle["success_rate"]["estimate"].get<double>());
  EXPECT_TRUE(oracle["vs_baseline"].is_null());
  const json& random_long = j["cells"][2]["vs_baseline"];
  EXPECT_EQ(random_long["baseline"], "oracle__long");
  EXPECT_EQ(random_long["episodes"], 6);
  EXPECT_EQ(random_long["success_rate"]["test"], "mcnemar_exact");
  EXPECT_EQ(random_long["spl"]["test"], "sign_flip");
  // The oracle succeeds where random does not: exactly the McNemar count, p = 2 * 0.5^n.
  const int64_t only_oracle = random_long["success_rate"]["only_baseline"];
  EXPECT_EQ(random_long["success_rate"]["only_cell"], 0);
  EXPECT_NEAR(random_long["success_rate"]["p_value"].get<double>(), std::min(1.0, 2 * std::pow(0.5, only_oracle)),
              1e-12);

  // Effects against the cells' own rows: main(arm) = mean_e [(r_l - o_l) + (r_s - o_s)] / 2, main(steps) =
  // mean_e [(o_s - o_l) + (r_s - r_l)] / 2, interaction = mean_e [r_s - r_l - o_s + o_l].
  ASSERT_EQ(j["effects"].size(), 3u);
  double arm = 0, steps = 0, inter = 0;
  for (const auto& [key, o_l] : rows[0]) {
    const double ol = o_l.spl, os = rows[1].at(key).spl, rl = rows[2].at(key).spl, rs = rows[3].at(key).spl;
    arm += ((rl - ol) + (rs - os)) / 2;
    steps += ((os - ol) + (rs - rl)) / 2;
    inter += rs - rl - os + ol;
  }
  const json& e = j["effects"];
  EXPECT_EQ(e[0]["kind"], "main");
  EXPECT_EQ(e[0]["factors"][0], "arm");
  EXPECT_EQ(e[0]["levels"][0], "random");
  EXPECT_EQ(e[0]["references"][0], "oracle");
  EXPECT_NEAR(e[0]["spl"]["estimate"].get<double>(), arm / 6, 1e-12);
  EXPECT_EQ(e[1]["factors"][0], "steps");
  EXPECT_EQ(e[1]["levels"][0], "short");
  EXPECT_NEAR(e[1]["spl"]["estimate"].get<double>(), steps / 6, 1e-12);
  EXPECT_EQ(e[2]["kind"], "interaction");
  EXPECT_NEAR(e[2]["spl"]["estimate"].get<double>(), inter / 6, 1e-12);
  EXPECT_EQ(e[2]["cells"], 4);
  EXPECT_EQ(e[2]["episodes"], 6);
  // The markdown and csv carry every cell; per-category rows exist.
  EXPECT_TRUE(Has(result->table, "| random__short | oracle__short | 6 |")) << result->table;
  EXPECT_TRUE(Has(result->table, "interaction arm: random vs oracle × steps: short vs long")) << result->table;
  EXPECT_EQ(testing::ReadLines(result->csv_path).size(), 5u);
  EXPECT_FALSE(j["cells"][0]["categories"].empty());

  // Again without --resume: refused, nothing touched. With --resume: every cell skipped, the tables equal.
  const auto before = testing::ReadLines(options.out_dir + "/cells/oracle__long/episodes.jsonl");
  auto again = RunStudy(options);
  ASSERT_FALSE(again.ok());
  EXPECT_TRUE(Has(again.status().message(), "already holds a study: pass --resume")) << again.status().message();
  options.resume = true;
  auto resumed = RunStudy(options);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  for (const StudyCellRun& c : resumed->cells) EXPECT_TRUE(c.skipped);
  EXPECT_EQ(testing::ReadLines(options.out_dir + "/cells/oracle__long/episodes.jsonl"), before);
  std::ifstream in2(resumed->json_path);
  json j2 = json::parse(in2);
  json j1 = j;
  for (json* x : {&j1, &j2}) {
    x->erase("wall_s");
    x->erase("scene_load_s");
  }
  EXPECT_EQ(j2.dump(), j1.dump());

  // A changed cell config is refused with the cell and the key; nothing runs.
  const std::string changed = TwoByTwo().replace(TwoByTwo().find("sim.max_steps=40"), 16, "sim.max_steps=41");
  options.spec_path = WriteTextFile(dir, "two_by_two.yaml", changed);
  auto refused = RunStudy(options);
  ASSERT_FALSE(refused.ok());
  const std::string m = refused.status().message();
  EXPECT_TRUE(Has(m, "cell 'oracle__short' ran with another config: sim.max_steps: 40 -> 41")) << m;
  EXPECT_TRUE(Has(m, "cell 'random__short' ran with another config")) << m;
  EXPECT_FALSE(Has(m, "oracle__long")) << m;
  // So is a --set that changes the cells (the original spec again, with an override on the command line).
  options.spec_path = WriteTextFile(dir, "two_by_two.yaml", TwoByTwo());
  options.set = {"dataset.episodes_per_scene=2"};
  auto refused_set = RunStudy(options);
  ASSERT_FALSE(refused_set.ok());
  EXPECT_TRUE(Has(refused_set.status().message(),
                  "cell 'oracle__long' ran with another config: dataset.episodes_per_scene: 3 -> 2"))
      << refused_set.status().message();
}

// Kills `batchnav study` with SIGKILL while a later cell is half done, then resumes: every cell ends complete
// with each episode once, the finished cell's file is untouched and the half-done cell keeps its rows. The
// wait is by the clock, not by polls (a loaded CI machine can take minutes for the first cell).
TEST(Study, KilledStudyResumesWithoutRunningAnythingTwice) {
  const std::string dir = Tmp("kill");
  const std::string spec = WriteTextFile(dir, "kill.yaml",
                                         "name: kill\n"
                                         "set: [dataset.path=" +
                                             Dataset() +
                                             ", camera.width=160, camera.height=120]\n"
                                             "dataset: {episodes_per_scene: 5}\n"
                                             "arms:\n"
                                             "  - {name: oracle, config: " +
                                             Repo("configs/oracle.yaml") +
                                             "}\n"
                                             "  - {name: fpe, config: " +
                                             Repo("configs/fpe.yaml") +
                                             "}\n"
                                             "baseline: oracle\n"
                                             "statistics: {resamples: 200, permutations: 500}\n");
  const std::string out = dir + "/out";
  const std::string bin = BN_BATCHNAV_BIN;
  const std::string run = bin + " study --spec " + spec + " --out " + out + " --threads 1 --batch 1 --quiet";
  const std::string victim = out + "/cells/fpe/episodes.jsonl";
  const std::string killer =
      "( " + run +
      " > /dev/null 2>&1 & pid=$!; while [ $SECONDS -lt 500 ]; do "
      "n=$(cat " +
      victim +
      " 2>/dev/null | wc -l); [ \"$n\" -ge 2 ] && break; kill -0 $pid || break; sleep 0.05; done; "
      "kill -9 $pid; wait $pid 2>/dev/null ) ";
  ASSERT_GE(std::system(("bash -c '" + killer + "'").c_str()), 0);
  const auto oracle_before = testing::ReadLines(out + "/cells/oracle/episodes.jsonl");
  const auto fpe_before = testing::ReadLines(victim);
  ASSERT_EQ(oracle_before.size(), 10u);
  ASSERT_GE(fpe_before.size(), 2u);
  ASSERT_LT(fpe_before.size(), 10u) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(out + "/cells/fpe/summary.json"));
  ASSERT_EQ(std::system((run + " --resume > /dev/null 2>&1").c_str()), 0);
  EXPECT_EQ(testing::ReadLines(out + "/cells/oracle/episodes.jsonl"), oracle_before);
  const auto fpe_after = testing::ReadLines(victim);
  ASSERT_EQ(fpe_after.size(), 10u);
  std::set<std::string> keys;
  for (const std::string& line : fpe_after) {
    auto row = EpisodeRowFromJson(line);
    ASSERT_TRUE(row.ok()) << line;
    keys.insert(row->scene_id + "/" + row->episode_id);
  }
  EXPECT_EQ(keys.size(), 10u);
  // The complete lines written before the kill are still there, unchanged (a torn last one may have been
  // dropped and its episode run again).
  for (size_t i = 0; i + 1 < fpe_before.size(); ++i) EXPECT_EQ(fpe_after[i], fpe_before[i]) << i;
  EXPECT_TRUE(fs::exists(out + "/study.json"));
}

}  // namespace
}  // namespace bn
