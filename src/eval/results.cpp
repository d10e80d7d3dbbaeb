#include "src/eval/results.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>
#include <variant>

#include "src/core/json_depth.h"
#include "src/data/gzip.h"

namespace bn {

using nlohmann::ordered_json;

namespace {

// One episodes.jsonl field and the EpisodeRow member it holds, in the row's order: the writer and the reader
// both go through this list.
struct RowField {
  const char* name;
  std::variant<std::string EpisodeRow::*, double EpisodeRow::*, int64_t EpisodeRow::*,
               std::optional<int64_t> EpisodeRow::*, std::optional<std::string> EpisodeRow::*>
      member;
};

const std::vector<RowField>& RowFields() {
  static const std::vector<RowField> fields = {
      {"scene_id", &EpisodeRow::scene_id},
      {"episode_id", &EpisodeRow::episode_id},
      {"object_category", &EpisodeRow::object_category},
      {"success", &EpisodeRow::success},
      {"spl", &EpisodeRow::spl},
      {"soft_spl", &EpisodeRow::soft_spl},
      {"aspl", &EpisodeRow::aspl},
      {"steps", &EpisodeRow::steps},
      {"path_length_m", &EpisodeRow::path_length_m},
      {"geodesic_m", &EpisodeRow::geodesic_m},
      {"optimal_actions", &EpisodeRow::optimal_actions},
      {"distance_to_goal_m", &EpisodeRow::distance_to_goal_m},
      {"failure_cause", &EpisodeRow::failure_cause},
      {"plans", &EpisodeRow::plans},
      {"empty_avm_plans", &EpisodeRow::empty_avm_plans},
      {"false_goal_registrations", &EpisodeRow::false_goal_registrations},
      {"api_calls", &EpisodeRow::api_calls},
      {"prompt_tokens", &EpisodeRow::prompt_tokens},
      {"completion_tokens", &EpisodeRow::completion_tokens},
      {"cost_usd", &EpisodeRow::cost_usd},
      {"llm_fallbacks", &EpisodeRow::llm_fallbacks},
      {"llm_retries", &EpisodeRow::llm_retries},
      {"llm_wait_s", &EpisodeRow::llm_wait_s},
      {"wall_s", &EpisodeRow::wall_s},
      {"error", &EpisodeRow::error},
  };
  return fields;
}

}  // namespace

std::string EpisodeRowToJson(const EpisodeRow& r) {
  ordered_json j;
  for (const RowField& f : RowFields()) {
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(r.*member)>;
          if constexpr (std::is_same_v<T, std::optional<int64_t>>) {
            // Only rows of a run with a detector model carry it, so GT rows stay as they were.
            if (r.*member) j[f.name] = *(r.*member);
          } else if constexpr (std::is_same_v<T, std::optional<std::string>>) {
            j[f.name] = r.*member ? ordered_json(*(r.*member)) : ordered_json(nullptr);
          } else {
            j[f.name] = r.*member;
          }
        },
        f.member);
  }
  // Non-finite distances (unreachable goals) are not valid JSON numbers: nlohmann writes them as null.
  return j.dump();
}

Result<EpisodeRow> EpisodeRowFromJson(const std::string& line) {
  BN_RETURN_IF_ERROR(CheckJsonNesting(line, "episode row"));
  ordered_json j = ordered_json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return ParseError("not a JSON object");
  if (!j.contains("scene_id") || !j["scene_id"].is_string() || !j.contains("episode_id") ||
      !j["episode_id"].is_string()) {
    return ParseError("missing scene_id or episode_id");
  }
  // A field that is missing or of another type keeps EpisodeRow's default.
  EpisodeRow r;
  for (const RowField& f : RowFields()) {
    auto it = j.find(f.name);
    if (it == j.end()) continue;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(r.*member)>;
          if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, std::optional<std::string>>) {
            if (it->is_string()) r.*member = it->template get<std::string>();
          } else if constexpr (std::is_same_v<T, std::optional<int64_t>>) {
            if (it->is_number()) r.*member = it->template get<int64_t>();
          } else {
            if (it->is_number()) r.*member = it->template get<T>();
          }
        },
        f.member);
  }
  return r;
}

Result<EpisodeFile> ParseEpisodeFile(const std::string& path, const std::string& text) {
  EpisodeFile file;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    auto row = EpisodeRowFromJson(line);
    if (!row.ok()) {
      if (in.peek() == EOF) break;  // a line torn by a crash
      return ParseError(path + ":" + std::to_string(line_number) + ": " + row.status().message());
    }
    file.rows.push_back(std::move(*row));
    file.lines.push_back(line);
  }
  return file;
}

Result<EpisodeFile> ReadEpisodeFile(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(path));
  return ParseEpisodeFile(path, text);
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
    BN_ASSIGN_OR_RETURN(EpisodeFile file,
                        ParseEpisodeFile(log.path_, text));  // a torn last line: that episode runs again
    std::string kept;                                        // the complete, distinct lines
    for (size_t i = 0; i < file.rows.size(); ++i) {
      if (log.done_.insert(file.rows[i].Key()).second) {
        log.rows_.push_back(std::move(file.rows[i]));
        kept += file.lines[i] + "\n";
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
    struct stat held {
    }, named{};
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

const std::vector<std::string>& KnownFailureCauses() {
  static const std::vector<std::string> causes{"success", "bad_stop", "never_saw_target", "saw_target_not_reached",
                                               "timeout", "error"};
  return causes;
}

std::vector<EpisodeRow> CanonicalOrder(std::vector<EpisodeRow> rows) {
  std::stable_sort(rows.begin(), rows.end(),
                   [](const EpisodeRow& a, const EpisodeRow& b) { return a.Key() < b.Key(); });
  return rows;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Means of the rows without error (in any order: sums); NaN when there are none.
GroupMetrics MeansOf(const std::vector<const EpisodeRow*>& rows) {
  GroupMetrics m;
  for (const EpisodeRow* r : rows) {
    if (r->error) {
      ++m.errors;
      continue;
    }
    ++m.episodes;
    m.success_rate += r->success;
    m.spl += r->spl;
    m.soft_spl += r->soft_spl;
    m.aspl += r->aspl;
    m.mean_steps += static_cast<double>(r->steps);
  }
  const double n = m.episodes > 0 ? static_cast<double>(m.episodes) : kNaN;
  m.success_rate /= n;
  m.spl /= n;
  m.soft_spl /= n;
  m.aspl /= n;
  m.mean_steps /= n;
  return m;
}

}  // namespace

RunSummary Summarize(const std::vector<EpisodeRow>& rows, double wall_s, const stats::BootstrapOptions& ci) {
  // Sums and the bootstrap run over the rows sorted by (scene_id, episode_id), whatever order they come in, so a
  // merge of shards gives the same numbers, to the last bit, as one unsharded run (whose rows are in finishing
  // order).
  std::vector<const EpisodeRow*> sorted(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) sorted[i] = &rows[i];
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const EpisodeRow* a, const EpisodeRow* b) { return a->Key() < b->Key(); });
  RunSummary s;
  s.wall_s = wall_s;
  s.ci_options = ci;
  std::map<std::string, std::vector<const EpisodeRow*>> by_category;
  std::map<std::string, int64_t> causes;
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
    by_category[r.object_category].push_back(&r);
    ++causes[r.error ? std::string("error") : r.failure_cause];
  }
  static_cast<GroupMetrics&>(s) = MeansOf(sorted);
  for (const auto& [category, members] : by_category) s.categories.push_back({category, MeansOf(members)});
  for (const std::string& cause : KnownFailureCauses()) {
    auto it = causes.find(cause);
    s.failure_causes.emplace_back(cause, it == causes.end() ? 0 : it->second);
    if (it != causes.end()) causes.erase(it);
  }
  for (const auto& [cause, count] : causes) s.failure_causes.emplace_back(cause, count);

  std::vector<double> success, spl, soft_spl, aspl;
  for (const EpisodeRow* r : sorted) {
    if (r->error) continue;
    success.push_back(r->success);
    spl.push_back(r->spl);
    soft_spl.push_back(r->soft_spl);
    aspl.push_back(r->aspl);
  }
  const std::vector<stats::Interval> cis = stats::BootstrapMeanCis({success, spl, soft_spl, aspl}, ci);
  s.success_rate_ci = cis[0];
  s.spl_ci = cis[1];
  s.soft_spl_ci = cis[2];
  s.aspl_ci = cis[3];
  s.steps_per_s = wall_s > 0 ? static_cast<double>(s.agent_steps) / wall_s : 0;
  s.empty_avm_rate = s.plans > 0 ? static_cast<double>(s.empty_avm_plans) / static_cast<double>(s.plans) : 0;
  return s;
}

std::string NoMetricReason(const std::vector<EpisodeRow>& rows) {
  if (rows.empty()) return "no episode finished";
  std::map<std::string, int64_t> messages;
  for (const auto& r : rows) {
    if (!r.error) return "";
    ++messages[*r.error];
  }
  std::vector<std::pair<std::string, int64_t>> ordered(messages.begin(), messages.end());
  std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out = "all " + std::to_string(rows.size()) + " episodes failed: ";
  const size_t shown = std::min<size_t>(ordered.size(), 3);
  for (size_t i = 0; i < shown; ++i) {
    if (i > 0) out += "; ";
    if (ordered.size() > 1 || ordered[i].second != static_cast<int64_t>(rows.size())) {
      out += std::to_string(ordered[i].second) + " x ";
    }
    out += ordered[i].first;
  }
  if (ordered.size() > shown) out += "; and " + std::to_string(ordered.size() - shown) + " other errors";
  return out;
}

namespace {

// nlohmann writes NaN (no metric) as null.
ordered_json MetricsJson(const GroupMetrics& m) {
  return {{"episodes", m.episodes}, {"errors", m.errors}, {"success_rate", m.success_rate}, {"spl", m.spl},
          {"soft_spl", m.soft_spl}, {"aspl", m.aspl},     {"mean_steps", m.mean_steps}};
}

ordered_json IntervalJson(const stats::Interval& ci) { return ordered_json::array({ci.lo, ci.hi}); }

ordered_json CausesJson(const std::vector<std::pair<std::string, int64_t>>& failure_causes) {
  ordered_json causes = ordered_json::object();
  for (const auto& [cause, count] : failure_causes) causes[cause] = count;
  return causes;
}

}  // namespace

const std::vector<RunCounter>& RunCounters() {
  static const std::vector<RunCounter> counters = {
      {"api_calls", &RunSummary::api_calls},
      {"prompt_tokens", &RunSummary::prompt_tokens},
      {"completion_tokens", &RunSummary::completion_tokens},
      {"cost_usd", nullptr, &RunSummary::cost_usd},
      {"wall_s", nullptr, &RunSummary::wall_s},
      {"agent_steps", &RunSummary::agent_steps},
      {"steps_per_s", nullptr, &RunSummary::steps_per_s},
      {"empty_avm_rate", nullptr, &RunSummary::empty_avm_rate},
      {"plans", &RunSummary::plans},
      {"empty_avm_plans", &RunSummary::empty_avm_plans},
      {"llm_fallbacks", &RunSummary::llm_fallbacks},
      {"llm_retries", &RunSummary::llm_retries},
      {"llm_wait_s", nullptr, &RunSummary::llm_wait_s},
  };
  return counters;
}

std::string SummaryJson(const RunSummary& s, const RunRecord& record) {
  ordered_json j;
  j["method"] = record.method;
  j.update(MetricsJson(s));
  j["success_rate_ci"] = IntervalJson(s.success_rate_ci);
  j["spl_ci"] = IntervalJson(s.spl_ci);
  j["soft_spl_ci"] = IntervalJson(s.soft_spl_ci);
  j["aspl_ci"] = IntervalJson(s.aspl_ci);
  j["ci"] = {{"method", "percentile bootstrap over episodes (sorted by scene_id, episode_id)"},
             {"confidence", s.ci_options.confidence},
             {"resamples", s.ci_options.resamples},
             {"seed", s.ci_options.seed}};
  WriteRunCounters(s, &j);
  j["failure_causes"] = CausesJson(s.failure_causes);
  ordered_json categories = ordered_json::object();
  for (const auto& c : s.categories) categories[c.category] = MetricsJson(c.metrics);
  j["per_category"] = categories;
  j["privileged_controller"] = record.privileged_controller;
  j["resumed_episodes"] = record.resumed_episodes;
  j["threads"] = record.threads ? ordered_json(*record.threads) : ordered_json(nullptr);
  j["batch"] = record.batch ? ordered_json(*record.batch) : ordered_json(nullptr);
  j["git_revision"] = record.git_revision;
  j["config_hash"] = record.config_hash;
  if (!record.shard_json.empty()) j["shard"] = ordered_json::parse(record.shard_json, nullptr, false);
  j["config"] = ordered_json::parse(record.config_json, nullptr, false);
  if (!record.profile_json.empty()) j["profile"] = ordered_json::parse(record.profile_json, nullptr, false);
  // Invalid UTF-8 (in a config string, say) is replaced rather than thrown on.
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

namespace {

std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  return buf;
}

// "45.0 [41.2, 48.9]" (percent), or just "45.0" without an interval.
std::string PercentCell(double value, const stats::Interval* ci = nullptr) {
  if (std::isnan(value)) return "-";
  if (!ci || std::isnan(ci->lo)) return Printf("%.1f", 100 * value);
  return Printf("%.1f [%.1f, %.1f]", 100 * value, 100 * ci->lo, 100 * ci->hi);
}

std::string Duration(double seconds) {
  const long long s = static_cast<long long>(std::llround(std::max(seconds, 0.0)));
  if (s < 60) return Printf("%llds", s);
  if (s < 3600) return Printf("%lldm%02llds", s / 60, s % 60);
  return Printf("%lldh%02lldm%02llds", s / 3600, s / 60 % 60, s % 60);
}

}  // namespace

std::string FormatResultsTable(const std::string& method, const RunSummary& s, bool privileged_controller) {
  std::ostringstream out;
  const std::string name = method + (privileged_controller ? " (GT follower)" : "");
  const long long episodes = static_cast<long long>(s.episodes), errors = static_cast<long long>(s.errors);
  out << "Success (paper Table 1; 95 % bootstrap intervals over episodes)\n";
  out << "| Method | Episodes | Errors | SR (%) | SPL (%) | SoftSPL (%) | ASPL (%) |\n";
  out << "|---|---|---|---|---|---|---|\n";
  if (s.has_metrics()) {
    out << Printf("| %s | %lld | %lld | ", name.c_str(), episodes, errors)
        << PercentCell(s.success_rate, &s.success_rate_ci) << " | " << PercentCell(s.spl, &s.spl_ci) << " | "
        << PercentCell(s.soft_spl, &s.soft_spl_ci) << " | " << PercentCell(s.aspl, &s.aspl_ci) << " |\n";
  } else {
    out << Printf("| %s | 0 | %lld | no episodes | - | - | - |\n", name.c_str(), errors);
  }

  const double all = static_cast<double>(s.episodes + s.errors);
  out << "\nCost and runtime (paper Table 2)\n";
  out << "| Method | API calls | Prompt tokens | Completion tokens | Cost (USD) | USD / episode | Runtime (h) | s / episode | LLM fallbacks | LLM retries |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|\n";
  out << Printf("| %s | %lld | %lld | %lld | %.2f | %.4f | %.3f | %.2f | %lld | %lld |\n", name.c_str(),
                static_cast<long long>(s.api_calls), static_cast<long long>(s.prompt_tokens),
                static_cast<long long>(s.completion_tokens), s.cost_usd, all > 0 ? s.cost_usd / all : 0.0,
                s.wall_s / 3600.0, all > 0 ? s.wall_s / all : 0.0, static_cast<long long>(s.llm_fallbacks),
                static_cast<long long>(s.llm_retries));

  out << "\nEmpty action value maps (paper Table 5)\n";
  out << "| Method | Plans | Empty AVMs | Empty AVM (%) |\n";
  out << "|---|---|---|---|\n";
  out << Printf("| %s | %lld | %lld | %.1f |\n", name.c_str(), static_cast<long long>(s.plans),
                static_cast<long long>(s.empty_avm_plans), 100 * s.empty_avm_rate);

  out << "\nFailure causes (episodes)\n| Method |";
  for (const auto& [cause, count] : s.failure_causes) out << " " << cause << " |";
  out << "\n|---|";
  for (size_t i = 0; i < s.failure_causes.size(); ++i) out << "---|";
  out << "\n| " << name << " |";
  for (const auto& [cause, count] : s.failure_causes) out << " " << count << " |";
  out << "\n";

  if (!s.categories.empty()) {
    out << "\nPer object category\n";
    out << "| Category | Episodes | Errors | SR (%) | SPL (%) | SoftSPL (%) | ASPL (%) | Mean steps |\n";
    out << "|---|---|---|---|---|---|---|---|\n";
    for (const auto& c : s.categories) {
      const GroupMetrics& m = c.metrics;
      out << Printf("| %s | %lld | %lld | ", c.category.empty() ? "(none)" : c.category.c_str(),
                    static_cast<long long>(m.episodes), static_cast<long long>(m.errors));
      if (m.has_metrics()) {
        out << PercentCell(m.success_rate) << " | " << PercentCell(m.spl) << " | " << PercentCell(m.soft_spl) << " | "
            << PercentCell(m.aspl) << " | " << Printf("%.1f", m.mean_steps) << " |\n";
      } else {
        out << "no episodes | - | - | - | - |\n";
      }
    }
  }
  out << Printf("\nagent steps: %lld (%.0f steps/s), ", static_cast<long long>(s.agent_steps), s.steps_per_s);
  out << (s.has_metrics() ? Printf("mean steps per episode: %.1f", s.mean_steps) : std::string("no episodes"));
  out << Printf(", runtime %.1f min\n", s.wall_s / 60.0);
  return out.str();
}

std::string FormatProgressLine(const ProgressState& p) {
  std::string line = Printf("episodes %lld/%lld  ", static_cast<long long>(p.done), static_cast<long long>(p.total));
  if (p.with_metrics > 0) {
    const double n = static_cast<double>(p.with_metrics);
    line += Printf("SR %.3f  SPL %.3f  ", p.success_sum / n, p.spl_sum / n);
  } else {
    line += "SR -  SPL -  ";
  }
  line +=
      Printf("%.0f agent-steps/s  elapsed %s  ETA ",
             p.elapsed_s > 0 ? static_cast<double>(p.agent_steps) / p.elapsed_s : 0.0, Duration(p.elapsed_s).c_str());
  // Only this invocation's finished episodes say how fast the rest will go.
  const int64_t finished_here = p.done - p.resumed;
  if (finished_here > 0 && p.elapsed_s > 0) {
    line += Duration(static_cast<double>(p.total - p.done) * p.elapsed_s / static_cast<double>(finished_here));
  } else {
    line += "-";
  }
  return line;
}

}  // namespace bn
