#pragma once
// Result files of `batchnav eval` (ARCHITECTURE §3): episodes.jsonl appended and flushed per episode,
// summary.json at the end, and the printed tables in the layouts of the paper's Tables 1, 2 and 5.
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "src/core/status.h"
#include "src/eval/stats.h"

namespace bn {

// One finished (or failed) episode. Field names are the jsonl keys.
struct EpisodeRow {
  std::string scene_id;
  std::string episode_id;
  std::string object_category;
  double success = 0, spl = 0, soft_spl = 0, aspl = 0;
  int64_t steps = 0;
  double path_length_m = 0;
  double geodesic_m = 0;          // d0 recomputed at reset
  int64_t optimal_actions = -1;   // greedy-follower actions incl. STOP, -1 unknown
  double distance_to_goal_m = 0;  // at the end of the episode
  std::string failure_cause;      // success | timeout | bad_stop | false_detection_stop | never_saw_target |
                                  // saw_target_not_reached | error
  int64_t plans = 0, empty_avm_plans = 0;
  // Goals the policy registered from a false detection; only in rows of a run with a detector model
  // (perception.detector: noisy), so GT rows stay as they were.
  std::optional<int64_t> false_goal_registrations;
  int64_t api_calls = 0, prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0;
  int64_t llm_fallbacks = 0, llm_retries = 0;
  double llm_wait_s = 0;
  double wall_s = 0;                 // timing: the only field allowed to differ between identical runs
  std::optional<std::string> error;  // null unless the episode failed

  // Key identifying the episode across runs (for --resume).
  std::pair<std::string, std::string> Key() const { return {scene_id, episode_id}; }
};

std::string EpisodeRowToJson(const EpisodeRow& row);
Result<EpisodeRow> EpisodeRowFromJson(const std::string& line);

// An episodes.jsonl file's rows and their lines, in file order. A torn last line (a run killed while writing)
// is dropped; any other line that is not a row is an error naming path:line.
struct EpisodeFile {
  std::vector<EpisodeRow> rows;
  std::vector<std::string> lines;
};
Result<EpisodeFile> ReadEpisodeFile(const std::string& path);
// The same for the file's text (`path` only names it in errors).
Result<EpisodeFile> ParseEpisodeFile(const std::string& path, const std::string& text);

// Appends rows to <dir>/episodes.jsonl, flushing each one, so a crash or Ctrl-C loses nothing.
class EpisodeLog {
 public:
  // resume=true reads an existing file (a torn last line or a duplicate row is dropped by replacing the file
  // atomically with its complete rows) and appends; resume=false refuses an existing file (never truncated).
  static Result<EpisodeLog> Open(const std::string& dir, bool resume);
  EpisodeLog(EpisodeLog&& other) noexcept;
  EpisodeLog& operator=(EpisodeLog&& other) noexcept;
  ~EpisodeLog();

  const std::vector<EpisodeRow>& rows() const { return rows_; }
  bool Contains(const std::string& scene_id, const std::string& episode_id) const {
    return done_.count({scene_id, episode_id}) > 0;
  }
  Status Append(const EpisodeRow& row);

 private:
  EpisodeLog() = default;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<EpisodeRow> rows_;
  std::set<std::pair<std::string, std::string>> done_;
};

// An exclusive lock on a results folder (<dir>/eval.lock, flock; the file exists only while held) held while a
// run writes there, so two runs (e.g. a resubmitted SLURM task and one still running) never append to the same
// episodes.jsonl.
inline constexpr const char* kOutputLockFile = "eval.lock";
class OutputLock {
 public:
  static Result<OutputLock> Acquire(const std::string& dir);
  OutputLock(OutputLock&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) { other.fd_ = -1; }
  OutputLock& operator=(OutputLock&&) = delete;
  ~OutputLock();  // removes <dir>/eval.lock, then releases it

 private:
  OutputLock(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

// Means over one group of episodes (a run, or one object category of it). NaN when no episode of the
// group produced a metric (none, or every one an error row): summary.json writes null, tables "no episodes".
struct GroupMetrics {
  int64_t episodes = 0, errors = 0;  // episodes with metrics, error rows
  double success_rate = 0, spl = 0, soft_spl = 0, aspl = 0, mean_steps = 0;
  bool has_metrics() const { return episodes > 0; }
};

struct CategorySummary {
  std::string category;
  GroupMetrics metrics;
};

// The run's means (over the episodes without error; NaN without metrics) are the GroupMetrics part.
struct RunSummary : GroupMetrics {
  // 95 % percentile bootstrap intervals over the episodes in canonical order (ci_options).
  stats::Interval success_rate_ci, spl_ci, soft_spl_ci, aspl_ci;
  stats::BootstrapOptions ci_options;
  int64_t api_calls = 0, prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0;
  double wall_s = 0;  // wall time of the run (this invocation plus resumed parts)
  int64_t agent_steps = 0;
  double steps_per_s = 0;
  int64_t plans = 0, empty_avm_plans = 0;
  double empty_avm_rate = 0;  // empty_avm_plans / plans over all episodes
  int64_t llm_fallbacks = 0, llm_retries = 0;
  double llm_wait_s = 0;  // summed over episodes (each episode's time frozen waiting for replies)
  // Episodes per failure cause: the known causes (KnownFailureCauses) always, with zeros, then any other
  // cause found in the rows, by name. Error rows count as "error".
  std::vector<std::pair<std::string, int64_t>> failure_causes;
  std::vector<CategorySummary> categories;  // by category name; includes categories with only error rows
};

// The cost, step and LLM counters of a RunSummary in the order summary.json writes them; study.json's cells
// write the same list. Exactly one of the two members is set.
struct RunCounter {
  const char* name;
  int64_t RunSummary::*count = nullptr;
  double RunSummary::*value = nullptr;
};
const std::vector<RunCounter>& RunCounters();
// Sets RunCounters() of `s` in the JSON object *j (nlohmann's json or ordered_json), in that order.
template <class Json>
void WriteRunCounters(const RunSummary& s, Json* j) {
  for (const RunCounter& c : RunCounters()) (*j)[c.name] = c.count ? Json(s.*c.count) : Json(s.*c.value);
}

// success, bad_stop, never_saw_target, saw_target_not_reached, timeout, error: the order of tables and plots.
const std::vector<std::string>& KnownFailureCauses();

// The rows sorted by (scene_id, episode_id): the order the bootstrap resamples in, so that intervals do not
// depend on the order episodes finished in (threads, batch, resume).
std::vector<EpisodeRow> CanonicalOrder(std::vector<EpisodeRow> rows);

// Means over the rows without error; errors are counted. wall_s is the run's wall time. The sums (and the
// bootstrap) run over the rows in CanonicalOrder, whatever order they come in, so a merge of shards gives the same
// numbers, to the last bit, as one unsharded run (whose rows are in finishing order).
RunSummary Summarize(const std::vector<EpisodeRow>& rows, double wall_s, const stats::BootstrapOptions& ci = {});

// Why a run has no metric, "" when it has one: "no episode finished" for no rows, else "all N episodes failed:"
// with the distinct error messages, most frequent first (at most three, then how many more).
std::string NoMetricReason(const std::vector<EpisodeRow>& rows);

// What summary.json records besides the metrics of RunSummary.
struct RunRecord {
  std::string method;
  bool privileged_controller = false;
  int64_t resumed_episodes = 0;
  std::optional<int> threads, batch;  // null in a merge of shards that used different values
  std::string git_revision;
  std::string config_hash;         // ConfigHash of the resolved config (run_manifest.h)
  std::string config_json = "{}";  // the resolved config
  std::string profile_json;        // per-stage seconds (--profile); "" = none
  std::string shard_json;          // the shard of a sharded run ({"index", "count", ...}); "" = none
};

// The text of summary.json (ARCHITECTURE §3): every run, sharded or merged, writes it with this function.
std::string SummaryJson(const RunSummary& summary, const RunRecord& record);

// Three tables in the paper's layouts: Table 1 (SR, SPL, ASPL; "GT follower" marks the privileged
// controller), Table 2 (API cost, tokens and runtime) and Table 5 (the empty action-value-map rate), then the
// failure causes and the per-category metrics.
std::string FormatResultsTable(const std::string& method, const RunSummary& summary, bool privileged_controller);

// The live progress line of `eval`: episodes done, running SR/SPL, throughput, elapsed time and an ETA from
// this invocation's finished episodes (none before the first has finished).
struct ProgressState {
  int64_t done = 0, total = 0, resumed = 0;  // rows written (resumed ones included), selected, resumed
  int64_t with_metrics = 0;                  // rows without error, for SR/SPL
  double success_sum = 0, spl_sum = 0;
  int64_t agent_steps = 0;  // this invocation's
  double elapsed_s = 0;     // this invocation's
};
std::string FormatProgressLine(const ProgressState& state);

}  // namespace bn
