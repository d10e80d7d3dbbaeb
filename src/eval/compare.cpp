#include "src/eval/compare.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "src/core/json_depth.h"
#include "src/data/gzip.h"
#include "src/eval/shard.h"

namespace bn {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

using Key = std::pair<std::string, std::string>;

std::string NotARun(const std::string& path, const std::string& why) {
  return path + " is not a batchnav run: " + why +
         " (a run folder holds the summary.json and episodes.jsonl that `batchnav eval` writes)";
}

// The folder's own name: "results/fpe/" -> "fpe".
std::string FolderName(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") {
    std::error_code ec;
    name = fs::weakly_canonical(fs::absolute(path), ec).filename().string();
  }
  return name.empty() ? path : name;
}

// "x is not a batchnav run: ..." with what the folder holds instead, for a folder without summary.json.
std::string MissingSummary(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(path) / "episodes.jsonl", ec)) {
    return NotARun(path,
                   "it has episodes.jsonl but no summary.json (a run stopped before its end? `batchnav eval "
                   "--resume` finishes it and writes summary.json)");
  }
  std::vector<std::string> shards;
  for (const auto& entry : fs::directory_iterator(fs::path(path) / "shards", ec)) {
    if (entry.is_directory(ec) && ParseShardName(entry.path().filename().string()).ok()) {
      shards.push_back(entry.path().filename().string());
    }
  }
  if (!shards.empty()) {
    std::sort(shards.begin(), shards.end());
    return NotARun(path, "it holds the shards of a sharded run (shards/" + shards.front() +
                             (shards.size() > 1 ? ", ..." : "") + ") but not their merge; `batchnav merge " + path +
                             "` merges them into one run there");
  }
  return NotARun(path, "no summary.json");
}

// A study folder: what `batchnav study` writes (study.json, cells/).
bool IsStudyFolder(const std::string& path) {
  std::error_code ec;
  return !fs::exists(fs::path(path) / "summary.json", ec) &&
         (fs::is_regular_file(fs::path(path) / "study.json", ec) || fs::is_directory(fs::path(path) / "cells", ec));
}

// The study's cell folders in its cell order, and the index of its baseline cell (SIZE_MAX when unknown).
Result<std::pair<std::vector<std::string>, size_t>> StudyCells(const std::string& study) {
  const fs::path root(study);
  std::vector<std::string> cells;
  size_t baseline = std::numeric_limits<size_t>::max();
  std::error_code ec;
  const fs::path json_path = root / "study.json";
  if (fs::is_regular_file(json_path, ec)) {
    BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(json_path.string()));
    BN_RETURN_IF_ERROR(CheckJsonNesting(text, json_path.string()));
    const ordered_json j = ordered_json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object() || !j.contains("cells") || !j["cells"].is_array()) {
      return ParseError(json_path.string() + " is not a study.json of `batchnav study` (no \"cells\" list)");
    }
    const std::string baseline_arm =
        j.contains("baseline") && j["baseline"].is_string() ? j["baseline"].get<std::string>() : "";
    for (const ordered_json& cell : j["cells"]) {
      if (!cell.is_object() || !cell.contains("cell") || !cell["cell"].is_string()) {
        return ParseError(json_path.string() + ": a cells entry has no \"cell\" name");
      }
      const std::string name = cell["cell"];
      if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
        return ParseError(json_path.string() + ": cell name '" + name + "' is not a folder name");
      }
      const bool is_baseline_arm = cell.contains("arm") && cell["arm"].is_string() && cell["arm"] == baseline_arm;
      if (is_baseline_arm && baseline == std::numeric_limits<size_t>::max()) baseline = cells.size();
      cells.push_back((root / "cells" / name).string());
    }
  } else {
    // A study that has not written study.json yet (still running its first cells): the cell folders by name.
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(root / "cells", ec)) {
      if (entry.is_directory(ec)) names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) cells.push_back((root / "cells" / name).string());
  }
  if (cells.empty()) return InvalidArgument("study folder " + study + " holds no cells (cells/ is empty)");
  return std::make_pair(std::move(cells), baseline);
}

}  // namespace

Result<RunFolder> LoadRunFolder(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    return NotFound(fs::exists(path, ec) ? NotARun(path, "not a folder") : path + ": no such folder");
  }
  const std::string summary_path = (fs::path(path) / "summary.json").string();
  const std::string episodes_path = (fs::path(path) / "episodes.jsonl").string();
  if (!fs::is_regular_file(summary_path, ec)) return InvalidArgument(MissingSummary(path));
  if (!fs::is_regular_file(episodes_path, ec)) return InvalidArgument(NotARun(path, "no episodes.jsonl"));

  RunFolder run;
  run.path = path;
  run.name = FolderName(path);
  {
    std::ifstream in(summary_path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    run.summary_json = text.str();
  }
  BN_RETURN_IF_ERROR(CheckJsonNesting(run.summary_json, summary_path));
  const ordered_json summary = ordered_json::parse(run.summary_json, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded() || !summary.is_object()) {
    return ParseError(NotARun(path, summary_path + " is not a JSON object"));
  }
  if (!summary.contains("episodes") || !summary["episodes"].is_number()) {
    return ParseError(NotARun(path, summary_path + " has no numeric \"episodes\" field"));
  }
  if (summary.contains("method") && summary["method"].is_string()) run.method = summary["method"];
  if (summary.contains("privileged_controller") && summary["privileged_controller"].is_boolean()) {
    run.privileged_controller = summary["privileged_controller"];
  }
  if (summary.contains("wall_s") && summary["wall_s"].is_number()) run.wall_s = summary["wall_s"];

  BN_ASSIGN_OR_RETURN(EpisodeFile file, ReadEpisodeFile(episodes_path));
  std::map<Key, size_t> seen;
  for (size_t i = 0; i < file.rows.size(); ++i) {
    auto [it, inserted] = seen.emplace(file.rows[i].Key(), i);
    if (!inserted) {
      return InvalidArgument(episodes_path + ": episode " + file.rows[i].episode_id + " of scene " +
                             file.rows[i].scene_id + " appears twice (rows " + std::to_string(it->second + 1) +
                             " and " + std::to_string(i + 1) + ")");
    }
  }
  run.rows = std::move(file.rows);
  return run;
}

Result<std::vector<RunFolder>> LoadRunFolders(const std::vector<std::string>& paths) {
  std::vector<RunFolder> runs;
  std::map<std::string, int> name_count;
  for (const std::string& path : paths) {
    if (!IsStudyFolder(path)) {
      BN_ASSIGN_OR_RETURN(RunFolder run, LoadRunFolder(path));
      ++name_count[run.name];
      runs.push_back(std::move(run));
      continue;
    }
    BN_ASSIGN_OR_RETURN(auto cells, StudyCells(path));
    for (size_t i = 0; i < cells.first.size(); ++i) {
      auto run = LoadRunFolder(cells.first[i]);
      if (!run.ok()) {
        return Status(run.status().code(), "study " + path + ", cell " + fs::path(cells.first[i]).filename().string() +
                                               ": " + run.status().message());
      }
      run->study = path;
      run->study_baseline = i == cells.second;
      ++name_count[run->name];
      runs.push_back(std::move(*run));
    }
  }
  for (RunFolder& run : runs) {
    if (name_count[run.name] > 1) run.name = run.path;
  }
  return runs;
}

namespace {

struct Columns {
  std::vector<double> success, spl, soft_spl, aspl;
};

Columns ColumnsOf(const std::vector<const EpisodeRow*>& rows) {
  Columns c;
  for (const EpisodeRow* r : rows) {
    c.success.push_back(r->success);
    c.spl.push_back(r->spl);
    c.soft_spl.push_back(r->soft_spl);
    c.aspl.push_back(r->aspl);
  }
  return c;
}

PairedDifference SignFlipDifference(const std::vector<double>& run, const std::vector<double>& base,
                                    const CompareOptions& o) {
  PairedDifference d;
  const std::vector<double> diff = stats::PairedDifferences(run, base);
  d.diff = stats::BootstrapMeanCi(diff, o.bootstrap);
  d.p_value = stats::SignFlipTest(diff, o.permutation).p_value;
  return d;
}

// rows[r][i]: run r's row of the group's i-th shared episode.
GroupComparison CompareGroup(const std::string& category, const std::vector<std::vector<const EpisodeRow*>>& rows,
                             size_t baseline, const CompareOptions& o) {
  GroupComparison g;
  g.category = category;
  g.episodes = rows.empty() ? 0 : static_cast<int64_t>(rows[0].size());
  std::vector<Columns> columns;
  for (const auto& run_rows : rows) columns.push_back(ColumnsOf(run_rows));
  for (const Columns& c : columns) {
    const auto cis = stats::BootstrapMeanCis({c.success, c.spl, c.soft_spl, c.aspl}, o.bootstrap);
    g.runs.push_back({g.episodes, cis[0], cis[1], cis[2], cis[3]});
  }
  const Columns& base = columns[baseline];
  for (size_t r = 0; r < columns.size(); ++r) {
    RunDifferences d;
    if (r != baseline && g.episodes > 0) {
      const Columns& c = columns[r];
      d.success_rate.diff = stats::PairedBootstrapDiffCi(c.success, base.success, o.bootstrap);
      const stats::McNemarResult m = stats::McNemarExact(c.success, base.success);
      d.success_rate.p_value = m.p_value;
      d.only_run = m.only_a;
      d.only_baseline = m.only_b;
      d.spl = SignFlipDifference(c.spl, base.spl, o);
      d.soft_spl = SignFlipDifference(c.soft_spl, base.soft_spl, o);
      d.aspl = SignFlipDifference(c.aspl, base.aspl, o);
    } else if (r != baseline) {
      const PairedDifference none{stats::BootstrapMeanCi(std::vector<double>{}), std::nan("")};
      d.success_rate = d.spl = d.soft_spl = d.aspl = none;
    }
    g.vs_baseline.push_back(d);
  }
  return g;
}

}  // namespace

Result<Comparison> CompareRuns(const std::vector<RunFolder>& runs, const CompareOptions& options) {
  if (runs.empty()) return InvalidArgument("no runs to compare");
  Comparison c;
  c.options = options;
  for (const RunFolder& run : runs) {
    c.names.push_back(run.name);
    c.paths.push_back(run.path);
    c.methods.push_back(run.method);
    c.privileged.push_back(run.privileged_controller);
  }
  if (options.baseline.empty()) {
    for (size_t r = 0; r < runs.size(); ++r) {
      if (runs[r].study_baseline) {
        c.baseline = r;
        break;
      }
    }
  } else {
    size_t found = runs.size();
    for (size_t r = 0; r < runs.size(); ++r) {
      if (options.baseline == runs[r].name || options.baseline == runs[r].path ||
          fs::path(options.baseline).lexically_normal() == fs::path(runs[r].path).lexically_normal()) {
        found = r;
        break;
      }
    }
    if (found == runs.size()) {
      std::string names;
      for (const RunFolder& run : runs) names += (names.empty() ? "" : ", ") + run.name;
      return InvalidArgument("--baseline " + options.baseline + " is not one of the runs (" + names + ")");
    }
    c.baseline = found;
  }

  std::vector<std::map<Key, const EpisodeRow*>> index(runs.size());
  for (size_t r = 0; r < runs.size(); ++r) {
    for (const EpisodeRow& row : runs[r].rows) index[r][row.Key()] = &row;
  }
  // Shared episodes in canonical order (std::map orders keys as CanonicalOrder does).
  std::vector<std::vector<const EpisodeRow*>> shared(runs.size());
  for (const auto& [key, first] : index[0]) {
    bool everywhere = true, any_error = false;
    for (size_t r = 0; r < runs.size() && everywhere; ++r) {
      auto it = index[r].find(key);
      everywhere = it != index[r].end();
      any_error = any_error || (everywhere && it->second->error);
    }
    if (!everywhere) continue;
    if (any_error) {
      ++c.shared_with_errors;
      continue;
    }
    for (size_t r = 0; r < runs.size(); ++r) shared[r].push_back(index[r][key]);
  }
  c.shared = static_cast<int64_t>(shared[0].size());
  for (const RunFolder& run : runs) {
    int64_t errors = 0;
    for (const EpisodeRow& row : run.rows) errors += row.error ? 1 : 0;
    c.rows.push_back(static_cast<int64_t>(run.rows.size()));
    c.errors.push_back(errors);
    c.not_shared.push_back(static_cast<int64_t>(run.rows.size()) - c.shared);
  }

  c.all = CompareGroup("", shared, c.baseline, options);
  std::map<std::string, std::vector<size_t>> by_category;  // the baseline's category of each shared episode
  for (size_t i = 0; i < shared[c.baseline].size(); ++i)
    by_category[shared[c.baseline][i]->object_category].push_back(i);
  for (const auto& [category, members] : by_category) {
    std::vector<std::vector<const EpisodeRow*>> group(runs.size());
    for (size_t r = 0; r < runs.size(); ++r) {
      for (size_t i : members) group[r].push_back(shared[r][i]);
    }
    c.categories.push_back(CompareGroup(category, group, c.baseline, options));
  }

  c.lost.resize(runs.size());
  c.gained.resize(runs.size());
  const auto& base = shared[c.baseline];
  for (size_t r = 0; r < runs.size(); ++r) {
    if (r == c.baseline) continue;
    for (size_t i = 0; i < base.size(); ++i) {
      const EpisodeRow& b = *base[i];
      const EpisodeRow& x = *shared[r][i];
      const bool base_success = b.success > 0.5, run_success = x.success > 0.5;
      if (base_success && !run_success)
        c.lost[r].push_back({x.scene_id, x.episode_id, x.object_category, x.failure_cause});
      if (!base_success && run_success)
        c.gained[r].push_back({b.scene_id, b.episode_id, b.object_category, b.failure_cause});
    }
  }
  return c;
}

namespace {

std::string Format(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, a);
  return buf;
}

// "45.0 [41.2, 48.9]" in percent (points for differences), "-" without episodes.
std::string PercentInterval(const stats::Interval& ci) {
  if (std::isnan(ci.estimate)) return "-";
  return Format("%.1f", 100 * ci.estimate) + " [" + Format("%.1f", 100 * ci.lo) + ", " + Format("%.1f", 100 * ci.hi) +
         "]";
}

std::string PValue(double p) { return std::isnan(p) ? "-" : Format("%.3g", p); }

std::map<std::string, int64_t> CountByCause(const std::vector<OutcomeFlip>& flips) {
  std::map<std::string, int64_t> counts;
  for (const OutcomeFlip& f : flips) ++counts[f.cause];
  return counts;
}

std::string CauseCounts(const std::vector<OutcomeFlip>& flips) {
  std::string out = std::to_string(flips.size());
  const auto counts = CountByCause(flips);
  std::string parts;
  for (const auto& [cause, n] : counts) parts += (parts.empty() ? "" : ", ") + cause + " " + std::to_string(n);
  return parts.empty() ? out : out + " (" + parts + ")";
}

void MetricsTable(std::ostringstream& out, const Comparison& c, const GroupComparison& g, bool with_counts) {
  out << "| Run | Method |" << (with_counts ? " Rows | Errors | Not shared |" : "")
      << " SR (%) | SPL (%) | SoftSPL (%) | ASPL (%) |\n|---|---|" << (with_counts ? "---|---|---|" : "")
      << "---|---|---|---|\n";
  for (size_t r = 0; r < c.names.size(); ++r) {
    out << "| " << c.names[r] << (r == c.baseline ? " (baseline)" : "") << (c.privileged[r] ? " (GT follower)" : "")
        << " | " << c.methods[r] << " |";
    if (with_counts) out << " " << c.rows[r] << " | " << c.errors[r] << " | " << c.not_shared[r] << " |";
    const MetricSet& m = g.runs[r];
    out << " " << PercentInterval(m.success_rate) << " | " << PercentInterval(m.spl) << " | "
        << PercentInterval(m.soft_spl) << " | " << PercentInterval(m.aspl) << " |\n";
  }
}

void DifferencesTable(std::ostringstream& out, const Comparison& c, const GroupComparison& g) {
  out << "| Run | dSR (pp) | p (McNemar) | dSPL (pp) | p | dSoftSPL (pp) | p | dASPL (pp) | p | successes only in run / only in baseline |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t r = 0; r < c.names.size(); ++r) {
    if (r == c.baseline) continue;
    const RunDifferences& d = g.vs_baseline[r];
    out << "| " << c.names[r] << " | " << PercentInterval(d.success_rate.diff) << " | "
        << PValue(d.success_rate.p_value) << " | " << PercentInterval(d.spl.diff) << " | " << PValue(d.spl.p_value)
        << " | " << PercentInterval(d.soft_spl.diff) << " | " << PValue(d.soft_spl.p_value) << " | "
        << PercentInterval(d.aspl.diff) << " | " << PValue(d.aspl.p_value) << " | " << d.only_run << " / "
        << d.only_baseline << " |\n";
  }
}

}  // namespace

std::string ComparisonToMarkdown(const Comparison& c) {
  std::ostringstream out;
  const std::string& base = c.names[c.baseline];
  out << "Runs on the " << c.shared << " episodes all " << c.names.size()
      << " runs share (matched by scene_id and episode_id; error rows left out";
  if (c.shared_with_errors > 0) out << ", " << c.shared_with_errors << " shared episodes are an error row in some run";
  out << "); 95 % bootstrap intervals\n";
  if (c.shared == 0) out << "no shared episodes: nothing to compare\n";
  std::string privileged;
  for (size_t r = 0; r < c.names.size(); ++r) {
    if (c.privileged[r]) privileged += (privileged.empty() ? "" : ", ") + c.names[r];
  }
  if (!privileged.empty()) {
    out << "Privileged information: " << privileged
        << " used the ground-truth navmesh follower (GT follower) to reach goals: its numbers rest on ground-truth "
           "paths, not the agent's own map; compare it with runs that did the same\n";
  }
  MetricsTable(out, c, c.all, /*with_counts=*/true);
  if (c.names.size() > 1) {
    out << "\nPaired differences vs the baseline " << base
        << " (run - baseline, percentage points; 95 % paired bootstrap intervals; p: exact McNemar for SR, "
           "sign-flip permutation for SPL/SoftSPL/ASPL, two-sided, not adjusted for multiple comparisons)\n";
    DifferencesTable(out, c, c.all);
  }
  for (const GroupComparison& g : c.categories) {
    out << "\nCategory " << (g.category.empty() ? "(none)" : g.category) << ": " << g.episodes << " shared episodes\n";
    MetricsTable(out, c, g, /*with_counts=*/false);
    if (c.names.size() > 1) {
      out << "\n";  // two tables need a blank line between them
      DifferencesTable(out, c, g);
    }
  }
  if (c.names.size() > 1) {
    out << "\nOutcome flips vs the baseline " << base << " (by the failing side's failure cause)\n"
        << "| Run | Lost: baseline success, run failure | Gained: baseline failure, run success |\n|---|---|---|\n";
    for (size_t r = 0; r < c.names.size(); ++r) {
      if (r == c.baseline) continue;
      out << "| " << c.names[r] << " | " << CauseCounts(c.lost[r]) << " | " << CauseCounts(c.gained[r]) << " |\n";
    }
  }
  return out.str();
}

namespace {

void CsvRow(std::ostringstream& out, const std::string& section, const std::string& category, const std::string& run,
            const std::string& baseline, const char* metric, int64_t episodes, const stats::Interval& ci, double p,
            const char* test) {
  const auto number = [](double v) { return std::isnan(v) ? std::string() : Format("%.10g", v); };
  // Names are quoted when they hold a comma or a quote (RFC 4180).
  const auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  out << section << ',' << field(category) << ',' << field(run) << ',' << field(baseline) << ',' << metric << ','
      << episodes << ',' << number(ci.estimate) << ',' << number(ci.lo) << ',' << number(ci.hi) << ',' << number(p)
      << ',' << test << '\n';
}

void CsvGroup(std::ostringstream& out, const Comparison& c, const GroupComparison& g, const std::string& category) {
  const std::string& base = c.names[c.baseline];
  const double none = std::nan("");
  for (size_t r = 0; r < c.names.size(); ++r) {
    const MetricSet& m = g.runs[r];
    CsvRow(out, "run", category, c.names[r], "", "success_rate", g.episodes, m.success_rate, none, "");
    CsvRow(out, "run", category, c.names[r], "", "spl", g.episodes, m.spl, none, "");
    CsvRow(out, "run", category, c.names[r], "", "soft_spl", g.episodes, m.soft_spl, none, "");
    CsvRow(out, "run", category, c.names[r], "", "aspl", g.episodes, m.aspl, none, "");
  }
  for (size_t r = 0; r < c.names.size(); ++r) {
    if (r == c.baseline) continue;
    const RunDifferences& d = g.vs_baseline[r];
    CsvRow(out, "difference", category, c.names[r], base, "success_rate", g.episodes, d.success_rate.diff,
           d.success_rate.p_value, "mcnemar_exact");
    CsvRow(out, "difference", category, c.names[r], base, "spl", g.episodes, d.spl.diff, d.spl.p_value, "sign_flip");
    CsvRow(out, "difference", category, c.names[r], base, "soft_spl", g.episodes, d.soft_spl.diff, d.soft_spl.p_value,
           "sign_flip");
    CsvRow(out, "difference", category, c.names[r], base, "aspl", g.episodes, d.aspl.diff, d.aspl.p_value, "sign_flip");
  }
}

ordered_json IntervalJson(const stats::Interval& ci) { return {{"mean", ci.estimate}, {"lo", ci.lo}, {"hi", ci.hi}}; }

ordered_json DifferenceJson(const PairedDifference& d, const char* test) {
  return {{"diff", d.diff.estimate}, {"lo", d.diff.lo}, {"hi", d.diff.hi}, {"p_value", d.p_value}, {"test", test}};
}

ordered_json GroupJson(const Comparison& c, const GroupComparison& g) {
  ordered_json j;
  j["category"] = g.category;
  j["episodes"] = g.episodes;
  j["runs"] = ordered_json::array();
  for (size_t r = 0; r < c.names.size(); ++r) {
    const MetricSet& m = g.runs[r];
    j["runs"].push_back({{"run", c.names[r]},
                         {"success_rate", IntervalJson(m.success_rate)},
                         {"spl", IntervalJson(m.spl)},
                         {"soft_spl", IntervalJson(m.soft_spl)},
                         {"aspl", IntervalJson(m.aspl)}});
  }
  j["differences"] = ordered_json::array();
  for (size_t r = 0; r < c.names.size(); ++r) {
    if (r == c.baseline) continue;
    const RunDifferences& d = g.vs_baseline[r];
    j["differences"].push_back({{"run", c.names[r]},
                                {"baseline", c.names[c.baseline]},
                                {"success_rate", DifferenceJson(d.success_rate, "mcnemar_exact")},
                                {"spl", DifferenceJson(d.spl, "sign_flip")},
                                {"soft_spl", DifferenceJson(d.soft_spl, "sign_flip")},
                                {"aspl", DifferenceJson(d.aspl, "sign_flip")},
                                {"successes_only_in_run", d.only_run},
                                {"successes_only_in_baseline", d.only_baseline}});
  }
  return j;
}

ordered_json FlipsJson(const std::vector<OutcomeFlip>& flips) {
  ordered_json j;
  j["count"] = flips.size();
  j["by_cause"] = ordered_json::object();
  for (const auto& [cause, n] : CountByCause(flips)) j["by_cause"][cause] = n;
  j["episodes"] = ordered_json::array();
  for (const OutcomeFlip& f : flips) {
    j["episodes"].push_back({{"scene_id", f.scene_id},
                             {"episode_id", f.episode_id},
                             {"object_category", f.object_category},
                             {"cause", f.cause}});
  }
  return j;
}

}  // namespace

std::string ComparisonToCsv(const Comparison& c) {
  std::ostringstream out;
  out << "section,category,run,baseline,metric,episodes,value,ci_lo,ci_hi,p_value,test\n";
  CsvGroup(out, c, c.all, "all");
  for (const GroupComparison& g : c.categories) CsvGroup(out, c, g, "category:" + g.category);
  return out.str();
}

std::string ComparisonToJson(const Comparison& c, const std::vector<RunFolder>& runs) {
  ordered_json j;
  j["runs"] = ordered_json::array();
  for (size_t r = 0; r < c.names.size(); ++r) {
    ordered_json run;
    run["name"] = c.names[r];
    run["path"] = c.paths[r];
    run["method"] = c.methods[r];
    run["privileged_controller"] = static_cast<bool>(c.privileged[r]);
    if (r < runs.size() && !runs[r].study.empty()) run["study"] = runs[r].study;
    run["rows"] = c.rows[r];
    run["errors"] = c.errors[r];
    run["not_shared"] = c.not_shared[r];
    if (r < runs.size()) {
      RunRecord info;
      info.method = runs[r].method;
      info.privileged_controller = runs[r].privileged_controller;
      ordered_json all =
          ordered_json::parse(SummaryJson(Summarize(runs[r].rows, runs[r].wall_s, c.options.bootstrap), info));
      all.erase("config");
      all.erase("git_revision");
      all.erase("config_hash");
      all.erase("threads");
      all.erase("batch");
      all.erase("resumed_episodes");
      run["all_rows"] = all;
      run["no_metric_reason"] = NoMetricReason(runs[r].rows);
    }
    j["runs"].push_back(run);
  }
  j["baseline"] = c.names[c.baseline];
  j["shared_episodes"] = c.shared;
  j["shared_with_errors"] = c.shared_with_errors;
  j["statistics"] = {{"interval", "percentile bootstrap over shared episodes (sorted by scene_id, episode_id)"},
                     {"confidence", c.options.bootstrap.confidence},
                     {"resamples", c.options.bootstrap.resamples},
                     {"seed", c.options.bootstrap.seed},
                     {"success_rate_test", "exact McNemar, two-sided"},
                     {"other_test", "sign-flip permutation of paired differences, two-sided"},
                     {"permutations", c.options.permutation.permutations},
                     {"permutation_seed", c.options.permutation.seed}};
  j["all"] = GroupJson(c, c.all);
  j["per_category"] = ordered_json::array();
  for (const GroupComparison& g : c.categories) j["per_category"].push_back(GroupJson(c, g));
  j["flips"] = ordered_json::array();
  for (size_t r = 0; r < c.names.size(); ++r) {
    if (r == c.baseline) continue;
    j["flips"].push_back({{"run", c.names[r]},
                          {"baseline", c.names[c.baseline]},
                          {"lost", FlipsJson(c.lost[r])},
                          {"gained", FlipsJson(c.gained[r])}});
  }
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace bn
