#include "src/eval/slurm_submit.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "src/core/log.h"
#include "src/core/repo_paths.h"
#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/results.h"
#include "src/eval/run_manifest.h"
#include "src/eval/shard.h"
#include "src/eval/study.h"
#include "src/sim/episode_source.h"

extern char** environ;

namespace bn {

namespace {

namespace fs = std::filesystem;

// The first line of every config.yaml this command writes: a file without it is not replaced.
constexpr const char* kConfigHeader = "# Written by `batchnav slurm eval`: the resolved config every shard runs.";

struct CommandOutput {
  int exit_code = -1;
  std::string out, err;
};

// Runs argv[0] (searched on PATH) without a shell and collects its stdout and stderr.
Result<CommandOutput> RunCommand(const std::vector<std::string>& argv) {
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) return IoError(std::string("pipe: ") + std::strerror(errno));
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    return IoError(std::string("pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (spawned != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    if (spawned == ENOENT) return NotFound(argv[0] + ": not found on PATH (is SLURM's client installed here?)");
    return IoError("cannot run " + argv[0] + ": " + std::strerror(spawned));
  }
  CommandOutput result;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        sinks[i]->append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("/._-=:,+@%", c);
      })) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Keys that name files or folders: their relative values are resolved the way `eval` would resolve them here,
// so the jobs do not depend on the folder they start in.
bool IsPathKey(const std::string& key) {
  const std::string leaf = key.substr(key.rfind('.') + 1);
  auto ends_with = [&](const std::string& suffix) {
    return leaf.size() >= suffix.size() && leaf.compare(leaf.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return leaf == "path" || ends_with("_path") || ends_with("_dir") || key == "dataset.episodes";
}

// A relative path as `eval` in the current folder would find it: here, else where FindRepoFile finds it (the
// repository's configs/), else here (a file still to be made, e.g. a cache).
std::string AbsolutePath(const std::string& value) {
  if (value.empty() || fs::path(value).is_absolute()) return value;
  std::error_code ec;
  if (fs::exists(value, ec)) return fs::absolute(value).lexically_normal().string();
  const std::string found = FindRepoFile(value);
  if (found != value) return fs::absolute(found).lexically_normal().string();
  return fs::absolute(value).lexically_normal().string();
}

ConfigTree WithAbsolutePaths(const ConfigTree& config, const ConfigSchema& schema) {
  ConfigTree out = config;
  for (const ConfigKey& key : schema.keys()) {
    if (key.type != ConfigType::kString || !IsPathKey(key.path)) continue;
    const std::string value = config.get<std::string>(key.path);
    const std::string absolute = AbsolutePath(value);
    if (absolute != value) out.SetValue(key.path, absolute, config.Origin(key.path) + ", made absolute");
  }
  return out;
}

// The keys a config sets (every key not at its default, paths made absolute included) as nested JSON, which
// `eval --config` loads to the same resolved config. Not every key: some checks refuse a key set where it has
// no effect (perception.* under the gt detector), and a written default would count as set.
std::string SetKeysJson(const ConfigTree& config, const ConfigSchema& schema) {
  const nlohmann::ordered_json all = nlohmann::ordered_json::parse(config.ToJson(-1));
  nlohmann::ordered_json set = nlohmann::ordered_json::object();
  for (const ConfigKey& key : schema.keys()) {
    if (config.Origin(key.path) == "default") continue;
    std::string pointer = "/" + key.path;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const nlohmann::ordered_json::json_pointer at(pointer);
    set[at] = all.at(at);
  }
  return set.dump(2);
}

// "0-2", "1,3-5": SLURM's --array syntax.
std::string ArrayRanges(const std::vector<int>& indices) {
  std::string text;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    text += (text.empty() ? "" : ",") + std::to_string(indices[i]);
    if (j > i) text += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return text;
}

// The #SBATCH lines both jobs share.
std::string ResourceLines(const SlurmResources& r, bool with_cpus) {
  std::string lines;
  if (with_cpus && r.cpus_per_task > 0) lines += "#SBATCH --cpus-per-task=" + std::to_string(r.cpus_per_task) + "\n";
  if (!r.time.empty()) lines += "#SBATCH --time=" + r.time + "\n";
  if (!r.mem.empty()) lines += "#SBATCH --mem=" + r.mem + "\n";
  if (!r.partition.empty()) lines += "#SBATCH --partition=" + r.partition + "\n";
  if (!r.account.empty()) lines += "#SBATCH --account=" + r.account + "\n";
  for (const std::string& arg : r.sbatch_args) lines += "#SBATCH " + arg + "\n";
  return lines;
}

Status CheckResources(const SlurmResources& r) {
  for (const std::string* v : {&r.partition, &r.account, &r.time, &r.mem}) {
    if (v->find_first_of(" \t\n'\"\\") != std::string::npos)
      return InvalidArgument("'" + *v + "': no spaces or quotes allowed");
  }
  for (const std::string& arg : r.sbatch_args) {
    if (arg.rfind("-", 0) != 0 || arg.find('\n') != std::string::npos) {
      return InvalidArgument("--sbatch-arg '" + arg + "': must be one sbatch option, e.g. --qos=short");
    }
  }
  if (r.cpus_per_task < 0) return InvalidArgument("--cpus-per-task must be positive");
  return Status::Ok();
}

Result<std::string> SelfExecutable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return IoError("cannot find this executable (/proc/self/exe): " + ec.message());
  return exe.string();
}

// The absolute path of the batchnav the jobs run: `given`, or this process's own executable.
Result<std::string> JobExecutable(const std::string& given) {
  std::string exe = given;
  if (exe.empty()) {
    BN_ASSIGN_OR_RETURN(exe, SelfExecutable());
  }
  return fs::absolute(exe).lexically_normal().string();
}

std::string JobName(std::string name) {
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return name;
}

// The job ids of the last submission recorded in jobs.jsonl (none when there is no such file).
Result<std::vector<std::string>> PreviousJobIds(const std::string& jobs_path) {
  std::vector<std::string> ids;
  if (!fs::exists(jobs_path)) return ids;
  BN_ASSIGN_OR_RETURN(const std::string jobs, ReadFileBytes(jobs_path));
  std::istringstream lines(jobs);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty()) last = line;
  }
  const nlohmann::json j = nlohmann::json::parse(last, nullptr, false);
  for (const char* key : {"array_job", "merge_job"}) {
    if (j.is_object() && j.contains(key) && j[key].is_string() && !j[key].get<std::string>().empty())
      ids.push_back(j[key]);
  }
  return ids;
}

// The shards of the run in `out` that are not complete, after checking they split `selection_hash` into
// `shards` (all of them when none has started).
Result<std::vector<int>> IncompleteShards(const std::string& out, int shards, const std::string& selection_hash,
                                          int64_t selected) {
  std::vector<int> todo;
  if (!fs::is_directory(fs::path(out) / "shards")) {
    for (int i = 0; i < shards; ++i) todo.push_back(i);
    return todo;
  }
  BN_ASSIGN_OR_RETURN(MergeResult state, InspectShards({out}));
  if (state.shard_count != shards) {
    return InvalidArgument(out + " holds a run split into " + std::to_string(state.shard_count) +
                           " shards: resubmit it with --shards " + std::to_string(state.shard_count) +
                           ", or use another --out");
  }
  if (!state.selection_hash.empty() && state.selection_hash != selection_hash) {
    return InvalidArgument(out + " holds shards of other episodes (" + std::to_string(state.selected_episodes) +
                           " selected then, " + std::to_string(selected) +
                           " now: another dataset, split or --episodes); use another --out, or the same selection");
  }
  for (const ShardStatus& st : state.shards) {
    if (!st.complete) todo.push_back(st.index);
  }
  return todo;
}

// The selection `eval` makes from `eval` options and --episodes, and its hash (what each shard.json records).
Result<std::pair<int64_t, std::string>> SelectionOf(const EvalOptions& eval, int64_t episodes) {
  if (!fs::exists(eval.split_file)) {
    return NotFound("the episodes " + eval.split_file + " do not exist (from dataset.*; the jobs would all fail)");
  }
  LoadOptions load;
  load.allow_outside_paths = eval.allow_outside_paths;
  BN_ASSIGN_OR_RETURN(Dataset dataset, LoadDataset(eval.split_file, load));
  BN_ASSIGN_OR_RETURN(
      std::vector<RunEpisode> selection,
      BuildRunEpisodes(dataset, eval.scenes_dir, episodes, eval.allow_outside_paths, eval.episodes_per_scene));
  return std::make_pair(static_cast<int64_t>(selection.size()), EpisodeListHash(selection, selection.size()));
}

std::string AbsoluteOut(const std::string& dir) {
  std::string out = fs::absolute(dir).lexically_normal().string();
  while (out.size() > 1 && out.back() == '/') out.pop_back();
  return out;
}

std::string Preamble(const std::string& command) {
  return "# Written by `batchnav " + command + "` (batchnav " + std::string(GitRevision()) +
         "). Resubmit failed or cancelled shards with the same command: complete shards are\n"
         "# skipped and partial ones resume.\n";
}

}  // namespace

std::string ShellJoin(const std::vector<std::string>& argv) {
  std::string text;
  for (const auto& a : argv) text += (text.empty() ? "" : " ") + ShellQuote(a);
  return text;
}

namespace {

// What `slurm eval` and `slurm study` both need before they read a config: shards, --out, resources.
Status CheckSubmit(int shards, const std::string& out_dir, const SlurmResources& resources, const char* holds) {
  if (shards < 1) return InvalidArgument("--shards must be at least 1 (got " + std::to_string(shards) + ")");
  if (out_dir.empty())
    return InvalidArgument(std::string("--out is required: the folder, shared by the nodes, that holds the ") + holds);
  return CheckResources(resources);
}

}  // namespace

Result<SlurmEvalPlan> PlanSlurmEval(const SlurmEvalOptions& o) {
  BN_RETURN_IF_ERROR(CheckSubmit(o.shards, o.out_dir, o.resources, "run"));
  const ConfigSchema schema = DefaultSchema();
  BN_ASSIGN_OR_RETURN(ConfigTree loaded, LoadConfig(o.config_path, o.overrides, schema));
  const ConfigTree config = WithAbsolutePaths(loaded, schema);
  BN_ASSIGN_OR_RETURN(EvalOptions eval, EvalOptionsFromConfig(config));  // the checks `eval` makes at load
  // The selection every task partitions, to compare with shards already there.
  BN_ASSIGN_OR_RETURN(const auto selection, SelectionOf(eval, o.episodes));

  SlurmEvalPlan plan;
  plan.shards = o.shards;
  const std::string policy = config.get<std::string>("policy.name");
  const bool uses_llm = policy == "shf" || policy == "lfg" || policy == "instructnav_gt";
  if (uses_llm && config.get<std::string>("llm.cache_mode") != "off") {
    plan.warnings.push_back("llm.cache_path " + config.get<std::string>("llm.cache_path") +
                            " is one SQLite file in WAL mode, which SQLite does not support across machines on a "
                            "network filesystem: tasks on different nodes must not share it (see README, Scaling out)");
  }
  plan.out_dir = AbsoluteOut(o.out_dir);
  const fs::path out(plan.out_dir), slurm = out / "slurm";
  plan.config_path = (out / "config.yaml").string();
  plan.config_text =
      std::string(kConfigHeader) + "\n# From " + (o.config_path.empty() ? "the defaults" : o.config_path) +
      " (JSON is YAML; the keys it sets, every other key is its\n# default): `batchnav eval --config` reads it as it is.\n" +
      SetKeysJson(config, schema) + "\n";
  plan.eval_script_path = (slurm / "eval.sbatch").string();
  plan.merge_script_path = (slurm / "merge.sbatch").string();
  plan.jobs_path = (slurm / "jobs.jsonl").string();

  // What <out> already holds: the same config, and how far its shards got.
  if (fs::exists(plan.config_path)) {
    BN_ASSIGN_OR_RETURN(const std::string old_text, ReadFileBytes(plan.config_path));
    if (old_text.rfind(kConfigHeader, 0) != 0) {
      return InvalidArgument(plan.config_path +
                             " was not written by `batchnav slurm eval`: not replacing it (use another --out)");
    }
    BN_ASSIGN_OR_RETURN(ConfigTree old, LoadConfig(plan.config_path, {}, schema));
    if (ConfigHash(old.ToJson(-1)) != ConfigHash(config.ToJson(-1))) {
      return InvalidArgument(plan.out_dir + " holds a run of another config (" + plan.config_path +
                             " vs this one: " + DescribeConfigDifferences(old.ToJson(-1), config.ToJson(-1)) +
                             "); use another --out, or the config it was made with");
    }
  }
  BN_ASSIGN_OR_RETURN(plan.shards_to_run, IncompleteShards(plan.out_dir, o.shards, selection.second, selection.first));
  BN_ASSIGN_OR_RETURN(plan.previous_job_ids, PreviousJobIds(plan.jobs_path));
  BN_ASSIGN_OR_RETURN(const std::string exe, JobExecutable(o.batchnav_path));
  // The job name (squeue shows it): the config's name, or the run folder's for a config.yaml of an earlier submission.
  const std::string name =
      JobName(config.name() == "config" ? fs::path(plan.out_dir).filename().string() : config.name());
  const std::string logs = (slurm / "logs").string();
  std::string eval_args = " --config " + ShellQuote(plan.config_path) + " --out " + ShellQuote(plan.out_dir) +
                          " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(o.shards) +
                          "\" --resume --threads \"${SLURM_CPUS_PER_TASK:-1}\"";
  if (o.episodes >= 0) eval_args += " --episodes " + std::to_string(o.episodes);
  if (o.batch >= 0) eval_args += " --batch " + std::to_string(o.batch);
  const std::string preamble = Preamble("slurm eval");
  plan.eval_script = "#!/bin/bash\n# One shard of " + plan.out_dir + " per array task.\n" + preamble +
                     "#SBATCH --job-name=bn-eval-" + name + "\n#SBATCH --array=0-" + std::to_string(o.shards - 1) +
                     "\n#SBATCH --output=" + logs + "/eval-%A_%a.out\n#SBATCH --chdir=" + plan.out_dir + "\n" +
                     ResourceLines(o.resources, true) + "set -eu\nexec " + ShellQuote(exe) + " eval" + eval_args + "\n";
  plan.merge_script = "#!/bin/bash\n# Merges the shards of " + plan.out_dir +
                      " once every array task has succeeded.\n" + preamble + "#SBATCH --job-name=bn-merge-" + name +
                      "\n#SBATCH --output=" + logs + "/merge-%j.out\n#SBATCH --chdir=" + plan.out_dir + "\n" +
                      ResourceLines(o.resources, false) + "set -eu\nexec " + ShellQuote(exe) + " merge " +
                      ShellQuote(plan.out_dir) + "\n";
  plan.eval_submit = {"sbatch", "--parsable"};
  if (plan.shards_to_run.size() != static_cast<size_t>(o.shards)) {
    plan.eval_submit.push_back("--array=" + ArrayRanges(plan.shards_to_run));
  }
  plan.eval_submit.push_back(plan.eval_script_path);
  plan.merge_submit = {"sbatch", "--parsable", "--kill-on-invalid-dep=yes", plan.merge_script_path};
  return plan;
}

Result<SlurmEvalPlan> PlanSlurmStudy(const SlurmStudyOptions& o) {
  BN_RETURN_IF_ERROR(CheckSubmit(o.shards, o.out_dir, o.resources, "study"));
  BN_ASSIGN_OR_RETURN(StudySpec spec, LoadStudySpec(o.spec_path));
  BN_ASSIGN_OR_RETURN(std::vector<StudyCell> cells, BuildStudyCells(spec));
  const ConfigSchema schema = DefaultSchema();

  SlurmEvalPlan plan;
  plan.shards = o.shards;
  plan.out_dir = AbsoluteOut(o.out_dir);
  const fs::path out(plan.out_dir), slurm = out / "slurm";
  plan.eval_script_path = (slurm / "eval.sbatch").string();
  plan.merge_script_path = (slurm / "merge.sbatch").string();
  plan.jobs_path = (slurm / "jobs.jsonl").string();
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_empty(out, ec) && !fs::exists(out / "cells", ec)) {
    return InvalidArgument(plan.out_dir + " exists and is not a study folder: choose another --out");
  }
  std::string cell_list;
  for (size_t c = 0; c < cells.size(); ++c) {
    const StudyCell& cell = cells[c];
    const ConfigTree config = WithAbsolutePaths(cell.config, schema);
    BN_ASSIGN_OR_RETURN(EvalOptions eval, EvalOptionsFromConfig(config));
    BN_ASSIGN_OR_RETURN(const auto selection, SelectionOf(eval, spec.episodes));
    const fs::path dir = out / "cells" / cell.name;
    // The cell's own folder, as `batchnav study` would check it: made for this cell's config, or new.
    const std::string manifest = StudyCellManifestText(spec, cell), manifest_path = (dir / "cell.json").string();
    if (fs::exists(manifest_path, ec)) {
      BN_ASSIGN_OR_RETURN(const std::string before, ReadFileBytes(manifest_path));
      if (before != manifest) {
        return InvalidArgument(spec.path + ": cell '" + cell.name + "' in " + dir.string() +
                               " was made with another "
                               "config than the spec now gives (" +
                               manifest_path + "); use another --out");
      }
    } else if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
      return InvalidArgument(dir.string() + " holds files the study did not write: use another --out");
    }
    plan.files.emplace_back(manifest_path, manifest);
    // The cell's file name is its name, so each shard's summary says which cell it is (policy.name says the method).
    plan.files.emplace_back((slurm / "cells" / (cell.name + ".yaml")).string(),
                            "# Written by `batchnav slurm study`: the resolved config of cell " + cell.name + " of " +
                                spec.path + " (the keys it sets).\n" + SetKeysJson(config, schema) + "\n");
    plan.cells.push_back(cell.name);
    cell_list += " " + ShellQuote(cell.name);
    if (fs::exists(dir / "summary.json", ec) && !fs::is_directory(dir / "shards", ec)) continue;  // ran unsharded
    BN_ASSIGN_OR_RETURN(std::vector<int> todo,
                        IncompleteShards(dir.string(), o.shards, selection.second, selection.first));
    for (int shard : todo) plan.shards_to_run.push_back(static_cast<int>(c) * o.shards + shard);
  }
  BN_ASSIGN_OR_RETURN(plan.previous_job_ids, PreviousJobIds(plan.jobs_path));
  BN_ASSIGN_OR_RETURN(const std::string exe, JobExecutable(o.batchnav_path));
  const std::string spec_path = fs::absolute(o.spec_path).lexically_normal().string();
  const std::string name = JobName(spec.name), logs = (slurm / "logs").string(), n = std::to_string(o.shards);
  const std::string preamble = Preamble("slurm study");
  std::string eval_args = " --config \"" + (slurm / "cells").string() + "/${cell}.yaml\" --out \"" +
                          (out / "cells").string() + "/${cell}\" --shard \"${shard}/" + n +
                          "\" --resume --threads \"${SLURM_CPUS_PER_TASK:-1}\"";
  if (spec.episodes >= 0) eval_args += " --episodes " + std::to_string(spec.episodes);
  if (o.batch >= 0) eval_args += " --batch " + std::to_string(o.batch);
  plan.eval_script = "#!/bin/bash\n# Shard (task % " + n + ") of cell (task / " + n + ") of the study " + spec.name +
                     " in " + plan.out_dir + ".\n" + preamble + "#SBATCH --job-name=bn-study-" + name +
                     "\n#SBATCH --array=0-" + std::to_string(cells.size() * static_cast<size_t>(o.shards) - 1) +
                     "\n#SBATCH --output=" + logs + "/eval-%A_%a.out\n#SBATCH --chdir=" + plan.out_dir + "\n" +
                     ResourceLines(o.resources, true) + "set -eu\ncells=(" + cell_list +
                     " )\ncell=${cells[$((SLURM_ARRAY_TASK_ID / " + n + "))]}\nshard=$((SLURM_ARRAY_TASK_ID % " + n +
                     "))\nexec " + ShellQuote(exe) + " eval" + eval_args + "\n";
  // The spec's relative paths (arm configs, dataset.path in set:) resolve as they did at submission.
  plan.merge_script = "#!/bin/bash\n# Merges every cell of the study " + spec.name + " in " + plan.out_dir +
                      " once every array task has succeeded, then writes its tables.\n" + preamble +
                      "#SBATCH --job-name=bn-study-merge-" + name + "\n#SBATCH --output=" + logs +
                      "/merge-%j.out\n#SBATCH --chdir=" + fs::current_path(ec).string() + "\n" +
                      ResourceLines(o.resources, false) + "set -eu\nfor cell in" + cell_list + "; do\n  if [ -d \"" +
                      (out / "cells").string() + "/${cell}/shards\" ]; then " + ShellQuote(exe) + " merge \"" +
                      (out / "cells").string() + "/${cell}\"; fi\ndone\nexec " + ShellQuote(exe) + " study --spec " +
                      ShellQuote(spec_path) + " --out " + ShellQuote(plan.out_dir) + " --analyze-only\n";
  plan.eval_submit = {"sbatch", "--parsable"};
  if (plan.shards_to_run.size() != cells.size() * static_cast<size_t>(o.shards)) {
    plan.eval_submit.push_back("--array=" + ArrayRanges(plan.shards_to_run));
  }
  plan.eval_submit.push_back(plan.eval_script_path);
  plan.merge_submit = {"sbatch", "--parsable", "--kill-on-invalid-dep=yes", plan.merge_script_path};
  return plan;
}

namespace {

// "123" from sbatch --parsable's "123" or "123;cluster".
Result<std::string> Submit(const std::vector<std::string>& argv) {
  BN_ASSIGN_OR_RETURN(CommandOutput r, RunCommand(argv));
  const std::string id = Trimmed(r.out.substr(0, r.out.find(';')));
  if (r.exit_code != 0 || id.empty() || !std::all_of(id.begin(), id.end(), ::isdigit)) {
    return Unavailable(ShellJoin(argv) + " failed (exit " + std::to_string(r.exit_code) +
                       "): " + Trimmed(r.err + r.out));
  }
  return id;
}

// The jobs among `ids` still known to squeue, as "id state reason" lines; squeue forgets finished jobs, and
// says "Invalid job id" once it has forgotten all of them.
Result<std::vector<std::string>> QueuedJobs(const std::vector<std::string>& ids) {
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  BN_ASSIGN_OR_RETURN(CommandOutput r, RunCommand({"squeue", "--noheader", "--format=%i %T %r", "--jobs=" + list}));
  if (r.exit_code != 0) {
    if (r.err.find("Invalid job id") != std::string::npos) return std::vector<std::string>{};
    return Unavailable("squeue failed (exit " + std::to_string(r.exit_code) + "): " + Trimmed(r.err));
  }
  std::vector<std::string> lines;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    if (!Trimmed(line).empty()) lines.push_back(Trimmed(line));
  }
  return lines;
}

}  // namespace

Result<SlurmSubmission> SubmitSlurmEval(const SlurmEvalPlan& plan) {
  if (!plan.previous_job_ids.empty()) {
    BN_ASSIGN_OR_RETURN(std::vector<std::string> queued, QueuedJobs(plan.previous_job_ids));
    if (!queued.empty()) {
      std::string jobs;
      for (const auto& q : queued) jobs += "\n  " + q;
      return InvalidArgument("jobs of the previous submission into " + plan.out_dir +
                             " are still queued or running:" + jobs +
                             "\nwait for them to end (squeue --jobs=...) or cancel them (scancel) before resubmitting");
    }
  }
  std::error_code ec;
  fs::create_directories(fs::path(plan.out_dir) / "slurm" / "logs", ec);
  if (ec) return IoError("cannot create " + plan.out_dir + "/slurm/logs: " + ec.message());
  if (!plan.config_path.empty()) BN_RETURN_IF_ERROR(WriteFileBytes(plan.config_path, plan.config_text));
  for (const auto& [path, text] : plan.files) BN_RETURN_IF_ERROR(WriteFileBytes(path, text));
  BN_RETURN_IF_ERROR(WriteFileBytes(plan.eval_script_path, plan.eval_script));
  BN_RETURN_IF_ERROR(WriteFileBytes(plan.merge_script_path, plan.merge_script));
  for (const std::string* script : {&plan.eval_script_path, &plan.merge_script_path}) {
    fs::permissions(*script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add, ec);
  }

  SlurmSubmission submission;
  std::vector<std::string> merge = plan.merge_submit;
  if (!plan.shards_to_run.empty()) {
    BN_ASSIGN_OR_RETURN(submission.array_job_id, Submit(plan.eval_submit));
    merge.insert(merge.begin() + 2, "--dependency=afterok:" + submission.array_job_id);
  }
  auto merge_id = Submit(merge);
  if (!merge_id.ok()) {
    return merge_id.status().With("array job " + submission.array_job_id +
                                  " was submitted, the merge job was not; "
                                  "run `batchnav merge " +
                                  plan.out_dir + "` when it has ended");
  }
  submission.merge_job_id = *merge_id;

  nlohmann::ordered_json record;
  record["submitted"] = UtcNow();
  record["array_job"] = submission.array_job_id;
  record["merge_job"] = submission.merge_job_id;
  record["shards"] = plan.shards;
  record["shards_submitted"] = plan.shards_to_run;
  std::ofstream jobs(plan.jobs_path, std::ios::app);
  jobs << record.dump() << "\n";
  if (!jobs) return IoError("cannot append to " + plan.jobs_path);
  return submission;
}

Status WaitForSlurmJobs(const SlurmSubmission& submission, double poll_s) {
  std::vector<std::string> ids;
  if (!submission.array_job_id.empty()) ids.push_back(submission.array_job_id);
  ids.push_back(submission.merge_job_id);
  int failures = 0;
  for (;;) {
    auto queued = QueuedJobs(ids);
    if (!queued.ok()) {
      // A controller that is briefly busy is not a failed run.
      if (++failures >= 5) return queued.status();
    } else {
      failures = 0;
      if (queued->empty()) return Status::Ok();
      const bool only_merge_left = std::all_of(queued->begin(), queued->end(), [&](const std::string& line) {
        return line.rfind(submission.merge_job_id + " ", 0) == 0;
      });
      if (only_merge_left && queued->front().find("DependencyNeverSatisfied") != std::string::npos) {
        // A task failed or was cancelled: the merge can never run (sites without kill_invalid_depend keep it).
        BN_ASSIGN_OR_RETURN(CommandOutput r, RunCommand({"scancel", submission.merge_job_id}));
        if (r.exit_code != 0) return Unavailable("scancel " + submission.merge_job_id + " failed: " + Trimmed(r.err));
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

}  // namespace bn
