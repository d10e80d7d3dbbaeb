#include "src/eval/results.h"

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/core/json_depth.h"
#include "src/data/gzip.h"

namespace bn {

using nlohmann::ordered_json;

std::string EpisodeRowToJson(const EpisodeRow& r) {
  ordered_json j;
  j["scene_id"] = r.scene_id;
  j["episode_id"] = r.episode_id;
  j["object_category"] = r.object_category;
  j["success"] = r.success;
  j["spl"] = r.spl;
  j["soft_spl"] = r.soft_spl;
  j["aspl"] = r.aspl;
  j["steps"] = r.steps;
  j["path_length_m"] = r.path_length_m;
  j["geodesic_m"] = r.geodesic_m;
  j["optimal_actions"] = r.optimal_actions;
  j["distance_to_goal_m"] = r.distance_to_goal_m;
  j["failure_cause"] = r.failure_cause;
  j["plans"] = r.plans;
  j["empty_avm_plans"] = r.empty_avm_plans;
  if (r.false_goal_registrations) j["false_goal_registrations"] = *r.false_goal_registrations;
  j["api_calls"] = r.api_calls;
  j["prompt_tokens"] = r.prompt_tokens;
  j["completion_tokens"] = r.completion_tokens;
  j["cost_usd"] = r.cost_usd;
  j["llm_fallbacks"] = r.llm_fallbacks;
  j["llm_retries"] = r.llm_retries;
  j["llm_wait_s"] = r.llm_wait_s;
  j["wall_s"] = r.wall_s;
  j["error"] = r.error ? ordered_json(*r.error) : ordered_json(nullptr);
  // Non-finite distances (unreachable goals) are not valid JSON numbers: nlohmann writes them as null.
  return j.dump();
}

namespace {
double NumberOr(const ordered_json& j, const char* key, double fallback) {
  auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<double>() : fallback;
}
int64_t IntOr(const ordered_json& j, const char* key, int64_t fallback) {
  auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<int64_t>() : fallback;
}
}  // namespace

Result<EpisodeRow> EpisodeRowFromJson(const std::string& line) {
  BN_RETURN_IF_ERROR(CheckJsonNesting(line, "episode row"));
  ordered_json j = ordered_json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return ParseError("not a JSON object");
  if (!j.contains("scene_id") || !j["scene_id"].is_string() || !j.contains("episode_id") ||
      !j["episode_id"].is_string()) {
    return ParseError("missing scene_id or episode_id");
  }
  EpisodeRow r;
  r.scene_id = j["scene_id"].get<std::string>();
  r.episode_id = j["episode_id"].get<std::string>();
  if (j.contains("object_category") && j["object_category"].is_string()) r.object_category = j["object_category"];
  r.success = NumberOr(j, "success", 0);
  r.spl = NumberOr(j, "spl", 0);
  r.soft_spl = NumberOr(j, "soft_spl", 0);
  r.aspl = NumberOr(j, "aspl", 0);
  r.steps = IntOr(j, "steps", 0);
  r.path_length_m = NumberOr(j, "path_length_m", 0);
  r.geodesic_m = NumberOr(j, "geodesic_m", 0);
  r.optimal_actions = IntOr(j, "optimal_actions", -1);
  r.distance_to_goal_m = NumberOr(j, "distance_to_goal_m", 0);
  if (j.contains("failure_cause") && j["failure_cause"].is_string()) r.failure_cause = j["failure_cause"];
  r.plans = IntOr(j, "plans", 0);
  r.empty_avm_plans = IntOr(j, "empty_avm_plans", 0);
  if (j.contains("false_goal_registrations") && j["false_goal_registrations"].is_number()) {
    r.false_goal_registrations = j["false_goal_registrations"].get<int64_t>();
  }
  r.api_calls = IntOr(j, "api_calls", 0);
  r.prompt_tokens = IntOr(j, "prompt_tokens", 0);
  r.completion_tokens = IntOr(j, "completion_tokens", 0);
  r.cost_usd = NumberOr(j, "cost_usd", 0);
  r.llm_fallbacks = IntOr(j, "llm_fallbacks", 0);
  r.llm_retries = IntOr(j, "llm_retries", 0);
  r.llm_wait_s = NumberOr(j, "llm_wait_s", 0);
  r.wall_s = NumberOr(j, "wall_s", 0);
  if (j.contains("error") && j["error"].is_string()) r.error = j["error"].get<std::string>();
  return r;
}

Result<EpisodeLog> EpisodeLog::Open(const std::string& dir, bool resume) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError("cannot create output directory " + dir + ": " + ec.message());
  EpisodeLog log;
  log.path_ = (std::filesystem::path(dir) / "episodes.jsonl").string();
  const bool exists = std::filesystem::exists(log.path_, ec);
  if (exists && !resume) {
    return InvalidArgument(log.path_ + " already exists and is never truncated: resume it, or move it aside first");
  }
  if (exists) {
    BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(log.path_));
    std::string kept;  // the complete, distinct lines
    std::istringstream in(text);
    std::string line;
    int line_number = 0;
    while (std::getline(in, line)) {
      ++line_number;
      if (line.empty()) continue;
      auto row = EpisodeRowFromJson(line);
      if (!row.ok()) {
        if (in.peek() == EOF) break;  // a line torn by a crash: that episode runs again
        return ParseError(log.path_ + ":" + std::to_string(line_number) + ": " + row.status().message());
      }
      if (log.done_.insert(row->Key()).second) {
        log.rows_.push_back(*row);
        kept += line + "\n";
      }
    }
    // A torn last line (or a duplicate) is dropped by writing the kept lines to a new file that replaces the
    // old one in one rename: the rows already there are never at risk.
    if (kept != text) BN_RETURN_IF_ERROR(WriteFileBytes(log.path_, kept));
  }
  log.file_ = std::fopen(log.path_.c_str(), "ab");
  if (!log.file_) return IoError("cannot write " + log.path_ + ": " + std::strerror(errno));
  return log;
}

EpisodeLog::EpisodeLog(EpisodeLog&& o) noexcept
    : path_(std::move(o.path_)), file_(o.file_), rows_(std::move(o.rows_)), done_(std::move(o.done_)) {
  o.file_ = nullptr;
}

EpisodeLog& EpisodeLog::operator=(EpisodeLog&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_);
    file_ = o.file_;
    rows_ = std::move(o.rows_);
    done_ = std::move(o.done_);
    o.file_ = nullptr;
  }
  return *this;
}

EpisodeLog::~EpisodeLog() {
  if (file_) std::fclose(file_);
}

Status EpisodeLog::Append(const EpisodeRow& row) {
  const std::string line = EpisodeRowToJson(row) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    return IoError("cannot append to " + path_ + ": " + std::strerror(errno));
  }
  done_.insert(row.Key());
  rows_.push_back(row);
  return Status::Ok();
}

Result<OutputLock> OutputLock::Acquire(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError("cannot create output directory " + dir + ": " + ec.message());
  const std::string path = (std::filesystem::path(dir) / kOutputLockFile).string();
  // The holder removes the file before it lets go, so a lock taken on a file that is no longer at `path` was
  // taken too late: open the new one.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return IoError("cannot open " + path + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) {
        return InvalidArgument("another batchnav eval is writing into " + dir + " (" + path +
                               " is locked); wait for it to end or stop it first");
      }
      return IoError("cannot lock " + path + ": " + std::strerror(err));
    }
    struct stat held {}, named {};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      return OutputLock(fd, path);
    }
    ::close(fd);
  }
  return IoError("cannot lock " + path + ": it keeps being replaced");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding the lock: a results folder keeps only results
  ::close(fd_);             // closing releases the lock
}

RunSummary Summarize(const std::vector<EpisodeRow>& rows, double wall_s) {
  std::vector<const EpisodeRow*> sorted(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) sorted[i] = &rows[i];
  std::stable_sort(sorted.begin(), sorted.end(), [](const EpisodeRow* a, const EpisodeRow* b) { return a->Key() < b->Key(); });
  RunSummary s;
  s.wall_s = wall_s;
  for (const EpisodeRow* row : sorted) {
    const EpisodeRow& r = *row;
    s.api_calls += r.api_calls;
    s.prompt_tokens += r.prompt_tokens;
    s.completion_tokens += r.completion_tokens;
    s.cost_usd += r.cost_usd;
    s.agent_steps += r.steps;
    s.plans += r.plans;
    s.empty_avm_plans += r.empty_avm_plans;
    s.llm_fallbacks += r.llm_fallbacks;
    s.llm_retries += r.llm_retries;
    s.llm_wait_s += r.llm_wait_s;
    if (r.error) {
      ++s.errors;
      continue;
    }
    ++s.episodes;
    s.success_rate += r.success;
    s.spl += r.spl;
    s.soft_spl += r.soft_spl;
    s.aspl += r.aspl;
    s.mean_steps += static_cast<double>(r.steps);
  }
  if (s.episodes > 0) {
    const double n = static_cast<double>(s.episodes);
    s.success_rate /= n;
    s.spl /= n;
    s.soft_spl /= n;
    s.aspl /= n;
    s.mean_steps /= n;
  }
  s.steps_per_s = wall_s > 0 ? static_cast<double>(s.agent_steps) / wall_s : 0;
  s.empty_avm_rate = s.plans > 0 ? static_cast<double>(s.empty_avm_plans) / static_cast<double>(s.plans) : 0;
  return s;
}

std::string SummaryJson(const RunSummary& s, const RunRecord& record) {
  ordered_json j;
  j["method"] = record.method;
  j["episodes"] = s.episodes;
  j["success_rate"] = s.success_rate;
  j["spl"] = s.spl;
  j["soft_spl"] = s.soft_spl;
  j["aspl"] = s.aspl;
  j["mean_steps"] = s.mean_steps;
  j["api_calls"] = s.api_calls;
  j["prompt_tokens"] = s.prompt_tokens;
  j["completion_tokens"] = s.completion_tokens;
  j["cost_usd"] = s.cost_usd;
  j["wall_s"] = s.wall_s;
  j["agent_steps"] = s.agent_steps;
  j["steps_per_s"] = s.steps_per_s;
  j["empty_avm_rate"] = s.empty_avm_rate;
  j["plans"] = s.plans;
  j["empty_avm_plans"] = s.empty_avm_plans;
  j["llm_fallbacks"] = s.llm_fallbacks;
  j["llm_retries"] = s.llm_retries;
  j["llm_wait_s"] = s.llm_wait_s;
  j["errors"] = s.errors;
  j["privileged_controller"] = record.privileged_controller;
  j["resumed_episodes"] = record.resumed_episodes;
  j["threads"] = record.threads ? ordered_json(*record.threads) : ordered_json(nullptr);
  j["batch"] = record.batch ? ordered_json(*record.batch) : ordered_json(nullptr);
  j["git_revision"] = record.git_revision;
  j["config_hash"] = record.config_hash;
  if (!record.shard_json.empty()) j["shard"] = ordered_json::parse(record.shard_json, nullptr, false);
  j["config"] = ordered_json::parse(record.config_json, nullptr, false);
  if (!record.profile_json.empty()) j["profile"] = ordered_json::parse(record.profile_json, nullptr, false);
  return j.dump(2) + "\n";
}

std::string FormatResultsTable(const std::string& method, const RunSummary& s, bool privileged_controller) {
  char buf[1024];
  std::ostringstream out;
  const std::string name = method + (privileged_controller ? " (GT follower)" : "");
  const long long episodes = static_cast<long long>(s.episodes), errors = static_cast<long long>(s.errors);
  out << "Success (paper Table 1)\n";
  out << "| Method | Episodes | Errors | SR (%) | SPL (%) | SoftSPL (%) | ASPL (%) |\n";
  out << "|---|---|---|---|---|---|---|\n";
  std::snprintf(buf, sizeof(buf), "| %s | %lld | %lld | %.1f | %.1f | %.1f | %.1f |\n", name.c_str(), episodes, errors,
                100 * s.success_rate, 100 * s.spl, 100 * s.soft_spl, 100 * s.aspl);
  out << buf;

  const double all = static_cast<double>(s.episodes + s.errors);
  out << "\nCost and runtime (paper Table 2)\n";
  out << "| Method | API calls | Prompt tokens | Completion tokens | Cost (USD) | USD / episode | Runtime (h) | s / episode | LLM fallbacks | LLM retries |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::snprintf(buf, sizeof(buf), "| %s | %lld | %lld | %lld | %.2f | %.4f | %.3f | %.2f | %lld | %lld |\n", name.c_str(),
                static_cast<long long>(s.api_calls), static_cast<long long>(s.prompt_tokens),
                static_cast<long long>(s.completion_tokens), s.cost_usd, all > 0 ? s.cost_usd / all : 0.0, s.wall_s / 3600.0,
                all > 0 ? s.wall_s / all : 0.0, static_cast<long long>(s.llm_fallbacks), static_cast<long long>(s.llm_retries));
  out << buf;

  out << "\nEmpty action value maps (paper Table 5)\n";
  out << "| Method | Plans | Empty AVMs | Empty AVM (%) |\n";
  out << "|---|---|---|---|\n";
  std::snprintf(buf, sizeof(buf), "| %s | %lld | %lld | %.1f |\n", name.c_str(), static_cast<long long>(s.plans),
                static_cast<long long>(s.empty_avm_plans), 100 * s.empty_avm_rate);
  out << buf;
  std::snprintf(buf, sizeof(buf), "\nagent steps: %lld (%.0f steps/s), mean steps per episode: %.1f, runtime %.1f min\n",
                static_cast<long long>(s.agent_steps), s.steps_per_s, s.mean_steps, s.wall_s / 60.0);
  out << buf;
  return out.str();
}

}  // namespace bn
