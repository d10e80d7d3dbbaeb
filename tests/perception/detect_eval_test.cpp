// The detect stage end to end (RunEvaluation on the LLM tests' 2 x 4 houses, the in-process cooccurrence
// server): a detector with all-zero noise gives the GT rows byte for byte (apart from the noisy run's extra
// false_goal_registrations field) for every map-based policy; oracle and random ignore the detector; a noisy
// preset changes what the policies do, identically for threads 1 / batch 1 and threads 2 / batch 16; false
// positives on the goal category are counted as false goal registrations and false_detection_stop.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/eval/results.h"
#include "tests/common/llm_eval_fixture.h"

namespace bn {
namespace {

using testing::ComparableRows;
using testing::EpisodeRows;
using testing::RunLlmConfig;
using testing::SharedCooccurrenceServer;

std::string Tmp(const std::string& name) { return testing::ScratchDir("detect", name); }

// Rows as JSON lines without the timing fields and without false_goal_registrations (which only a run with
// a detector model writes).
std::vector<std::string> WithoutDetectorField(const std::string& path) {
  std::vector<std::string> out;
  for (EpisodeRow row : EpisodeRows(path)) {
    row.wall_s = 0;
    row.llm_wait_s = 0;
    row.false_goal_registrations.reset();
    out.push_back(EpisodeRowToJson(row));
  }
  return out;
}

Result<EvalResult> RunPolicy(const std::string& config, const std::string& out, int threads, int batch,
                             std::vector<std::string> overrides = {}) {
  return RunLlmConfig(config, out, threads, batch, SharedCooccurrenceServer().base_url(), std::move(overrides));
}

const std::vector<std::string> kPolicies = {"fpe", "shf", "lfg", "instructnav_gt"};

TEST(DetectStage, AllZeroNoiseGivesTheGtRows) {
  for (const std::string& policy : kPolicies) {
    auto gt = RunPolicy(policy, Tmp(policy + "-gt"), 2, 4);
    ASSERT_TRUE(gt.ok()) << policy << ": " << gt.status().ToString();
    auto noisy = RunPolicy(policy, Tmp(policy + "-zero"), 2, 4, {"perception.detector=noisy"});
    ASSERT_TRUE(noisy.ok()) << policy << ": " << noisy.status().ToString();
    EXPECT_EQ(WithoutDetectorField(noisy->episodes_path), ComparableRows(gt->episodes_path)) << policy;
    for (const EpisodeRow& r : EpisodeRows(noisy->episodes_path)) {
      if (r.error) continue;
      ASSERT_TRUE(r.false_goal_registrations.has_value()) << policy;
      EXPECT_EQ(*r.false_goal_registrations, 0) << policy;
    }
    for (const EpisodeRow& r : EpisodeRows(gt->episodes_path)) EXPECT_FALSE(r.false_goal_registrations.has_value());
  }
}

TEST(DetectStage, OracleAndRandomIgnoreTheDetector) {
  for (const std::string& policy : {std::string("oracle"), std::string("random")}) {
    auto gt = RunPolicy(policy, Tmp(policy + "-gt"), 2, 4);
    auto noisy = RunPolicy(policy, Tmp(policy + "-glee"), 2, 4,
                           {"perception.detector=noisy", "perception.max_recall=0.2", "perception.frame_dropout=0.5"});
    ASSERT_TRUE(gt.ok() && noisy.ok()) << policy;
    EXPECT_EQ(ComparableRows(noisy->episodes_path), ComparableRows(gt->episodes_path)) << policy;
  }
}

// The glee_like preset's keys as overrides (the same numbers as configs/perception/glee_like.yaml).
std::vector<std::string> GleeLike() {
  auto c = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/perception/glee_like.yaml");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  std::vector<std::string> out;
  if (!c.ok()) return out;
  const ConfigSchema schema = DefaultSchema();
  for (const ConfigKey& key : schema.keys()) {
    if (key.path.rfind("perception.", 0) != 0 || c->Origin(key.path) == "default") continue;
    if (key.type == ConfigType::kStringList) {
      std::string list = "[";
      for (const std::string& e : c->get<std::vector<std::string>>(key.path))
        list += (list.size() > 1 ? ", \"" : "\"") + e + "\"";
      out.push_back(key.path + "=" + list + "]");
    } else {
      out.push_back(key.path + "=" + c->ValueText(key.path));
    }
  }
  return out;
}

TEST(DetectStage, NoisyPresetIsDeterministicAcrossThreadsAndBatch) {
  const std::vector<std::string> glee = GleeLike();
  ASSERT_FALSE(glee.empty());
  for (const std::string& policy : {std::string("fpe"), std::string("shf")}) {
    auto a = RunPolicy(policy, Tmp(policy + "-glee-a"), 1, 1, glee);
    ASSERT_TRUE(a.ok()) << policy << ": " << a.status().ToString();
    auto b = RunPolicy(policy, Tmp(policy + "-glee-b"), 2, 16, glee);
    ASSERT_TRUE(b.ok()) << policy << ": " << b.status().ToString();
    EXPECT_EQ(ComparableRows(a->episodes_path), ComparableRows(b->episodes_path)) << policy;
    // And it is not the GT run: the policies saw other frames.
    auto gt = RunPolicy(policy, Tmp(policy + "-glee-gt"), 2, 4);
    ASSERT_TRUE(gt.ok());
    EXPECT_NE(WithoutDetectorField(a->episodes_path), ComparableRows(gt->episodes_path)) << policy;
  }
}

// Walls and floors labelled as the goal category in most frames: FPE registers false goals, and stops at them.
TEST(DetectStage, FalsePositivesOnTheGoalAreCounted) {
  auto noisy = RunPolicy("fpe", Tmp("fpe-fp"), 2, 4,
                         {"perception.detector=noisy", "perception.fp_surface_rate=0.6",
                          "perception.fp_persistence=0.5", "perception.fp_min_area_px=200",
                          "perception.confusion=[\"*: bed=1, chair=1, plant=1, sofa=1, toilet=1, tv_monitor=1\"]"});
  ASSERT_TRUE(noisy.ok()) << noisy.status().ToString();
  int64_t registrations = 0, false_stops = 0, episodes = 0;
  for (const EpisodeRow& r : EpisodeRows(noisy->episodes_path)) {
    if (r.error) continue;
    ++episodes;
    ASSERT_TRUE(r.false_goal_registrations.has_value());
    registrations += *r.false_goal_registrations;
    false_stops += r.failure_cause == "false_detection_stop";
    // A false-detection stop needs a false registration first.
    if (r.failure_cause == "false_detection_stop") {
      EXPECT_GT(*r.false_goal_registrations, 0) << r.episode_id;
    }
  }
  EXPECT_GT(episodes, 0);
  EXPECT_GT(registrations, 0);
  EXPECT_GT(false_stops, 0);
}

}  // namespace
}  // namespace bn
