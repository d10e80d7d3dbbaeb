#include "src/eval/evaluator.h"

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "src/core/cpu_clock.h"
#include "src/core/log.h"
#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "src/eval/config.h"
#include "src/eval/episode_rows.h"
#include "src/eval/episode_vis.h"
#include "src/eval/results_folder.h"
#include "src/eval/run_manifest.h"
#include "src/sim/episode_source.h"
#include "src/sim/slot_scheduler.h"
#include "src/sim/step.h"

namespace bn {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class Progress {
 public:
  Progress(bool enabled, double interval_s, int64_t total)
      : enabled_(enabled), tty_(isatty(STDOUT_FILENO)), interval_s_(interval_s), total_(total) {
    state_.total = total;
  }

  // Prints when due (or at once when final); the final line is printed exactly once, so a periodic line
  // never repeats it.
  void Update(const std::vector<EpisodeRow>& rows, int64_t agent_steps, double elapsed_s, bool final = false) {
    if (!enabled_ || final_printed_) return;
    const int64_t done = static_cast<int64_t>(rows.size());
    if (!final && (done >= total_ || SecondsSince(last_) < (tty_ ? 0.5 : interval_s_))) return;
    last_ = Clock::now();
    for (size_t i = counted_; i < rows.size(); ++i) {
      if (!rows[i].error) {
        state_.success_sum += rows[i].success;
        state_.spl_sum += rows[i].spl;
        ++state_.with_metrics;
      }
    }
    counted_ = rows.size();
    state_.done = done;
    state_.agent_steps = agent_steps;
    state_.elapsed_s = elapsed_s;
    const std::string line = FormatProgressLine(state_);
    if (tty_) {
      std::printf("\r%-100s", line.c_str());
      if (final) std::printf("\n");
    } else {
      std::printf("%s\n", line.c_str());
    }
    final_printed_ = final;
    std::fflush(stdout);
  }
  void SetResumed(int64_t n) { state_.resumed = n; }

 private:
  bool enabled_, tty_;
  double interval_s_;
  int64_t total_;
  ProgressState state_;
  Clock::time_point last_ = Clock::now() - std::chrono::hours(1);
  size_t counted_ = 0;
  bool final_printed_ = false;
};

// On --resume with nothing left to run: the run as its summary.json recorded it, when that summary is of this
// config and covers every episode (else the run goes on and writes a new one).
std::optional<EvalResult> CompletedRun(const EvalOptions& options, const std::string& config_hash,
                                       const std::vector<EpisodeRow>& rows, size_t count,
                                       const std::string& summary_path) {
  std::ifstream in(summary_path);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  auto number = [&](const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<double>() : -1.0; };
  if (!j.contains("config_hash") || j["config_hash"] != config_hash) return std::nullopt;
  if (number("episodes") + number("errors") != static_cast<double>(count) || rows.size() != count) return std::nullopt;
  EvalResult result;
  result.already_complete = true;
  result.summary = Summarize(rows, number("wall_s"));
  result.summary.agent_steps = static_cast<int64_t>(number("agent_steps"));
  result.summary.steps_per_s = number("steps_per_s");
  result.privileged_controller = j.value("privileged_controller", false);
  result.table = FormatResultsTable(options.method, result.summary, result.privileged_controller);
  result.summary_path = summary_path;
  return result;
}

// Why the run has no metric ("" when it has one). The rows' errors already name what to fix (a scene file not
// found names dataset.scenes_dir).
std::string RunNoMetricReason(const EvalOptions& options, const Dataset& dataset,
                              const std::optional<ShardManifest>& shard, const std::vector<EpisodeRow>& rows) {
  if (!rows.empty()) return NoMetricReason(rows);
  if (dataset.episodes.empty()) return "the split file " + options.split_file + " holds no episodes";
  if (shard && shard->selected_episodes > 0) {
    return "shard " + shard->shard.Text() + " holds none of the " + std::to_string(shard->selected_episodes) +
           " selected episodes (more shards than episodes)";
  }
  return "no episode of the split file " + options.split_file + " was selected";
}

}  // namespace

Result<EvalResult> RunEvaluation(const EvalOptions& options) {
  const auto run_start = Clock::now();
  const double cpu_start = ProcessCpuSeconds();
  if (options.batch < 1 || options.batch > kMaxEvalBatch) {
    return InvalidArgument("--batch must be in [1, " + std::to_string(kMaxEvalBatch) + "] (got " +
                           std::to_string(options.batch) + ")");
  }
  if (options.threads < 0 || options.threads > kMaxEvalThreads) {
    return InvalidArgument("--threads must be in [0, " + std::to_string(kMaxEvalThreads) + "] (got " +
                           std::to_string(options.threads) + ")");
  }
  if (options.max_episodes == 0 || options.max_episodes < -1) {
    return InvalidArgument("--episodes must be >= 1 (got " + std::to_string(options.max_episodes) + ")");
  }
  if (options.save_vis < 0)
    return InvalidArgument("--save-vis must be >= 0 (got " + std::to_string(options.save_vis) + ")");
  if (options.resume && options.overwrite) return InvalidArgument("--resume and --overwrite exclude each other");
  if (options.out_dir.empty()) return InvalidArgument("no results folder given (--out)");
  if (!options.make_policy) return InvalidArgument("no policy given");
  ThreadLimit thread_limit(options.threads);

  LoadOptions load;
  load.allow_outside_paths = options.allow_outside_paths;
  BN_ASSIGN_OR_RETURN(Dataset dataset, LoadDataset(options.split_file, load));

  BN_ASSIGN_OR_RETURN(std::vector<RunEpisode> episodes,
                      BuildRunEpisodes(dataset, options.scenes_dir, options.max_episodes, options.allow_outside_paths,
                                       options.episodes_per_scene));
  // --shard I/N: only this shard's episodes, in its own folder, with a manifest for `batchnav merge`.
  std::string out_dir = options.out_dir;
  std::optional<ShardManifest> shard_manifest;
  if (options.shard) {
    out_dir = (std::filesystem::path(options.out_dir) / "shards" / options.shard->Name()).string();
    shard_manifest = SelectShard(*options.shard, &episodes);
    shard_manifest->method = options.method;
    shard_manifest->git_revision = GitRevision();
    shard_manifest->config_hash = ConfigHash(options.resolved_config_json);
    shard_manifest->config_json = options.resolved_config_json;
  }
  const size_t count = episodes.size();

  BN_ASSIGN_OR_RETURN(std::unique_ptr<BatchSimulator> sim, BatchSimulator::Create(options.sim, options.batch));
  BN_ASSIGN_OR_RETURN(std::unique_ptr<Policy> policy, options.make_policy(options.batch));
  SceneSetup scenes = options.scenes;
  BN_RETURN_IF_ERROR(ReadDatasetSceneRecord(options.split_file, &scenes));

  // Only now, with everything set up, is the results folder touched: locked first, so that two runs never
  // prepare or write it at once.
  BN_ASSIGN_OR_RETURN(OutputLock lock, OutputLock::Acquire(out_dir));
  BN_ASSIGN_OR_RETURN(ResultsFolderState folder, PrepareResultsFolder(out_dir, options.resume, options.overwrite));
  if (!folder.moved_to.empty()) LogInfo("eval: moved the earlier results of " + out_dir + " into " + folder.moved_to);
  if (shard_manifest && options.resume) BN_RETURN_IF_ERROR(CheckShardManifestMatches(out_dir, *shard_manifest));
  RunManifest manifest = MakeRunManifest(options.resolved_config_json, episodes, dataset.episodes.size(),
                                         options.split_file, options.scenes_dir);
  if (options.resume) {
    BN_ASSIGN_OR_RETURN(std::optional<RunManifest> recorded, ReadRunManifest(out_dir));
    if (recorded) {
      BN_RETURN_IF_ERROR(
          CheckRunContinues(*recorded, options.resolved_config_json, episodes, out_dir, DefaultSchema()));
      manifest.created_utc = recorded->created_utc;
      if (recorded->git_revision != manifest.git_revision) {
        LogInfo("eval: resuming a run started by batchnav " + recorded->git_revision + " with " +
                manifest.git_revision);
      }
    } else if (folder.had_results) {
      return InvalidArgument("--resume: " + out_dir + " holds results but no " + kRunManifestFile +
                             " (made by an older batchnav, or not by batchnav), so nothing shows they come from this "
                             "config and these episodes; use --overwrite to move them aside, or another --out");
    }
  }
  BN_RETURN_IF_ERROR(WriteRunManifest(out_dir, manifest));
  if (shard_manifest) {
    shard_manifest->privileged_controller = policy->privileged();
    BN_RETURN_IF_ERROR(WriteFileBytes((std::filesystem::path(out_dir) / kShardManifestFile).string(),
                                      ShardManifestJson(*shard_manifest)));
  }

  BN_ASSIGN_OR_RETURN(EpisodeLog log, EpisodeLog::Open(out_dir, options.resume));
  std::vector<size_t> pending;  // indices into episodes, in file order
  int64_t resumed = 0;
  for (size_t i = 0; i < count; ++i) {
    if (log.Contains(episodes[i].spec.scene_id, episodes[i].spec.episode_id)) {
      ++resumed;
    } else {
      pending.push_back(i);
    }
  }

  const std::string summary_path = (std::filesystem::path(out_dir) / "summary.json").string();
  if (options.resume && pending.empty()) {
    // A complete run (e.g. a finished shard of a resubmitted SLURM array) keeps its summary and timings.
    if (auto done = CompletedRun(options, manifest.config_hash, log.rows(), count, summary_path)) {
      done->episodes_path = (std::filesystem::path(out_dir) / "episodes.jsonl").string();
      done->no_metric_reason = RunNoMetricReason(options, dataset, shard_manifest, log.rows());
      return *done;
    }
  }

  ScenePool own_pool(options.navmesh, std::move(scenes), options.scenes_dir);
  ScenePool& pool = options.scene_pool ? *options.scene_pool : own_pool;
  const double load_s_before = pool.load_seconds();
  SlotSchedulerOptions schedule;
  schedule.prefer_loaded_scenes = true;  // each scene loaded once, whatever the file order
  schedule.list_name = options.split_file;
  SlotScheduler scheduler(episodes, std::move(pending), &pool, schedule, options.batch);

  std::vector<Action> actions(static_cast<size_t>(options.batch), Action::kStop);
  StageTimes times;
  double io_s = 0;                                        // appending rows
  EvalVis vis(out_dir, options.save_vis, options.batch);  // --save-vis; does nothing when off
  Progress progress(options.progress, options.progress_interval_s, static_cast<int64_t>(count));
  progress.SetResumed(resumed);
  int64_t agent_steps = 0;
  std::vector<EpisodeStartError> errors;

  auto append = [&](const EpisodeRow& row) -> Status {
    const auto t = Clock::now();
    Status s = log.Append(row);
    io_s += SecondsSince(t);
    return s;
  };

  while (scheduler.HasNext() || scheduler.AnyRunning()) {
    if (options.time_limit_s > 0 && SecondsSince(run_start) > options.time_limit_s) break;
    errors.clear();
    BN_RETURN_IF_ERROR(scheduler.Refill(*sim, policy.get(), vis.enabled() ? &vis : nullptr, &times, &errors));
    for (const EpisodeStartError& e : errors) {
      BN_RETURN_IF_ERROR(append(ErrorEpisodeRow(episodes[e.episode].spec, e.message)));
    }
    agent_steps += StepBatch(*sim, policy.get(), actions.data(), ActionSource::kPolicy, &times);
    if (vis.enabled()) vis.OnStep(*sim);
    for (int s : sim->finished()) {
      const EpisodeRow row = FinishedEpisodeRow(*sim, s, policy->Stats(s), scheduler.SecondsRunning(s));
      BN_RETURN_IF_ERROR(append(row));
      if (vis.enabled()) vis.OnFinish(s, *sim, policy.get(), row);
      scheduler.Release(*sim, s);
    }
    progress.Update(log.rows(), agent_steps, SecondsSince(run_start));
  }
  vis.Close(*sim, policy.get());  // episodes a time limit cut short
  const double wall_s = SecondsSince(run_start);
  const double cpu_s = ProcessCpuSeconds() - cpu_start;
  progress.Update(log.rows(), agent_steps, wall_s, /*final=*/true);

  EvalResult result;
  result.summary = Summarize(log.rows(), wall_s);
  result.summary.agent_steps = agent_steps;  // this invocation's steps over this invocation's time
  result.summary.steps_per_s = wall_s > 0 ? static_cast<double>(agent_steps) / wall_s : 0;
  result.privileged_controller = policy->privileged();
  const double scene_load_s = pool.load_seconds() - load_s_before;  // this run's loads (the pool may be shared)
  result.scene_load_s = scene_load_s;
  result.cpu_s = cpu_s;
  result.scene_load_cpu_s = scheduler.scene_load_cpu_s();
  result.table = FormatResultsTable(options.method, result.summary, result.privileged_controller);
  result.episodes_path = (std::filesystem::path(out_dir) / "episodes.jsonl").string();
  result.summary_path = summary_path;
  result.no_metric_reason = RunNoMetricReason(options, dataset, shard_manifest, log.rows());

  RunRecord record;
  record.method = options.method;
  record.privileged_controller = result.privileged_controller;
  record.resumed_episodes = resumed;
  record.threads = options.threads;
  record.batch = options.batch;
  record.git_revision = GitRevision();
  record.config_hash = manifest.config_hash;
  record.config_json = options.resolved_config_json;
  if (shard_manifest) record.shard_json = ShardSummaryJson(*shard_manifest);
  if (options.profile) {
    nlohmann::ordered_json p;
    const std::pair<const char*, double> seconds[] = {
        {"scene_load_s", scene_load_s}, {"reset_s", times.reset},
        {"act_s", times.act},           {"move_s", times.move},
        {"sense_s", times.sense},       {"detect_s", times.detect},
        {"map_s", times.map},           {"plan_s", times.plan},
        {"score_s", times.score},       {"io_s", io_s},
        {"llm_wait_s", times.llm_wait}, {"compute_s", wall_s - times.llm_wait}};
    for (const auto& [key, value] : seconds) p[key] = value;
    // Rates without scene loading, over wall time and over the process's CPU time (every thread): the CPU rate
    // stays comparable when other jobs share the cores.
    const double step_wall_s = wall_s - result.scene_load_s, step_cpu_s = cpu_s - result.scene_load_cpu_s;
    const double per_wall_s = step_wall_s > 0 ? static_cast<double>(agent_steps) / step_wall_s : 0;
    const double per_cpu_s = step_cpu_s > 0 ? static_cast<double>(agent_steps) / step_cpu_s : 0;
    p["cpu_s"] = cpu_s;
    p["scene_load_cpu_s"] = result.scene_load_cpu_s;
    p["agent_steps_per_s"] = per_wall_s;
    p["agent_steps_per_cpu_s"] = per_cpu_s;
    // Process CPU seconds per stage (all threads): what to compare on a shared machine.
    p["act_cpu_s"] = times.cpu.act;
    p["move_cpu_s"] = times.cpu.move;
    p["sense_cpu_s"] = times.cpu.sense;
    p["map_cpu_s"] = times.cpu.map;
    p["plan_cpu_s"] = times.cpu.plan;
    p["score_cpu_s"] = times.cpu.score;
    const std::string policy_profile = policy->ProfileJson();
    if (!policy_profile.empty()) p["policy"] = nlohmann::ordered_json::parse(policy_profile, nullptr, false);
    result.profile_json = p.dump();
    record.profile_json = result.profile_json;
    char buf[768];
    std::snprintf(buf, sizeof(buf),
                  "profile (s): scene load %.2f | reset %.2f (incl. loads) | act %.2f | move %.2f | sense %.2f | "
                  "detect %.2f | map %.2f | plan %.2f | score %.2f | io %.2f | LLM wait (all slots frozen) %.2f of "
                  "%.2f wall\n"
                  "profile: %.1f agent-steps/s wall, %.1f agent-steps per CPU-second (process CPU %.2f s = %.2f cores; "
                  "scene loading left out of both)\n",
                  scene_load_s, times.reset, times.act, times.move, times.sense, times.detect, times.map, times.plan,
                  times.score, io_s, times.llm_wait, wall_s, per_wall_s, per_cpu_s, cpu_s,
                  wall_s > 0 ? cpu_s / wall_s : 0);
    result.table += buf;
  }
  // Replaced in one rename: a crash while writing leaves the previous summary, never half of one.
  BN_RETURN_IF_ERROR(WriteFileBytes(result.summary_path, SummaryJson(result.summary, record)));
  return result;
}

}  // namespace bn
