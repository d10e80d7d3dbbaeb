// What `eval --profile` and `bench pipeline` report besides the results: seconds per stage, and the run's
// process CPU seconds with agent-steps per CPU-second next to the wall-clock rate (no timing is asserted,
// only that the numbers are there and agree with each other).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "src/eval/pipeline_bench.h"
#include "tests/eval/eval_fixture.h"

namespace bn {
namespace {

using testing::SmallDataset;
using testing::TmpDir;

Result<EvalOptions> SmallOptions(const std::string& config_file) {
  auto config = LoadConfig(std::string(BN_SOURCE_DIR) + "/" + config_file,
                           {"dataset.path=" + SmallDataset(), "camera.width=64", "camera.height=48"});
  if (!config.ok()) return config.status();
  return EvalOptionsFromConfig(*config);
}

TEST(Profile, EvalProfileHasStagesAndCpuRates) {
  auto options = SmallOptions("configs/fpe.yaml");
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  options->out_dir = TmpDir("profile");
  options->max_episodes = 4;
  options->batch = 2;
  options->threads = 2;
  options->progress = false;
  options->profile = true;
  auto r = RunEvaluation(*options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const auto p = nlohmann::json::parse(r->profile_json);
  for (const char* key :
       {"scene_load_s", "reset_s", "act_s", "move_s", "sense_s", "map_s", "plan_s", "score_s", "io_s", "llm_wait_s",
        "compute_s", "cpu_s", "scene_load_cpu_s", "agent_steps_per_s", "agent_steps_per_cpu_s"}) {
    ASSERT_TRUE(p.contains(key)) << key << " in " << r->profile_json;
  }
  EXPECT_GT(p["sense_s"].get<double>(), 0.0);
  EXPECT_GT(p["map_s"].get<double>(), 0.0);
  EXPECT_GT(p["plan_s"].get<double>(), 0.0);
  EXPECT_GT(r->cpu_s, 0.0);
  EXPECT_DOUBLE_EQ(p["cpu_s"].get<double>(), r->cpu_s);
  EXPECT_GT(r->scene_load_cpu_s, 0.0);  // two houses loaded
  EXPECT_LT(r->scene_load_cpu_s, r->cpu_s);
  EXPECT_DOUBLE_EQ(p["agent_steps_per_cpu_s"].get<double>(),
                   static_cast<double>(r->summary.agent_steps) / (r->cpu_s - r->scene_load_cpu_s));
  EXPECT_DOUBLE_EQ(p["agent_steps_per_s"].get<double>(),
                   static_cast<double>(r->summary.agent_steps) / (r->summary.wall_s - r->scene_load_s));
  // Per-stage process CPU seconds: present for every stage, and the stages that do work used some.
  for (const char* key : {"act_cpu_s", "move_cpu_s", "sense_cpu_s", "map_cpu_s", "plan_cpu_s", "score_cpu_s"}) {
    ASSERT_TRUE(p.contains(key)) << key << " in " << r->profile_json;
    EXPECT_GE(p[key].get<double>(), 0.0) << key;
  }
  EXPECT_GT(p["sense_cpu_s"].get<double>(), 0.0);
  EXPECT_GT(p["map_cpu_s"].get<double>(), 0.0);
  EXPECT_LE(p["map_cpu_s"].get<double>(), r->cpu_s);
  EXPECT_TRUE(p.contains("policy") && p["policy"].contains("episode_bytes_max")) << r->profile_json;
  EXPECT_NE(r->table.find("agent-steps per CPU-second"), std::string::npos) << r->table;
}

TEST(Profile, PipelineBenchReportsCpuSecondsPerMode) {
  auto options = SmallOptions("configs/oracle.yaml");
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  options->batch = 2;
  options->threads = 1;
  auto lines = RunPipelineBench(*options, 0.5);
  ASSERT_TRUE(lines.ok()) << lines.status().ToString();
  ASSERT_EQ(lines->size(), 2u);
  EXPECT_EQ((*lines)[0].mode, "full");
  EXPECT_EQ((*lines)[1].mode, "sensor_only");
  for (const PipelineBenchLine& line : *lines) {
    EXPECT_GT(line.agent_steps, 0) << line.mode;
    EXPECT_GT(line.cpu_seconds, 0.0) << line.mode;
    EXPECT_DOUBLE_EQ(line.agent_steps_per_cpu_s, static_cast<double>(line.agent_steps) / line.cpu_seconds);
    const auto j = nlohmann::json::parse(line.ToJson());
    EXPECT_EQ(j["mode"], line.mode);
    EXPECT_DOUBLE_EQ(j["cpu_seconds"].get<double>(), line.cpu_seconds);
    EXPECT_DOUBLE_EQ(j["agent_steps_per_cpu_s"].get<double>(), line.agent_steps_per_cpu_s);
    EXPECT_DOUBLE_EQ(j["agent_steps_per_s"].get<double>(), line.agent_steps_per_s);
  }
}

}  // namespace
}  // namespace bn
