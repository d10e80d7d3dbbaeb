// Golden rows: the episodes.jsonl rows of every built-in policy (FPE, SHF, LFG, InstructNav-GT, oracle, random)
// on a fixed small dataset, minus the timing fields wall_s and llm_wait_s, kept byte for byte in
// tests/golden/rows/<policy>.jsonl (sorted by scene and episode; paths under the build's test folder in error
// messages written as $BN_TEST_TMP). A refactor must leave them unchanged; any difference in any field of any
// row fails. Each policy runs twice through `RunEvaluation` (2 threads / 4 slots and 1 thread / 3 slots, which
// must agree with each other as well) and once through the Python façade's `BatchEnv` with the policy as its
// expert (the loop `expert_actions(); step()`), which must give the same rows.
//
// The dataset: the LLM tests' 2 generated houses x 4 episodes (tests/common/llm_eval_fixture.h, 160 x 120,
// at most 300 steps, the in-process cooccurrence server) plus three episodes that cannot run, one per error
// path (start off the navmesh, a scene file that does not exist, a category without goals).
//
// Regenerate ONLY on a commit whose rows are known to be right (e.g. the commit before a refactor, or after a
// change that is meant to change results, saying so in its message):
//     BN_REGENERATE_GOLDEN=1 build/bin/golden_rows_tests
// writes tests/golden/rows/*.jsonl and tests/golden/rows/platform.txt in the source tree.
//
// Floating-point results depend on the CPU and the compiler (-march=native, Embree's run-time ISA), so
// platform.txt records the compiler and instruction sets the rows were made with. On another platform the
// golden comparison is skipped with a message saying so (the run-vs-run comparisons still run); regenerate
// there from a known-good commit to use it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/eval/batch_env.h"
#include "src/eval/results.h"
#include "tests/common/eval_run.h"
#include "tests/common/llm_eval_fixture.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(BN_SOURCE_DIR) / "tests/golden/rows";

bool Regenerating() {
  const char* v = std::getenv("BN_REGENERATE_GOLDEN");
  return v && *v && std::string(v) != "0";
}

// The compiler and the instruction sets that decide floating-point results: the ones compiled in and the
// ones the CPU offers (Embree picks its kernels at run time).
std::string Platform() {
  std::string s = std::string("compiler ") + __VERSION__ + "; compiled";
#ifdef __AVX512F__
  s += " avx512f";
#endif
#ifdef __AVX2__
  s += " avx2";
#endif
#ifdef __FMA__
  s += " fma";
#endif
  s += "; cpu";
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::vector<std::string> flags;
    for (std::string w; words >> w;) flags.push_back(w);
    for (const char* f : {"avx512f", "avx2", "fma"}) {
      if (std::find(flags.begin(), flags.end(), f) != flags.end()) s += std::string(" ") + f;
    }
    break;
  }
  return s;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

// A row without its timing fields ("wall_s": ..., "llm_wait_s": ...), byte for byte otherwise.
std::string WithoutTiming(std::string line) {
  for (const char* key : {"\"wall_s\":", "\"llm_wait_s\":"}) {
    const size_t at = line.find(key);
    EXPECT_NE(at, std::string::npos) << key << " missing in " << line;
    if (at == std::string::npos) continue;
    const size_t end = line.find(',', at);
    EXPECT_NE(end, std::string::npos) << key << " is the last field of " << line;
    if (end == std::string::npos) continue;
    line.erase(at, end - at + 1);
  }
  return line;
}

// Error messages name files under the build's test folder: written as $BN_TEST_TMP so that the rows do not
// depend on where the tree is built.
std::string Relocated(std::string line) {
  const std::string tmp = BN_TEST_TMP, name = "$BN_TEST_TMP";
  for (size_t at = line.find(tmp); at != std::string::npos; at = line.find(tmp, at + name.size())) {
    line.replace(at, tmp.size(), name);
  }
  return line;
}

// Rows sorted (every row starts with scene_id, episode_id), one per line.
std::string Canonical(const std::vector<std::string>& rows) {
  std::vector<std::string> lines;
  for (const std::string& r : rows) lines.push_back(Relocated(WithoutTiming(r)));
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

// The LLM test dataset plus one episode per error path, written once per build of the generator (a private
// folder published into place, as CachedHouseDataset does).
const std::string& GoldenDataset() {
  static const std::string root = [] {
    const std::string source = bn::testing::LlmTestDataset();
    const fs::path dir = fs::path(BN_TEST_TMP) / "datasets" / "golden-rows-v1";
    if (bn::testing::FreshDataset(dir)) return dir.string();
    auto dataset = LoadDataset(source + "/episodes/val/val.json.gz");
    EXPECT_TRUE(dataset.ok()) << dataset.status().ToString();
    if (!dataset.ok() || dataset->episodes.size() < 3) return dir.string();
    Dataset d = std::move(*dataset);
    Episode off_navmesh = d.episodes[0];
    off_navmesh.start_position[0] += 1000.0;
    Episode missing_scene = d.episodes[1];
    const auto goals = d.goals_by_category.find(GoalsKey(missing_scene));
    EXPECT_NE(goals, d.goals_by_category.end());
    missing_scene.scene_id = "missing/missing.glb";
    if (goals != d.goals_by_category.end()) d.goals_by_category[GoalsKey(missing_scene)] = goals->second;
    Episode no_goals = d.episodes[2];
    no_goals.object_category = "unicorn";
    d.episodes.push_back(off_navmesh);
    d.episodes.push_back(missing_scene);
    d.episodes.push_back(no_goals);
    d.files.clear();
    const Status layout = AssignContentLayout(&d);
    EXPECT_TRUE(layout.ok()) << layout.ToString();
    const fs::path staging = fs::path(BN_TEST_TMP) / "datasets" / ("golden-rows-v1.tmp" + std::to_string(getpid()));
    fs::remove_all(staging);
    const Status saved = SaveDataset(d, (staging / "episodes/val/val.json.gz").string());
    EXPECT_TRUE(saved.ok()) << saved.ToString();
    bn::testing::PublishDataset(staging, dir);
    return dir.string();
  }();
  return root;
}

std::vector<std::string> Overrides() {
  return {"dataset.path=" + GoldenDataset(),
          "dataset.scenes_dir=" + bn::testing::LlmTestDataset() + "/scenes",
          "camera.width=" + std::to_string(bn::testing::kLlmTestWidth),
          "camera.height=" + std::to_string(bn::testing::kLlmTestHeight),
          "llm.base_url=" + bn::testing::SharedCooccurrenceServer().base_url(),
          "sim.max_steps=300"};
}

std::string ConfigPath(const std::string& policy) {
  return std::string(BN_SOURCE_DIR) + "/configs/" + policy + ".yaml";
}

// episodes.jsonl of one RunEvaluation, canonical.
std::string EvalRows(const std::string& policy, int threads, int batch) {
  const std::string out =
      bn::testing::ScratchDir("golden", policy + "-t" + std::to_string(threads) + "-b" + std::to_string(batch));
  auto result = bn::testing::RunEvalConfig(LoadConfig(ConfigPath(policy), Overrides()), out, threads, batch);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  if (!result.ok()) return "";
  return Canonical(bn::testing::ReadLines(result->episodes_path));
}

// One pass of BatchEnv driven by its expert, the rows it reports, canonical.
std::string EnvRows(const std::string& policy, int threads, int num_envs) {
  BatchEnvOptions o;
  o.config_path = ConfigPath(policy);
  o.overrides = Overrides();
  o.num_envs = num_envs;
  o.threads = threads;
  o.cycle = false;
  o.expert = true;
  auto env = BatchEnv::Create(o);
  EXPECT_TRUE(env.ok()) << env.status().ToString();
  if (!env.ok()) return "";
  BatchEnv& e = **env;
  std::vector<std::string> rows;
  auto collect = [&] {
    for (const FinishedEpisode& f : e.finished()) rows.push_back(EpisodeRowToJson(f.row));
    for (const EpisodeRow& r : e.errors()) rows.push_back(EpisodeRowToJson(r));
  };
  Status s = e.Reset();
  EXPECT_TRUE(s.ok()) << s.ToString();
  collect();
  std::vector<int32_t> actions(static_cast<size_t>(num_envs));
  for (int64_t step = 0; s.ok() && !e.exhausted(); ++step) {
    if (step > 1000000) {
      ADD_FAILURE() << "BatchEnv did not finish its pass";
      break;
    }
    s = e.ExpertAct(actions.data());
    if (s.ok()) s = e.Step(actions.data());
    EXPECT_TRUE(s.ok()) << s.ToString();
    collect();
  }
  return Canonical(rows);
}

void ExpectGoldenRows(const std::string& policy) {
  const std::string rows = EvalRows(policy, 2, 4);
  ASSERT_FALSE(rows.empty());
  // 8 episodes that run + 3 error rows.
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 11) << rows;
  EXPECT_EQ(EvalRows(policy, 1, 3), rows) << policy << ": 1 thread / 3 slots differ from 2 threads / 4 slots";
  EXPECT_EQ(EnvRows(policy, 2, 3), rows) << policy << ": BatchEnv with the expert differs from RunEvaluation";

  const fs::path golden = kGoldenDir / (policy + ".jsonl");
  const fs::path platform = kGoldenDir / "platform.txt";
  if (Regenerating()) {
    WriteText(golden, rows);
    WriteText(platform, Platform() + "\n");
    std::cout << "regenerated " << golden.string() << "\n";
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " missing: regenerate (see the top of this file)";
  const std::string recorded = bn::testing::FileText(platform.string());
  if (recorded != Platform() + "\n") {
    GTEST_SKIP() << "golden rows were recorded on [" << recorded << "], this build is [" << Platform()
                 << "]: floating-point results differ between platforms, so the golden comparison is skipped. "
                    "Regenerate on this platform from a known-good commit with BN_REGENERATE_GOLDEN=1.";
  }
  EXPECT_EQ(rows, bn::testing::FileText(golden.string())) << policy << ": rows differ from " << golden.string();
}

TEST(GoldenRows, Fpe) { ExpectGoldenRows("fpe"); }
TEST(GoldenRows, Shf) { ExpectGoldenRows("shf"); }
TEST(GoldenRows, Lfg) { ExpectGoldenRows("lfg"); }
TEST(GoldenRows, InstructNavGt) { ExpectGoldenRows("instructnav_gt"); }
TEST(GoldenRows, Oracle) { ExpectGoldenRows("oracle"); }
TEST(GoldenRows, Random) { ExpectGoldenRows("random"); }

// The comparison really looks at every field: one changed digit anywhere in a row is a difference.
TEST(GoldenRows, CanonicalFormDropsOnlyTiming) {
  const std::string a = R"({"scene_id":"s","episode_id":"1","spl":0.5,"llm_wait_s":0.25,"wall_s":1.5,"error":null})";
  const std::string b = R"({"scene_id":"s","episode_id":"1","spl":0.5,"llm_wait_s":9,"wall_s":2e-05,"error":null})";
  const std::string c =
      R"({"scene_id":"s","episode_id":"1","spl":0.50000001,"llm_wait_s":0.25,"wall_s":1.5,"error":null})";
  EXPECT_EQ(WithoutTiming(a), R"({"scene_id":"s","episode_id":"1","spl":0.5,"error":null})");
  EXPECT_EQ(Canonical({a}), Canonical({b}));
  EXPECT_NE(Canonical({a}), Canonical({c}));
  EXPECT_EQ(Canonical({c, a}), Canonical({a, c}));
  const std::string path = std::string(R"({"scene_id":"s","llm_wait_s":0,"wall_s":0,"error":")") + BN_TEST_TMP +
                           "/a: " + BN_TEST_TMP + "/a\"}";
  EXPECT_EQ(Canonical({path}), "{\"scene_id\":\"s\",\"error\":\"$BN_TEST_TMP/a: $BN_TEST_TMP/a\"}\n");
}

}  // namespace
}  // namespace bn
