// `batchnav slurm eval`'s plan without a cluster: the config and scripts it writes, and what a resubmission
// submits. (slurm_eval_test.sh runs the real thing.)
#include <gtest/gtest.h>

#include <filesystem>

#include "src/eval/run_manifest.h"
#include "src/eval/slurm_submit.h"
#include "tests/shard/shard_fixture.h"

namespace bn {
namespace {

namespace fs = std::filesystem;
using testing::ShardTmp;

const std::string& Dataset() {
  static const std::string path = testing::CachedHouseDataset(2, 10, 7);
  return path;
}

SlurmEvalOptions Options(const std::string& out, std::vector<std::string> extra = {}) {
  SlurmEvalOptions o;
  o.config_path = std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml";
  // A relative dataset path: the plan must make it absolute.
  o.overrides = {"dataset.path=" + fs::relative(Dataset()).string(), "camera.width=160", "camera.height=120"};
  o.overrides.insert(o.overrides.end(), extra.begin(), extra.end());
  o.shards = 3;
  o.out_dir = out;
  o.batchnav_path = BN_BATCHNAV_BIN;
  return o;
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(SlurmPlan, PlainScriptsWithAbsolutePathsAndTheResolvedConfig) {
  const std::string out = ShardTmp("plan");
  auto plan = PlanSlurmEval(Options(out));
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->out_dir, fs::absolute(out).lexically_normal().string());
  EXPECT_EQ(plan->shards_to_run, (std::vector<int>{0, 1, 2}));
  const std::string& eval = plan->eval_script;
  EXPECT_EQ(eval.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_TRUE(Has(eval, "#SBATCH --array=0-2\n")) << eval;
  EXPECT_TRUE(Has(eval, "#SBATCH --output=" + plan->out_dir + "/slurm/logs/eval-%A_%a.out\n")) << eval;
  EXPECT_TRUE(Has(eval, "exec " + fs::absolute(BN_BATCHNAV_BIN).lexically_normal().string() + " eval --config " +
                            plan->out_dir + "/config.yaml --out " + plan->out_dir +
                            " --shard \"${SLURM_ARRAY_TASK_ID}/3\" --resume --threads \"${SLURM_CPUS_PER_TASK:-1}\"\n"))
      << eval;
  EXPECT_TRUE(Has(plan->merge_script, " merge " + plan->out_dir + "\n")) << plan->merge_script;
  for (const std::string* script : {&plan->eval_script, &plan->merge_script}) {
    EXPECT_FALSE(Has(*script, "srun")) << *script;
    EXPECT_FALSE(Has(*script, "--partition")) << *script;
    EXPECT_FALSE(Has(*script, "--account")) << *script;
    EXPECT_FALSE(Has(*script, "--cpus-per-task")) << *script;
  }
  EXPECT_EQ(plan->eval_submit, (std::vector<std::string>{"sbatch", "--parsable", plan->eval_script_path}));
  EXPECT_EQ(plan->merge_submit,
            (std::vector<std::string>{"sbatch", "--parsable", "--kill-on-invalid-dep=yes", plan->merge_script_path}));
  // Nothing is written by planning (--dry-run).
  EXPECT_FALSE(fs::exists(plan->config_path));

  // config.yaml is the resolved config with absolute paths, and `eval --config` reads it.
  fs::create_directories(plan->out_dir);
  testing::WriteFile(plan->config_path, plan->config_text);
  auto written = LoadConfig(plan->config_path);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->get<std::string>("dataset.path"), fs::absolute(Dataset()).lexically_normal().string());
  EXPECT_EQ(written->get<int>("camera.width"), 160);
  EXPECT_TRUE(fs::path(written->get<std::string>("llm.prices_path")).is_absolute());
  auto direct = LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml",
                           {"dataset.path=" + fs::absolute(Dataset()).lexically_normal().string(), "camera.width=160",
                            "camera.height=120", "llm.prices_path=" + written->get<std::string>("llm.prices_path")});
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(ConfigHash(written->ToJson(-1)), ConfigHash(direct->ToJson(-1)));
}

TEST(SlurmPlan, ResourcesGoIntoBothScripts) {
  SlurmEvalOptions o = Options(ShardTmp("resources"));
  o.resources.partition = "gpu";
  o.resources.account = "lab";
  o.resources.time = "01:30:00";
  o.resources.mem = "4G";
  o.resources.cpus_per_task = 4;
  o.resources.sbatch_args = {"--qos=short", "--constraint=avx2"};
  o.episodes = 100;
  o.batch = 16;
  auto plan = PlanSlurmEval(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  for (const std::string* script : {&plan->eval_script, &plan->merge_script}) {
    for (const char* line : {"#SBATCH --partition=gpu\n", "#SBATCH --account=lab\n", "#SBATCH --time=01:30:00\n",
                             "#SBATCH --mem=4G\n", "#SBATCH --qos=short\n", "#SBATCH --constraint=avx2\n"}) {
      EXPECT_TRUE(Has(*script, line)) << line << *script;
    }
    // Every #SBATCH line comes before the first command (sbatch stops reading them there).
    EXPECT_LT(script->rfind("#SBATCH"), script->find("\nset -eu"));
  }
  EXPECT_TRUE(Has(plan->eval_script, "#SBATCH --cpus-per-task=4\n"));
  EXPECT_FALSE(Has(plan->merge_script, "--cpus-per-task"));
  EXPECT_TRUE(Has(plan->eval_script, "--resume --threads \"${SLURM_CPUS_PER_TASK:-1}\" --episodes 100 --batch 16\n"))
      << plan->eval_script;

  o.resources.partition = "a b";
  EXPECT_FALSE(PlanSlurmEval(o).ok());
  o.resources.partition.clear();
  o.resources.sbatch_args = {"qos=short"};
  auto bad_arg = PlanSlurmEval(o);
  ASSERT_FALSE(bad_arg.ok());
  EXPECT_TRUE(Has(bad_arg.status().message(), "--sbatch-arg 'qos=short'"));
}

TEST(SlurmPlan, ResubmissionRunsOnlyIncompleteShards) {
  const std::string out = ShardTmp("resubmit");
  auto first = PlanSlurmEval(Options(out));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  fs::create_directories(first->out_dir);
  testing::WriteFile(first->config_path, first->config_text);
  // Shards 0 and 2 ran from the written config, as the array tasks would.
  for (int i : {0, 2}) {
    auto tree = LoadConfig(first->config_path);
    ASSERT_TRUE(tree.ok());
    auto options = EvalOptionsFromConfig(*tree);
    ASSERT_TRUE(options.ok());
    options->out_dir = first->out_dir;
    options->shard = ShardSpec{i, 3};
    options->resume = true;
    options->progress = false;
    ASSERT_TRUE(RunEvaluation(*options).ok());
  }
  auto again = PlanSlurmEval(Options(out));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->shards_to_run, (std::vector<int>{1}));
  EXPECT_EQ(again->eval_submit,
            (std::vector<std::string>{"sbatch", "--parsable", "--array=1", again->eval_script_path}));
  EXPECT_TRUE(Has(again->eval_script, "#SBATCH --array=0-2\n"));  // the script itself stays the whole array

  // Another config into the same folder is refused, naming the key; so is another shard count.
  auto other = PlanSlurmEval(Options(out, {"sim.max_steps=300"}));
  ASSERT_FALSE(other.ok());
  EXPECT_TRUE(Has(other.status().message(), "sim.max_steps (500 vs 300)")) << other.status().message();
  SlurmEvalOptions four = Options(out);
  four.shards = 4;
  auto recount = PlanSlurmEval(four);
  ASSERT_FALSE(recount.ok());
  EXPECT_TRUE(Has(recount.status().message(), "split into 3 shards")) << recount.status().message();
}

TEST(SlurmPlan, BadInputIsRefusedBeforeAnythingIsSubmitted) {
  SlurmEvalOptions o = Options(ShardTmp("bad"));
  o.shards = 0;
  EXPECT_TRUE(Has(PlanSlurmEval(o).status().message(), "--shards must be at least 1"));
  o = Options(ShardTmp("bad"), {"sim.max_stepz=3"});
  EXPECT_TRUE(Has(PlanSlurmEval(o).status().message(), "sim.max_stepz"));
  o = Options(ShardTmp("bad"), {"dataset.path=/nonexistent/data"});
  EXPECT_TRUE(Has(PlanSlurmEval(o).status().message(), "do not exist"));
  // A config.yaml that batchnav did not write is never replaced.
  const std::string out = ShardTmp("foreign-config");
  testing::WriteFile(out + "/config.yaml", "sim.max_steps: 10\n");
  auto foreign = PlanSlurmEval(Options(out));
  ASSERT_FALSE(foreign.ok());
  EXPECT_TRUE(Has(foreign.status().message(), "was not written by `batchnav slurm eval`"));
}

// A study: one array over (cell, shard), each cell's config and cell.json, one job for the merges and tables;
// a resubmission runs only the tasks that are not complete, and a cell made with another config is refused.
TEST(SlurmPlan, StudyIsOneArrayOverCellsAndShards) {
  const std::string dir = ShardTmp("study");
  const std::string oracle = std::string(BN_SOURCE_DIR) + "/configs/oracle.yaml";
  const std::string spec_text = "name: two\nset: [dataset.path=" + Dataset() +
                                ", camera.width=160, camera.height=120]\n"
                                "dataset: {episodes: 8}\narms:\n  - {name: a, config: " +
                                oracle +
                                "}\n"
                                "  - {name: b, config: " +
                                oracle + ", set: [sim.max_steps=40]}\nbaseline: a\n";
  testing::WriteFile(dir + "/two.yaml", spec_text);
  SlurmStudyOptions o;
  o.spec_path = dir + "/two.yaml";
  o.shards = 3;
  o.out_dir = dir + "/out";
  o.batchnav_path = BN_BATCHNAV_BIN;
  o.resources.cpus_per_task = 2;
  auto plan = PlanSlurmStudy(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->cells, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(plan->shards_to_run, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_TRUE(Has(plan->eval_script, "#SBATCH --array=0-5\n")) << plan->eval_script;
  EXPECT_TRUE(Has(plan->eval_script, "cells=( a b )\ncell=${cells[$((SLURM_ARRAY_TASK_ID / 3))]}\n"))
      << plan->eval_script;
  EXPECT_TRUE(
      Has(plan->eval_script, "--shard \"${shard}/3\" --resume --threads \"${SLURM_CPUS_PER_TASK:-1}\" --episodes 8"));
  EXPECT_TRUE(Has(plan->eval_script, "#SBATCH --cpus-per-task=2\n"));
  EXPECT_FALSE(Has(plan->eval_script + plan->merge_script, "srun"));
  EXPECT_TRUE(Has(plan->merge_script, " merge \"" + plan->out_dir + "/cells/${cell}\""));
  EXPECT_TRUE(Has(plan->merge_script, " study --spec " + fs::absolute(o.spec_path).lexically_normal().string() +
                                          " --out " + plan->out_dir + " --analyze-only\n"));
  ASSERT_EQ(plan->files.size(), 4u);
  EXPECT_EQ(plan->files[0].first, plan->out_dir + "/cells/a/cell.json");
  EXPECT_EQ(plan->files[3].first, plan->out_dir + "/slurm/cells/b.yaml");
  EXPECT_TRUE(Has(plan->files[3].second, "\"max_steps\": 40"));

  // Cell a's shards 0 and 2 done: only the other four tasks are submitted.
  for (const auto& [path, text] : plan->files) testing::WriteFile(path, text);
  for (int shard : {0, 2}) {
    auto done = testing::RunEvalConfig(LoadConfig(plan->out_dir + "/slurm/cells/a.yaml"), plan->out_dir + "/cells/a", 1,
                                       4, 8, false, ShardSpec{shard, 3});
    ASSERT_TRUE(done.ok()) << done.status().ToString();
  }
  auto again = PlanSlurmStudy(o);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->shards_to_run, (std::vector<int>{1, 3, 4, 5}));
  EXPECT_TRUE(Has(ShellJoin(again->eval_submit), "--array=1,3-5"));

  // The spec changed under cell b: refused, naming the cell.
  testing::WriteFile(dir + "/two.yaml",
                     spec_text.substr(0, spec_text.find("sim.max_steps=40")) + "sim.max_steps=50]}\nbaseline: a\n");
  auto changed = PlanSlurmStudy(o);
  ASSERT_FALSE(changed.ok());
  EXPECT_TRUE(Has(changed.status().message(), "cell 'b'")) << changed.status().message();
}

}  // namespace
}  // namespace bn
