// batchnav slurm eval --config FILE [--set k=v]... --shards N --out DIR [--partition P] [--time HH:MM:SS]
//                     [--cpus-per-task C] [--mem M] [--account A] [--sbatch-arg ARG]... [--episodes N] [--batch B]
//                     [--dry-run] [--wait]
// batchnav slurm study --spec FILE --shards N --out DIR [the same resource options] [--batch B] [--dry-run] [--wait]
// Exit status: 0 submitted (with --wait: merged), 1 with --wait: shards incomplete after the jobs ended,
// 2 bad input or a failed sbatch/squeue.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "src/cli/command.h"
#include "src/eval/merge.h"
#include "src/eval/slurm_submit.h"

namespace bn::cli {
namespace {

// What `slurm eval` and `slurm study` both take around the submission: --dry-run, --wait, --poll-seconds.
struct SlurmSubmitArgs {
  bool dry_run = false, wait = false;
  double poll_s = 5;
};

struct SlurmEvalArgs : SlurmSubmitArgs {
  SlurmEvalOptions options;
};

// --dry-run: every file the submission would write, and the sbatch commands.
void PrintPlan(const SlurmEvalPlan& plan) {
  if (!plan.config_path.empty()) std::printf("# %s\n%s\n", plan.config_path.c_str(), plan.config_text.c_str());
  for (const auto& [path, text] : plan.files) std::printf("# %s\n%s\n", path.c_str(), text.c_str());
  std::printf("# %s\n%s\n# %s\n%s\n", plan.eval_script_path.c_str(), plan.eval_script.c_str(),
              plan.merge_script_path.c_str(), plan.merge_script.c_str());
  std::printf("# would run (nothing is written or submitted with --dry-run):\n");
  if (!plan.shards_to_run.empty()) std::printf("%s\n", ShellJoin(plan.eval_submit).c_str());
  std::vector<std::string> merge = plan.merge_submit;
  if (!plan.shards_to_run.empty()) merge.insert(merge.begin() + 2, "--dependency=afterok:<array job id>");
  std::printf("%s\n", ShellJoin(merge).c_str());
}

// The merge job's log ("" before it has run).
std::string MergeLog(const std::string& logs, const SlurmSubmission& submission) {
  std::ifstream log(logs + "/merge-" + submission.merge_job_id + ".out");
  std::stringstream text;
  text << log.rdbuf();
  return text.str();
}

// Both commands once planned: --dry-run prints the plan; otherwise the jobs are submitted and
// `submitted(submission, logs)` says what was, and with --wait, when the jobs have ended,
// `ended(submission, logs)` gives the exit status. `command` names the command in error messages.
template <typename Submitted, typename Ended>
int SubmitPlan(const char* command, const SlurmEvalPlan& plan, const SlurmSubmitArgs& args, Submitted submitted,
               Ended ended) {
  if (args.dry_run) {
    PrintPlan(plan);
    return 0;
  }
  auto submission = SubmitSlurmEval(plan);
  if (!submission.ok()) return FatalInput(command, submission.status().message());
  const std::string logs = plan.out_dir + "/slurm/logs";
  submitted(*submission, logs);
  std::fflush(stdout);
  if (!args.wait) return 0;
  Status waited = WaitForSlurmJobs(*submission, args.poll_s);
  if (!waited.ok()) return FatalInput(command, waited.message());
  return ended(*submission, logs);
}

int RunSlurmEval(const SlurmEvalArgs& args) {
  auto plan = PlanSlurmEval(args.options);
  if (!plan.ok()) return FatalInput("slurm eval", plan.status().message());
  for (const std::string& warning : plan->warnings)
    std::fprintf(stderr, "batchnav slurm eval: warning: %s\n", warning.c_str());
  const SlurmEvalPlan& p = *plan;
  auto submitted = [&p](const SlurmSubmission& submission, const std::string& logs) {
    std::string todo;
    for (int s : p.shards_to_run) todo += (todo.empty() ? "" : ",") + std::to_string(s);
    if (submission.array_job_id.empty()) {
      std::printf("every shard of %s is complete; submitted only the merge: job %s\n", p.out_dir.c_str(),
                  submission.merge_job_id.c_str());
    } else {
      std::printf("submitted array job %s (shards %s of %d) and merge job %s (runs when every task succeeded)\n",
                  submission.array_job_id.c_str(), todo.c_str(), p.shards, submission.merge_job_id.c_str());
    }
    std::printf("watch:   squeue --jobs=%s%s\nlogs:    %s/eval-%s_<task>.out, %s/merge-%s.out\n",
                submission.array_job_id.empty() ? "" : (submission.array_job_id + ",").c_str(),
                submission.merge_job_id.c_str(), logs.c_str(),
                submission.array_job_id.empty() ? "<id>" : submission.array_job_id.c_str(), logs.c_str(),
                submission.merge_job_id.c_str());
    std::printf("results: %s (merged), %s/shards/I-of-%d (per shard)\n", p.out_dir.c_str(), p.out_dir.c_str(),
                p.shards);
  };
  auto ended = [&p](const SlurmSubmission& submission, const std::string& logs) {
    auto state = InspectShards({p.out_dir});
    if (!state.ok()) return FatalInput("slurm eval", state.status().message());
    if (!state->complete) {
      for (const std::string& problem : state->problems)
        std::fprintf(stderr, "batchnav slurm eval: %s\n", problem.c_str());
      std::fprintf(stderr,
                   "batchnav slurm eval: the jobs ended with %lld of %lld episodes done; see the logs in %s and "
                   "resubmit with the same command (complete shards are skipped)\n",
                   static_cast<long long>(state->merged_episodes), static_cast<long long>(state->selected_episodes),
                   logs.c_str());
      return 1;
    }
    const std::string text = MergeLog(logs, submission);
    if (text.find("merged ") == std::string::npos) {
      std::fprintf(stderr, "batchnav slurm eval: every shard is complete but the merge job %s did not merge (%s):\n%s",
                   submission.merge_job_id.c_str(), logs.c_str(), text.c_str());
      return 1;
    }
    std::printf("%s", text.c_str());
    return 0;
  };
  return SubmitPlan("slurm eval", p, args, submitted, ended);
}

struct SlurmStudyArgs : SlurmSubmitArgs {
  SlurmStudyOptions options;
};

int RunSlurmStudy(const SlurmStudyArgs& args) {
  auto plan = PlanSlurmStudy(args.options);
  if (!plan.ok()) return FatalInput("slurm study", plan.status().message());
  const SlurmEvalPlan& p = *plan;
  auto submitted = [&p](const SlurmSubmission& submission, const std::string& logs) {
    std::printf(
        "submitted array job %s (%zu of %zu cell x shard tasks) and merge job %s (merges every cell, then "
        "the study's tables)\nwatch:   squeue --jobs=%s%s\nlogs:    %s\nresults: %s/study.md\n",
        submission.array_job_id.empty() ? "(none: every shard is complete)" : submission.array_job_id.c_str(),
        p.shards_to_run.size(), p.cells.size() * static_cast<size_t>(p.shards), submission.merge_job_id.c_str(),
        submission.array_job_id.empty() ? "" : (submission.array_job_id + ",").c_str(), submission.merge_job_id.c_str(),
        logs.c_str(), p.out_dir.c_str());
  };
  auto ended = [&p](const SlurmSubmission& submission, const std::string& logs) {
    const std::string text = MergeLog(logs, submission);
    if (!std::filesystem::exists(p.out_dir + "/study.md") || text.find("study: ") == std::string::npos) {
      std::fprintf(stderr,
                   "batchnav slurm study: the jobs ended without the study's tables; see the logs in %s and "
                   "resubmit with the same command (complete shards are skipped)\n%s",
                   logs.c_str(), text.c_str());
      return 1;
    }
    std::printf("%s", text.c_str());
    return 0;
  };
  return SubmitPlan("slurm study", p, args, submitted, ended);
}

void AddResources(CLI::App* cmd, SlurmResources& r, std::string& batchnav_path) {
  cmd->add_option("--partition", r.partition, "sbatch --partition (default: the site's)");
  cmd->add_option("--account", r.account, "sbatch --account (default: the site's)");
  cmd->add_option("--time", r.time, "sbatch --time per task, e.g. 02:00:00");
  cmd->add_option("--cpus-per-task", r.cpus_per_task, "CPUs per task; each task runs --threads that many")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mem", r.mem, "sbatch --mem per task, e.g. 4G");
  cmd->add_option("--sbatch-arg", r.sbatch_args, "another sbatch option for both jobs, e.g. --qos=short (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--batchnav", batchnav_path, "the batchnav executable the jobs run (default: this one)");
}

void AddSubmitOptions(CLI::App* cmd, SlurmSubmitArgs& args, const std::string& dry_run_help,
                      const std::string& wait_help) {
  cmd->add_flag("--dry-run", args.dry_run, dry_run_help);
  cmd->add_flag("--wait", args.wait, wait_help);
  cmd->add_option("--poll-seconds", args.poll_s, "with --wait: seconds between squeue polls")
      ->check(CLI::PositiveNumber);
}

void AddStudy(CLI::App& slurm, const std::shared_ptr<SlurmStudyArgs>& args) {
  CLI::App* study = slurm.add_subcommand(
      "study", "a study as one SLURM job array of (cell, shard) tasks, then the merges and tables");
  SlurmStudyOptions& o = args->options;
  study->add_option("--spec", o.spec_path, "study spec (YAML), as for `batchnav study`")->required();
  study->add_option("--shards", o.shards, "shards per cell (array tasks = cells x shards)")->required();
  study->add_option("--out", o.out_dir, "study folder on the filesystem the nodes share")->required();
  study->add_option("--batch", o.batch, "episodes in flight per task (default each cell's eval.batch)");
  AddResources(study, o.resources, o.batchnav_path);
  AddSubmitOptions(study, *args, "print the cell files, the scripts and the sbatch commands; submit nothing",
                   "wait for the jobs to end, then print the study's tables (exit 1 if incomplete)");
}

void AddEval(CLI::App& slurm, const std::shared_ptr<SlurmEvalArgs>& args) {
  CLI::App* eval = slurm.add_subcommand("eval", "an evaluation as a SLURM job array of shards plus a merge job");
  SlurmEvalOptions& o = args->options;
  eval->add_option("--config", o.config_path, "experiment config (YAML), as for `batchnav eval`")->required();
  eval->add_option("--set", o.overrides, "override a config key: --set a.b=v (repeatable)");
  eval->add_option("--shards", o.shards, "number of shards = array tasks")->required();
  eval->add_option("--out", o.out_dir, "run folder on the filesystem the nodes share")->required();
  eval->add_option("--episodes", o.episodes, "evaluate the first N episodes in file order");
  eval->add_option("--batch", o.batch, "episodes in flight per task (default eval.batch)");
  AddResources(eval, o.resources, o.batchnav_path);
  AddSubmitOptions(eval, *args, "print config.yaml, the scripts and the sbatch commands; submit nothing",
                   "wait for the jobs to end, then report the merged result (exit 1 if incomplete)");
}

RunFn Setup(CLI::App& sub) {
  sub.require_subcommand(1);
  auto eval_args = std::make_shared<SlurmEvalArgs>();
  auto study_args = std::make_shared<SlurmStudyArgs>();
  AddEval(sub, eval_args);
  AddStudy(sub, study_args);
  CLI::App* slurm = &sub;
  return [slurm, eval_args, study_args] {
    if (slurm->got_subcommand("eval")) return RunSlurmEval(*eval_args);
    if (slurm->got_subcommand("study")) return RunSlurmStudy(*study_args);
    return 2;
  };
}

const bool kRegistered = RegisterCommand(
    {"slurm", "run an evaluation or a study on a SLURM cluster: shards as a job array, then the merges", &Setup});

}  // namespace
}  // namespace bn::cli
