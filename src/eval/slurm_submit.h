#pragma once
// `batchnav slurm eval`: one evaluation as a SLURM job array (one task per shard, `eval --shard I/N --resume`)
// and a merge job that runs when every task has succeeded (--dependency=afterok). Everything the jobs need is in
// <out>, on the filesystem the nodes share:
//   <out>/config.yaml            the resolved config (every key, relative paths made absolute)
//   <out>/slurm/eval.sbatch      the array job; <out>/slurm/merge.sbatch the merge job
//   <out>/slurm/logs/            eval-<array id>_<task>.out, merge-<job id>.out
//   <out>/slurm/jobs.jsonl       one line per submission: the job ids and the shards submitted
//   <out>/shards/I-of-N/         each task's results; <out>/episodes.jsonl, summary.json: the merge
// The scripts are plain sbatch scripts (no srun, no partition or account unless given), so they run under any
// site setup. Resubmitting with the same command submits only the shards that are not complete (a partial one
// resumes) and refuses while jobs of the previous submission are still queued.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "src/core/status.h"
#include "src/eval/merge.h"

namespace bn {

struct SlurmResources {
  std::string partition, account, time, mem;  // "" = the site's default
  int cpus_per_task = 0;                      // 0 = the site's default (one CPU); passed to eval as --threads
  std::vector<std::string> sbatch_args;       // further `#SBATCH` options for both jobs, e.g. --qos=short
};

struct SlurmEvalOptions {
  std::string config_path;
  std::vector<std::string> overrides;  // --set
  int shards = 0;
  std::string out_dir;
  int64_t episodes = -1;  // --episodes for every task; -1 = all
  int batch = -1;         // --batch for every task; -1 = eval.batch
  SlurmResources resources;
  std::string batchnav_path;  // the executable the jobs run; "" = this process's own
};

// What a submission writes and runs, computed without side effects (--dry-run prints it).
struct SlurmEvalPlan {
  std::string out_dir;                   // absolute
  std::string config_path, config_text;  // <out>/config.yaml
  std::string eval_script_path, eval_script;
  std::string merge_script_path, merge_script;
  std::string jobs_path;  // <out>/slurm/jobs.jsonl
  int shards = 0;
  std::vector<int> shards_to_run;             // the shards that are not complete yet (all, the first time)
  std::vector<std::string> previous_job_ids;  // of the last submission into <out>, if any
  // The sbatch command lines; the merge's dependency is added when the array job's id is known.
  std::vector<std::string> eval_submit, merge_submit;
  std::vector<std::string> warnings;                       // things that work on one machine and may not across nodes
  std::vector<std::pair<std::string, std::string>> files;  // further (path, text) to write: a study's cell files
  std::vector<std::string> cells;  // a study's cells, in task order (task = cell * shards + shard)
};

// Loads and checks the config (the same errors as `eval`), resolves the paths and reads what <out> already
// holds: a config.yaml of another config is refused with the differing keys.
Result<SlurmEvalPlan> PlanSlurmEval(const SlurmEvalOptions& options);

// `batchnav slurm study --spec FILE --shards N --out DIR`: every cell of a study (study.h) as `shards` array
// tasks of one array job (task t runs shard t % N of cell t / N, each cell's resolved config written to
// <out>/slurm/cells/<cell>.yaml and its cell.json to <out>/cells/<cell>/), and one job after them that merges
// each cell (`batchnav merge <out>/cells/<cell>`) and writes the study's tables (`batchnav study --analyze-only`).
// Resubmitting runs only the (cell, shard) tasks that are not complete.
struct SlurmStudyOptions {
  std::string spec_path;
  int shards = 0;
  std::string out_dir;
  int batch = -1;
  SlurmResources resources;
  std::string batchnav_path;
};
// plan.shards_to_run holds the array's task ids; config_path is empty (the configs are in plan.files).
Result<SlurmEvalPlan> PlanSlurmStudy(const SlurmStudyOptions& options);

struct SlurmSubmission {
  std::string array_job_id;  // "" when every shard was already complete
  std::string merge_job_id;
};

// Writes config.yaml and the scripts, checks that no job of the previous submission is still queued (squeue),
// submits the array job and the merge job (sbatch) and records them in jobs.jsonl.
Result<SlurmSubmission> SubmitSlurmEval(const SlurmEvalPlan& plan);

// Polls squeue every poll_s seconds until the submission's jobs have left the queue. A merge job whose dependency
// can never be met (a task failed or was cancelled) is cancelled.
Status WaitForSlurmJobs(const SlurmSubmission& submission, double poll_s);

// A command line as one shell-quoted string (for printing the sbatch calls).
std::string ShellJoin(const std::vector<std::string>& argv);

}  // namespace bn
