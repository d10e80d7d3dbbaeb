// --save-vis end to end through RunEvaluation on a generated 2-house dataset: the first N episodes in file
// order (and only they) get a folder with episode.png and one plan_NNN.png per plan the row counts; the
// pictures do not depend on threads or batch size; with 0 nothing is written; and episodes.jsonl is the same
// with vis on and off apart from wall_s. Policies without a map (oracle) get episode.png only.
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/eval/config.h"
#include "src/eval/episode_vis.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/results.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/episode_source.h"
#include "src/sim/policy.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

std::string TmpDir(const std::string& name) { return bn::testing::ScratchDir("vis", name); }

const std::string& Dataset() {
  static const std::string path = bn::testing::CachedHouseDataset(2, 10, 1);
  return path;
}

Result<EvalOptions> Options(const std::string& config_name, const std::string& out_dir, int threads, int batch,
                            int64_t episodes, int64_t save_vis) {
  BN_ASSIGN_OR_RETURN(ConfigTree config,
                      LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/" + config_name + ".yaml",
                                 {"dataset.path=" + Dataset(), "camera.width=160", "camera.height=120"}));
  BN_ASSIGN_OR_RETURN(EvalOptions options, EvalOptionsFromConfig(config));
  options.out_dir = out_dir;
  options.threads = threads;
  options.batch = batch;
  options.max_episodes = episodes;
  options.progress = false;
  options.save_vis = save_vis;
  return options;
}

Result<EvalResult> RunVis(const std::string& config_name, const std::string& out_dir, int threads, int batch,
                          int64_t episodes, int64_t save_vis) {
  BN_ASSIGN_OR_RETURN(EvalOptions options, Options(config_name, out_dir, threads, batch, episodes, save_vis));
  return RunEvaluation(options);
}

// The folder names of the first n episodes in file order.
std::vector<std::string> FirstFolders(size_t n) {
  auto options = Options("fpe", TmpDir("order"), 1, 1, -1, 0);
  EXPECT_TRUE(options.ok());
  auto dataset = LoadDataset(options->split_file);
  EXPECT_TRUE(dataset.ok());
  auto episodes = BuildRunEpisodes(*dataset, options->scenes_dir, static_cast<int64_t>(n));
  EXPECT_TRUE(episodes.ok());
  std::vector<std::string> names;
  for (const RunEpisode& e : *episodes) names.push_back(VisFolderName(e.spec.scene_id, e.spec.episode_id));
  return names;
}

std::set<std::string> Subfolders(const std::string& dir) {
  std::set<std::string> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory()) out.insert(entry.path().filename().string());
  }
  return out;
}

std::set<std::string> Files(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& entry : fs::directory_iterator(dir)) out.insert(entry.path().filename().string());
  return out;
}

// Rows by folder name.
std::map<std::string, EpisodeRow> RowsByFolder(const std::string& episodes_path) {
  std::map<std::string, EpisodeRow> rows;
  for (const std::string& line : bn::testing::ReadLines(episodes_path)) {
    auto row = EpisodeRowFromJson(line);
    EXPECT_TRUE(row.ok()) << line;
    if (row.ok()) rows[VisFolderName(row->scene_id, row->episode_id)] = *row;
  }
  return rows;
}

constexpr int64_t kEpisodes = 4;
constexpr int64_t kSaveVis = 2;

// FPE, 4 episodes, vis for the first 2; 2 threads and 3 slots, so episodes with and without vis share steps.
const EvalResult& VisRun() {
  static const EvalResult result = [] {
    auto r = RunVis("fpe", TmpDir("fpe-vis-t2-b3"), 2, 3, kEpisodes, kSaveVis);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : EvalResult{};
  }();
  return result;
}

std::string OutDir(const EvalResult& r) { return fs::path(r.episodes_path).parent_path().string(); }

TEST(VisEval, TheFirstNEpisodesGetEpisodePngAndOnePngPerPlan) {
  const EvalResult& run = VisRun();
  ASSERT_EQ(run.summary.episodes, kEpisodes);
  const std::string vis = OutDir(run) + "/vis";
  const std::vector<std::string> first = FirstFolders(kSaveVis);
  ASSERT_EQ(first.size(), static_cast<size_t>(kSaveVis));
  EXPECT_EQ(Subfolders(vis), std::set<std::string>(first.begin(), first.end()));

  const auto rows = RowsByFolder(run.episodes_path);
  int64_t plans_total = 0;
  for (const std::string& name : first) {
    const std::string dir = vis + "/" + name;
    ASSERT_TRUE(rows.count(name)) << name;
    const EpisodeRow& row = rows.at(name);
    std::set<std::string> expected = {"episode.png"};
    for (int64_t p = 0; p < row.plans; ++p) {
      char file[32];
      std::snprintf(file, sizeof(file), "plan_%03lld.png", static_cast<long long>(p));
      expected.insert(file);
    }
    EXPECT_EQ(Files(dir), expected) << name << ": plans in the row " << row.plans;
    plans_total += row.plans;
    const cv::Mat episode = cv::imread(dir + "/episode.png", cv::IMREAD_COLOR);
    ASSERT_FALSE(episode.empty()) << dir;
    EXPECT_GE(episode.cols, 640);
    EXPECT_GT(episode.rows, kVisTitleRows);
    if (row.plans > 0) {
      const cv::Mat plan = cv::imread(dir + "/plan_000.png", cv::IMREAD_COLOR);
      ASSERT_FALSE(plan.empty());
      EXPECT_GT(plan.cols, episode.cols);  // two panels of the map that episode.png shows once
    }
    if (row.plans > 1) {
      const cv::Mat a = cv::imread(dir + "/plan_000.png", cv::IMREAD_COLOR);
      const cv::Mat b = cv::imread(dir + "/plan_001.png", cv::IMREAD_COLOR);
      EXPECT_EQ(a.size(), b.size()) << "the plan images of one episode share the map's grid";
    }
  }
  EXPECT_GT(plans_total, 0) << "the test needs episodes that plan";
}

TEST(VisEval, OffWritesNoVisFolderAndTheSameRows) {
  const EvalResult& on = VisRun();
  auto off = RunVis("fpe", TmpDir("fpe-novis-t2-b3"), 2, 3, kEpisodes, 0);
  ASSERT_TRUE(off.ok()) << off.status().ToString();
  EXPECT_FALSE(fs::exists(OutDir(*off) + "/vis"));
  const auto a = bn::testing::ComparableLines(on.episodes_path), b = bn::testing::ComparableLines(off->episodes_path);
  EXPECT_EQ(a.size(), static_cast<size_t>(kEpisodes));
  EXPECT_EQ(a, b);
}

TEST(VisEval, ThePicturesDoNotDependOnThreadsOrBatch) {
  const EvalResult& t2b3 = VisRun();
  auto t1b1 = RunVis("fpe", TmpDir("fpe-vis-t1-b1"), 1, 1, kEpisodes, kSaveVis);
  ASSERT_TRUE(t1b1.ok()) << t1b1.status().ToString();
  const std::string a = OutDir(t2b3) + "/vis", b = OutDir(*t1b1) + "/vis";
  ASSERT_EQ(Subfolders(a), Subfolders(b));
  for (const std::string& name : Subfolders(a)) {
    ASSERT_EQ(Files(a + "/" + name), Files(b + "/" + name)) << name;
    for (const std::string& file : Files(a + "/" + name)) {
      const std::string in_a = a + "/" + name + "/" + file, in_b = b + "/" + name + "/" + file;
      EXPECT_TRUE(bn::testing::FileText(in_a) == bn::testing::FileText(in_b)) << name << "/" << file;
    }
  }
}

TEST(VisEval, APolicyWithoutAMapGetsEpisodePngOnly) {
  auto oracle = RunVis("oracle", TmpDir("oracle-vis"), 2, 2, 3, 1);
  ASSERT_TRUE(oracle.ok()) << oracle.status().ToString();
  const std::string vis = OutDir(*oracle) + "/vis";
  const std::vector<std::string> first = FirstFolders(1);
  EXPECT_EQ(Subfolders(vis), std::set<std::string>(first.begin(), first.end()));
  EXPECT_EQ(Files(vis + "/" + first[0]), std::set<std::string>{"episode.png"});
  EXPECT_FALSE(cv::imread(vis + "/" + first[0] + "/episode.png", cv::IMREAD_COLOR).empty());
}

TEST(VisEval, MoreThanTheEpisodesIsAllOfThem) {
  auto oracle = RunVis("oracle", TmpDir("oracle-vis-all"), 1, 2, 2, 50);
  ASSERT_TRUE(oracle.ok()) << oracle.status().ToString();
  const std::vector<std::string> first = FirstFolders(2);
  EXPECT_EQ(Subfolders(OutDir(*oracle) + "/vis"), std::set<std::string>(first.begin(), first.end()));
}

TEST(VisEval, ANegativeCountIsAnError) {
  auto r = RunVis("oracle", TmpDir("oracle-vis-neg"), 1, 1, 1, -1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("--save-vis"), std::string::npos) << r.status().message();
}

TEST(VisEval, AnUnwritableVisFolderWarnsAndTheRunCompletes) {
  // A run that crashed before its first episode finished, then something put a file where vis/ goes; the
  // resumed run (a fresh one would refuse the non-empty folder) keeps going without pictures.
  const std::string out = TmpDir("oracle-vis-blocked");
  auto first = Options("oracle", out, 1, 2, 2, 0);
  ASSERT_TRUE(first.ok());
  first->out_dir = out;
  ASSERT_TRUE(RunEvaluation(*first).ok());
  std::ofstream(out + "/episodes.jsonl", std::ios::trunc).flush();
  std::ofstream(out + "/vis") << "a file where the vis folder would go";
  auto options = Options("oracle", out, 1, 2, 2, 2);
  ASSERT_TRUE(options.ok());
  options->out_dir = out;
  options->resume = true;
  ::testing::internal::CaptureStderr();
  auto r = RunEvaluation(*options);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->summary.episodes, 2);
  EXPECT_TRUE(fs::is_regular_file(out + "/vis"));
  // One warning naming the folder, one summary line at the end.
  EXPECT_NE(err.find("cannot create folder " + out + "/vis/"), std::string::npos) << err;
  EXPECT_EQ(err.find("cannot create folder"), err.rfind("cannot create folder")) << err;
  EXPECT_NE(err.find("2 image(s) or folder(s)"), std::string::npos) << err;
}

TEST(VisEval, TheCliFlagWritesTheFolder) {
  const std::string out = TmpDir("cli");
  const std::string cmd = std::string(BN_BATCHNAV_BIN) + " eval --config " + BN_SOURCE_DIR +
                          "/configs/oracle.yaml --set dataset.path=" + Dataset() +
                          " --set camera.width=160 --set camera.height=120 --episodes 2 --threads 1 --batch 1 --quiet"
                          " --save-vis 1 --out " +
                          out + " > " + out + ".stdout.txt 2>&1";  // beside: --out must start empty
  ASSERT_EQ(std::system(cmd.c_str()), 0) << bn::testing::FileText(out + ".stdout.txt");
  const std::vector<std::string> first = FirstFolders(1);
  EXPECT_EQ(Subfolders(out + "/vis"), std::set<std::string>(first.begin(), first.end()));
  const std::string bad = std::string(BN_BATCHNAV_BIN) + " eval --config " + BN_SOURCE_DIR +
                          "/configs/oracle.yaml --save-vis -3 --out " + out + "/bad > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

// Moves forward and records which observer each slot was given.
class SpyPolicy final : public Policy, public PlanObservable {
 public:
  explicit SpyPolicy(int slots) : observers(static_cast<size_t>(slots), nullptr) {}
  std::string name() const override { return "spy"; }
  bool privileged() const override { return false; }
  void Reset(int, const BatchSimulator&) override {}
  void Act(const BatchSimulator& sim, Action* actions) override {
    for (int s = 0; s < sim.num_slots(); ++s) actions[s] = Action::kMoveForward;
  }
  PolicyEpisodeStats Stats(int) const override { return {}; }
  void SetPlanObserver(int slot, PlanObserver* observer) override { observers[static_cast<size_t>(slot)] = observer; }
  const FpeEpisodeMap* EpisodeMapOf(int) const override { return nullptr; }
  std::vector<PlanObserver*> observers;
};

// EvalVis on its own: only the episodes below N get a recorder, positions are recorded once per step taken,
// and Close draws the episodes still running (a time limit) and detaches every recorder.
TEST(VisEvalPlumbing, AttachesTheFirstNRecordsStepsAndClosesUnfinishedEpisodes) {
  auto options = Options("oracle", TmpDir("plumbing-order"), 1, 2, 2, 1);
  ASSERT_TRUE(options.ok());
  auto dataset = LoadDataset(options->split_file);
  ASSERT_TRUE(dataset.ok());
  auto episodes = BuildRunEpisodes(*dataset, options->scenes_dir, 2);
  ASSERT_TRUE(episodes.ok());
  ASSERT_EQ(episodes->size(), 2u);
  ScenePool pool(options->navmesh);
  auto sim = BatchSimulator::Create(options->sim, 2);
  ASSERT_TRUE(sim.ok());
  std::vector<const EpisodeSpec*> specs;
  std::vector<const SceneResources*> scenes;
  for (const RunEpisode& e : *episodes) {
    auto scene = pool.Acquire(e.spec.scene_id, e.scene_path);
    ASSERT_TRUE(scene.ok()) << scene.status().ToString();
    specs.push_back(&e.spec);
    scenes.push_back(*scene);
  }
  for (const Status& st : (*sim)->Reset({0, 1}, specs, scenes)) ASSERT_TRUE(st.ok()) << st.ToString();

  const std::string out = TmpDir("plumbing");
  SpyPolicy policy(2);
  EvalVis vis(out, /*first_n=*/1, 2);
  ASSERT_TRUE(vis.enabled());
  vis.OnEpisodeStart(0, 0, **sim, &policy);
  vis.OnEpisodeStart(1, 1, **sim, &policy);
  ASSERT_NE(policy.observers[0], nullptr);
  EXPECT_EQ(policy.observers[1], nullptr);
  auto* recorder = dynamic_cast<EpisodeVisRecorder*>(policy.observers[0]);
  ASSERT_NE(recorder, nullptr);
  EXPECT_EQ(recorder->trajectory().size(), 1u);  // the start

  std::vector<Action> actions(2);
  for (int step = 0; step < 3; ++step) {
    policy.Act(**sim, actions.data());
    (*sim)->Move(actions.data());
    vis.OnStep(**sim);
    vis.OnStep(**sim);  // a second call without a step adds nothing
    (*sim)->Sense();
    (*sim)->Score();
  }
  EXPECT_EQ(recorder->trajectory().size(), 4u);
  EXPECT_EQ(recorder->trajectory().back(), (*sim)->batch().position[0]);

  vis.Close(**sim, &policy);
  EXPECT_EQ(policy.observers[0], nullptr);
  const std::string folder = out + "/vis/" + VisFolderName(specs[0]->scene_id, specs[0]->episode_id);
  EXPECT_EQ(Files(folder), std::set<std::string>{"episode.png"});
  EXPECT_EQ(Subfolders(out + "/vis").size(), 1u);
  EXPECT_EQ(vis.sink().files(), 1);
  EXPECT_EQ(vis.sink().failures(), 0);
}

TEST(VisEvalPlumbing, OffDoesNothing) {
  const std::string out = TmpDir("plumbing-off");
  EvalVis vis(out, 0, 2);
  EXPECT_FALSE(vis.enabled());
  EXPECT_FALSE(fs::exists(out + "/vis"));
}

}  // namespace
}  // namespace bn
