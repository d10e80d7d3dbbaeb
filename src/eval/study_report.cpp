#include "src/eval/study_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "src/core/log.h"
#include "src/data/gzip.h"

namespace bn {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

const std::vector<StudyMetric>& StudyMetrics() {
  static const std::vector<StudyMetric> metrics = {StudyMetric::kSuccess, StudyMetric::kSpl, StudyMetric::kSoftSpl,
                                                   StudyMetric::kAspl};
  return metrics;
}

const char* StudyMetricName(StudyMetric m) {
  switch (m) {
    case StudyMetric::kSuccess: return "success_rate";
    case StudyMetric::kSpl: return "spl";
    case StudyMetric::kSoftSpl: return "soft_spl";
    case StudyMetric::kAspl: return "aspl";
  }
  return "";
}

double StudyMetricValue(const EpisodeRow& r, StudyMetric m) {
  switch (m) {
    case StudyMetric::kSuccess: return r.success;
    case StudyMetric::kSpl: return r.spl;
    case StudyMetric::kSoftSpl: return r.soft_spl;
    case StudyMetric::kAspl: return r.aspl;
  }
  return 0;
}

namespace {

using Key = std::pair<std::string, std::string>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Failure causes in table order; other causes found in rows follow by name.
const std::vector<std::string>& CauseOrder() {
  static const std::vector<std::string> order = {
      "success", "bad_stop", "false_detection_stop", "never_saw_target", "saw_target_not_reached", "timeout", "error"};
  return order;
}

// One cell's rows, and its episodes with metrics (no error) by key.
struct CellRows {
  std::vector<EpisodeRow> rows;
  std::map<Key, const EpisodeRow*> by_key;
  double wall_s = 0;
};

Result<CellRows> ReadCell(const std::string& dir) {
  CellRows cell;
  const std::string path = (fs::path(dir) / "episodes.jsonl").string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFound(path + " not found (the cell did not run)");
  // A torn last line is dropped, as --resume drops it; any other bad line is an error naming path:line.
  BN_ASSIGN_OR_RETURN(EpisodeFile file, ReadEpisodeFile(path));
  cell.rows = std::move(file.rows);
  for (const EpisodeRow& r : cell.rows) {
    if (!r.error) cell.by_key[r.Key()] = &r;
  }
  auto summary = ReadFileBytes((fs::path(dir) / "summary.json").string());
  if (summary.ok()) {
    const ordered_json j = ordered_json::parse(*summary, nullptr, false);
    if (j.is_object() && j.contains("wall_s") && j["wall_s"].is_number()) cell.wall_s = j["wall_s"].get<double>();
  }
  return cell;
}

// Means with intervals of the given rows (canonical order: sorted by key), per StudyMetrics().
std::vector<stats::Interval> MetricCis(const std::vector<const EpisodeRow*>& rows, const stats::BootstrapOptions& o) {
  std::vector<std::vector<double>> values(StudyMetrics().size());
  for (const EpisodeRow* r : rows) {
    for (size_t m = 0; m < StudyMetrics().size(); ++m) values[m].push_back(StudyMetricValue(*r, StudyMetrics()[m]));
  }
  std::vector<stats::Span<const double>> columns(values.begin(), values.end());
  return stats::BootstrapMeanCis(columns, o);
}

StudyCellSummary SummarizeCell(const StudySpec& spec, const StudyCell& cell, const std::string& dir,
                               const CellRows& data) {
  StudyCellSummary s;
  s.name = cell.name;
  s.arm = spec.arms[cell.arm].name;
  s.dir = dir;
  for (size_t f = 0; f < spec.factors.size(); ++f) s.levels.push_back(spec.factors[f].levels[cell.levels[f]].name);
  s.summary = Summarize(data.rows, data.wall_s);
  std::vector<const EpisodeRow*> ordered;
  for (const auto& [key, row] : data.by_key) ordered.push_back(row);  // std::map: canonical order
  s.ci = MetricCis(ordered, spec.bootstrap);
  std::map<std::string, int64_t> causes;
  for (const EpisodeRow& r : data.rows) {
    causes[r.failure_cause.empty() ? "error" : r.failure_cause]++;
    s.false_goal_registrations += r.false_goal_registrations.value_or(0);
  }
  for (const std::string& c : CauseOrder()) s.failure_causes.push_back({c, causes.count(c) ? causes[c] : 0});
  for (const auto& [c, n] : causes) {
    if (std::find(CauseOrder().begin(), CauseOrder().end(), c) == CauseOrder().end())
      s.failure_causes.push_back({c, n});
  }
  std::map<std::string, std::vector<const EpisodeRow*>> by_category;
  for (const EpisodeRow* r : ordered) by_category[r->object_category].push_back(r);
  for (const auto& [category, rows] : by_category) {
    StudyCategory c;
    c.category = category;
    c.episodes = static_cast<int64_t>(rows.size());
    const std::vector<stats::Interval> ci = MetricCis(rows, spec.bootstrap);
    c.success_rate = ci[0];
    c.spl = ci[1];
    s.categories.push_back(c);
  }
  return s;
}

// Episodes every one of `cells` ran without an error row, in canonical order.
std::vector<Key> SharedKeys(const std::vector<const CellRows*>& cells) {
  std::vector<Key> out;
  if (cells.empty()) return out;
  for (const auto& [key, row] : cells[0]->by_key) {
    bool everywhere = true;
    for (size_t c = 1; c < cells.size() && everywhere; ++c) everywhere = cells[c]->by_key.count(key) > 0;
    if (everywhere) out.push_back(key);
  }
  return out;
}

std::vector<double> Column(const CellRows& cell, const std::vector<Key>& keys, StudyMetric m) {
  std::vector<double> v;
  v.reserve(keys.size());
  for (const Key& k : keys) v.push_back(StudyMetricValue(*cell.by_key.at(k), m));
  return v;
}

// A linear contrast sum_k w_k * cell_k, per episode, on the episodes all cells share: its mean, interval and
// sign-flip test, per metric.
std::vector<StudyTest> ContrastTests(const std::vector<const CellRows*>& cells, const std::vector<double>& weights,
                                     const std::vector<Key>& keys, const StudySpec& spec) {
  std::vector<StudyTest> out;
  for (StudyMetric m : StudyMetrics()) {
    std::vector<std::vector<double>> values;
    for (const CellRows* c : cells) values.push_back(Column(*c, keys, m));
    std::vector<stats::Span<const double>> columns(values.begin(), values.end());
    const std::vector<double> contrast = stats::Contrast(columns, weights);
    StudyTest t;
    t.diff = stats::BootstrapMeanCi(contrast, spec.bootstrap);
    t.p_value = stats::SignFlipTest(contrast, spec.permutation).p_value;
    t.test = "sign_flip";
    out.push_back(t);
  }
  return out;
}

StudyPaired PairWithBaseline(const StudyCell& cell, const CellRows& a, const StudyCell& base, const CellRows& b,
                             const StudySpec& spec) {
  StudyPaired p;
  p.cell = cell.name;
  p.baseline = base.name;
  const std::vector<Key> keys = SharedKeys({&a, &b});
  p.episodes = static_cast<int64_t>(keys.size());
  p.metrics = ContrastTests({&a, &b}, {1.0, -1.0}, keys, spec);
  // SR is binary: the exact McNemar test on the discordant pairs replaces the sign-flip test.
  const std::vector<double> sa = Column(a, keys, StudyMetric::kSuccess), sb = Column(b, keys, StudyMetric::kSuccess);
  const stats::McNemarResult mc = stats::McNemarExact(sa, sb);
  p.metrics[0].p_value = mc.p_value;
  p.metrics[0].test = "mcnemar_exact";
  p.only_cell = mc.only_a;
  p.only_baseline = mc.only_b;
  return p;
}

// Dimension 0 is the arm, 1.. the factors; a cell's coordinates in that space.
std::vector<size_t> Coordinates(const StudyCell& c) {
  std::vector<size_t> x = {c.arm};
  x.insert(x.end(), c.levels.begin(), c.levels.end());
  return x;
}

size_t CellAt(const StudySpec& spec, const std::vector<size_t>& x) {
  return StudyCellIndex(spec, x[0], std::vector<size_t>(x.begin() + 1, x.end()));
}

// Main effects and two-way interactions as per-episode contrasts over the whole grid. Reference levels: the
// baseline arm and each factor's first level. A main effect of level l of dimension d averages, over every
// combination c of the other dimensions, cell(d = l, c) - cell(d = ref, c); an interaction of (d = l, e = m)
// averages cell(l, m, c) - cell(l, ref, c) - cell(ref, m, c) + cell(ref, ref, c).
std::vector<StudyEffect> FactorialEffects(const StudySpec& spec, const std::vector<StudyCell>& cells,
                                          const std::vector<CellRows>& data, const std::vector<std::string>& names,
                                          const std::vector<std::vector<std::string>>& levels) {
  std::vector<StudyEffect> effects;
  std::vector<size_t> ref = {spec.baseline};
  ref.resize(names.size(), 0);
  auto run = [&](StudyEffect effect, const std::map<size_t, double>& weights) {
    std::vector<const CellRows*> involved;
    std::vector<double> w;
    for (const auto& [cell, weight] : weights) {
      if (weight == 0) continue;
      involved.push_back(&data[cell]);
      w.push_back(weight);
    }
    const std::vector<Key> keys = SharedKeys(involved);
    effect.cells = static_cast<int64_t>(involved.size());
    effect.episodes = static_cast<int64_t>(keys.size());
    effect.metrics = ContrastTests(involved, w, keys, spec);
    effects.push_back(std::move(effect));
  };
  const size_t dims = names.size();
  for (size_t d = 0; d < dims; ++d) {
    for (size_t l = 0; l < levels[d].size(); ++l) {
      if (l == ref[d]) continue;
      std::map<size_t, double> weights;
      double k = 0;
      for (const StudyCell& c : cells) {
        std::vector<size_t> x = Coordinates(c);
        if (x[d] != l) continue;
        ++k;
        weights[CellAt(spec, x)] += 1;
        x[d] = ref[d];
        weights[CellAt(spec, x)] -= 1;
      }
      for (auto& [cell, w] : weights) w /= k;
      StudyEffect e;
      e.kind = "main";
      e.factors = {names[d]};
      e.levels = {levels[d][l]};
      e.references = {levels[d][ref[d]]};
      run(std::move(e), weights);
    }
  }
  for (size_t d = 0; d < dims; ++d) {
    for (size_t e = d + 1; e < dims; ++e) {
      for (size_t l = 0; l < levels[d].size(); ++l) {
        for (size_t m = 0; m < levels[e].size(); ++m) {
          if (l == ref[d] || m == ref[e]) continue;
          std::map<size_t, double> weights;
          double k = 0;
          for (const StudyCell& c : cells) {
            std::vector<size_t> x = Coordinates(c);
            if (x[d] != l || x[e] != m) continue;
            ++k;
            weights[CellAt(spec, x)] += 1;
            x[e] = ref[e];
            weights[CellAt(spec, x)] -= 1;
            x[d] = ref[d];
            weights[CellAt(spec, x)] += 1;
            x[e] = m;
            weights[CellAt(spec, x)] -= 1;
          }
          for (auto& [cell, w] : weights) w /= k;
          StudyEffect effect;
          effect.kind = "interaction";
          effect.factors = {names[d], names[e]};
          effect.levels = {levels[d][l], levels[e][m]};
          effect.references = {levels[d][ref[d]], levels[e][ref[e]]};
          run(std::move(effect), weights);
        }
      }
    }
  }
  return effects;
}

// ---- formatting

std::string Pct(double v) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", 100 * v);
  return buf;
}

std::string PctCi(const stats::Interval& i) {
  if (std::isnan(i.estimate)) return "no episodes";
  return Pct(i.estimate) + " [" + Pct(i.lo) + ", " + Pct(i.hi) + "]";
}

std::string SignedPct(double v) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%+.1f", 100 * v);
  return buf;
}

std::string DiffCi(const StudyTest& t) {
  if (std::isnan(t.diff.estimate)) return "no shared episodes";
  return SignedPct(t.diff.estimate) + " [" + SignedPct(t.diff.lo) + ", " + SignedPct(t.diff.hi) + "]";
}

std::string PValue(double p) {
  char buf[32];
  if (p < 0.001) return "<0.001";
  std::snprintf(buf, sizeof(buf), "%.3f", p);
  return buf;
}

// " *" when the test rejects at alpha = 1 - confidence (two-sided): the difference is distinguishable.
std::string Star(const StudyTest& t, double alpha) {
  return !std::isnan(t.diff.estimate) && t.p_value < alpha ? " *" : "";
}

ordered_json IntervalJson(const stats::Interval& i) {
  auto num = [](double v) { return std::isnan(v) ? ordered_json(nullptr) : ordered_json(v); };
  return {{"estimate", num(i.estimate)}, {"lo", num(i.lo)}, {"hi", num(i.hi)}};
}

ordered_json TestJson(const StudyTest& t) {
  ordered_json j = IntervalJson(t.diff);
  j["p_value"] = t.p_value;
  j["test"] = t.test;
  return j;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Num(double v) {
  if (std::isnan(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

Result<StudyAnalysis> AnalyzeStudy(const StudySpec& spec, const std::vector<StudyCell>& cells,
                                   const std::vector<std::string>& dirs) {
  StudyAnalysis a;
  a.name = spec.name;
  a.description = spec.description;
  a.spec_path = spec.path;
  // As the cells ran (a --set or an arm's override may change the spec's value).
  for (size_t i = 0; i < cells.size(); ++i) {
    const int64_t n = cells[i].config.get<int64_t>("dataset.episodes_per_scene");
    a.episodes_per_scene = i == 0 || n == a.episodes_per_scene ? n : -1;
    if (a.episodes_per_scene < 0) break;
  }
  a.command_line_set = spec.command_line_set;
  a.max_episodes = spec.episodes;
  a.baseline = spec.arms[spec.baseline].name;
  a.bootstrap = spec.bootstrap;
  a.permutation = spec.permutation;
  std::vector<CellRows> data;
  data.reserve(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    auto cell = ReadCell(dirs[i]);
    if (!cell.ok()) return cell.status().With("study " + spec.name + ": cell '" + cells[i].name + "'");
    data.push_back(std::move(*cell));
  }
  // by_key points into each cell's rows; moving a CellRows keeps its rows' buffer, so the pointers stay valid.
  for (size_t i = 0; i < cells.size(); ++i) a.cells.push_back(SummarizeCell(spec, cells[i], dirs[i], data[i]));
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i].arm == spec.baseline) continue;
    const size_t b = StudyCellIndex(spec, spec.baseline, cells[i].levels);
    a.paired.push_back(PairWithBaseline(cells[i], data[i], cells[b], data[b], spec));
  }
  if (!spec.factors.empty()) {
    a.factor_names.push_back("arm");
    a.factor_levels.emplace_back();
    for (const StudyArm& arm : spec.arms) a.factor_levels.back().push_back(arm.name);
    for (const StudyFactor& f : spec.factors) {
      a.factor_names.push_back(f.name);
      a.factor_levels.emplace_back();
      for (const StudyLevel& l : f.levels) a.factor_levels.back().push_back(l.name);
    }
    // With one arm the arm dimension has only its reference level, so it contributes no effects.
    a.effects = FactorialEffects(spec, cells, data, a.factor_names, a.factor_levels);
  }
  return a;
}

std::string StudyToMarkdown(const StudyAnalysis& a) {
  std::ostringstream out;
  const double alpha = 1 - a.bootstrap.confidence;
  char buf[512];
  out << "# Study " << a.name << "\n\n";
  if (!a.description.empty()) out << a.description << "\n\n";
  out << "Spec: `" << a.spec_path << "`. Episodes: ";
  if (a.episodes_per_scene > 0)
    out << "the first " << a.episodes_per_scene << " of each scene";
  else if (a.episodes_per_scene < 0)
    out << "per cell (see each cell.json)";
  else
    out << "every episode";
  if (a.max_episodes >= 0) out << ", at most " << a.max_episodes;
  if (!a.command_line_set.empty()) {
    out << ". Command line:";
    for (const std::string& s : a.command_line_set) out << " `--set " << s << "`";
  }
  std::snprintf(buf, sizeof(buf),
                ". Intervals: %.0f %% percentile bootstrap over episodes (%lld resamples, seed %llu). Paired tests "
                "against the baseline arm `%s` at the same factor levels, on the episodes both ran without an "
                "error: exact McNemar for SR, sign-flip permutation (%lld permutations) for SPL, SoftSPL and ASPL; "
                "\"distinguishable\" = p < %.2f.\n\n",
                100 * a.bootstrap.confidence, static_cast<long long>(a.bootstrap.resamples),
                static_cast<unsigned long long>(a.bootstrap.seed), a.baseline.c_str(),
                static_cast<long long>(a.permutation.permutations), alpha);
  out << buf;

  std::snprintf(buf, sizeof(buf), "## Success (paper Table 1; %%, with %.0f %% intervals)\n\n",
                100 * a.bootstrap.confidence);
  out << buf;
  out << "| Cell | Episodes | Errors | SR | SPL | SoftSPL | ASPL |\n|---|---|---|---|---|---|---|\n";
  for (const StudyCellSummary& c : a.cells) {
    out << "| " << c.name << " | " << c.summary.episodes << " | " << c.summary.errors << " | " << PctCi(c.ci[0])
        << " | " << PctCi(c.ci[1]) << " | " << PctCi(c.ci[2]) << " | " << PctCi(c.ci[3]) << " |\n";
  }
  out << "\n## Cost and runtime (paper Table 2)\n\n";
  out << "| Cell | API calls | Prompt tokens | Completion tokens | Cost (USD) | Runtime (s) | Agent steps | Steps/s |\n"
         "|---|---|---|---|---|---|---|---|\n";
  for (const StudyCellSummary& c : a.cells) {
    const RunSummary& s = c.summary;
    std::snprintf(buf, sizeof(buf), "| %s | %lld | %lld | %lld | %.2f | %.1f | %lld | %.0f |\n", c.name.c_str(),
                  static_cast<long long>(s.api_calls), static_cast<long long>(s.prompt_tokens),
                  static_cast<long long>(s.completion_tokens), s.cost_usd, s.wall_s,
                  static_cast<long long>(s.agent_steps),
                  s.wall_s > 0 ? static_cast<double>(s.agent_steps) / s.wall_s : 0.0);
    out << buf;
  }
  out << "\n## Plans, empty action value maps (paper Table 5) and failure causes\n\n| Cell | Plans | Empty AVM (%) |";
  std::vector<std::string> cause_names;
  for (const StudyCellSummary& c : a.cells) {
    for (const auto& [name, n] : c.failure_causes) {
      if (std::find(cause_names.begin(), cause_names.end(), name) == cause_names.end()) cause_names.push_back(name);
    }
  }
  for (const std::string& n : cause_names) out << " " << n << " |";
  out << " false goal registrations |\n|---|---|---|";
  for (size_t i = 0; i <= cause_names.size(); ++i) out << "---|";
  out << "\n";
  for (const StudyCellSummary& c : a.cells) {
    out << "| " << c.name << " | " << c.summary.plans << " | " << Pct(c.summary.empty_avm_rate) << " |";
    for (const std::string& n : cause_names) {
      int64_t v = 0;
      for (const auto& [name, count] : c.failure_causes) {
        if (name == n) v = count;
      }
      out << " " << v << " |";
    }
    out << " " << c.false_goal_registrations << " |\n";
  }
  if (!a.paired.empty()) {
    out << "\n## Against the baseline (paired, same episodes; percentage points)\n\n";
    out << "| Cell | Baseline | Episodes | ΔSR | p (McNemar) | ΔSPL | p | ΔSoftSPL | p | ΔASPL | p |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const StudyPaired& p : a.paired) {
      out << "| " << p.cell << " | " << p.baseline << " | " << p.episodes;
      for (size_t m = 0; m < p.metrics.size(); ++m) {
        out << " | " << DiffCi(p.metrics[m]) << " | " << PValue(p.metrics[m].p_value) << Star(p.metrics[m], alpha);
        if (m == 0) out << " (" << p.only_cell << " vs " << p.only_baseline << ")";
      }
      out << " |\n";
    }
    out << "\n`*`: distinguishable (p < " << Num(alpha)
        << "). McNemar counts the discordant episodes (successes of "
           "the cell only vs of the baseline only).\n";
  }
  if (!a.effects.empty()) {
    out << "\n## Factorial effects (per-episode contrasts over the grid; sign-flip tests; percentage points)\n\n";
    out << "Reference levels: the baseline arm and each factor's first level. A main effect averages the "
           "difference to the reference level over every combination of the other factors; an interaction is "
           "(l, m) - (l, ref) - (ref, m) + (ref, ref), averaged over the remaining factors.\n\n";
    out << "| Effect | Cells | Episodes | SR | p | SPL | p | SoftSPL | p | ASPL | p |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const StudyEffect& e : a.effects) {
      std::string what;
      for (size_t i = 0; i < e.factors.size(); ++i) {
        what += (i ? " × " : "") + e.factors[i] + ": " + e.levels[i] + " vs " + e.references[i];
      }
      out << "| " << (e.kind == "main" ? "main " : "interaction ") << what << " | " << e.cells << " | " << e.episodes;
      for (const StudyTest& t : e.metrics) {
        out << " | " << DiffCi(t) << " | " << PValue(t.p_value) << Star(t, alpha);
      }
      out << " |\n";
    }
    out << "\n`*`: distinguishable (p < " << Num(alpha) << ").\n";
  }
  out << "\n## Per category (SR and SPL, %)\n\n";
  std::set<std::string> categories;
  for (const StudyCellSummary& c : a.cells) {
    for (const StudyCategory& k : c.categories) categories.insert(k.category);
  }
  out << "| Category |";
  for (const StudyCellSummary& c : a.cells) out << " " << c.name << " |";
  out << "\n|---|";
  for (size_t i = 0; i < a.cells.size(); ++i) out << "---|";
  out << "\n";
  for (const std::string& k : categories) {
    out << "| " << k << " |";
    for (const StudyCellSummary& c : a.cells) {
      auto it = std::find_if(c.categories.begin(), c.categories.end(),
                             [&](const StudyCategory& x) { return x.category == k; });
      if (it == c.categories.end()) {
        out << " – |";
        continue;
      }
      out << " " << Pct(it->success_rate.estimate) << " / " << Pct(it->spl.estimate) << " (n " << it->episodes << ") |";
    }
    out << "\n";
  }
  std::snprintf(buf, sizeof(buf), "\nStudy wall time (this invocation): %.1f s, of which loading scenes %.1f s.\n",
                a.wall_s, a.scene_load_s);
  out << buf;
  return out.str();
}

std::string StudyToCsv(const StudyAnalysis& a) {
  std::ostringstream out;
  out << "cell,arm";
  for (size_t f = 1; f < a.factor_names.size(); ++f) out << "," << CsvField(a.factor_names[f]);
  out << ",episodes,errors";
  for (StudyMetric m : StudyMetrics()) {
    const std::string n = StudyMetricName(m);
    out << "," << n << "," << n << "_lo," << n << "_hi";
  }
  out << ",mean_steps,api_calls,prompt_tokens,completion_tokens,cost_usd,wall_s,agent_steps,plans,empty_avm_plans,"
         "empty_avm_rate,false_goal_registrations";
  std::vector<std::string> causes;
  for (const auto& c : a.cells) {
    for (const auto& [name, n] : c.failure_causes) {
      if (std::find(causes.begin(), causes.end(), name) == causes.end()) causes.push_back(name);
    }
  }
  for (const std::string& c : causes) out << ",cause_" << CsvField(c);
  out << ",baseline,paired_episodes";
  for (StudyMetric m : StudyMetrics()) {
    const std::string n = StudyMetricName(m);
    out << ",diff_" << n << ",diff_" << n << "_lo,diff_" << n << "_hi,p_" << n;
  }
  out << "\n";
  for (const StudyCellSummary& c : a.cells) {
    const RunSummary& s = c.summary;
    out << CsvField(c.name) << "," << CsvField(c.arm);
    for (const std::string& l : c.levels) out << "," << CsvField(l);
    out << "," << s.episodes << "," << s.errors;
    for (const stats::Interval& i : c.ci) out << "," << Num(i.estimate) << "," << Num(i.lo) << "," << Num(i.hi);
    out << "," << Num(s.mean_steps) << "," << s.api_calls << "," << s.prompt_tokens << "," << s.completion_tokens << ","
        << Num(s.cost_usd) << "," << Num(s.wall_s) << "," << s.agent_steps << "," << s.plans << "," << s.empty_avm_plans
        << "," << Num(s.empty_avm_rate) << "," << c.false_goal_registrations;
    for (const std::string& name : causes) {
      int64_t v = 0;
      for (const auto& [n, count] : c.failure_causes) {
        if (n == name) v = count;
      }
      out << "," << v;
    }
    const auto p =
        std::find_if(a.paired.begin(), a.paired.end(), [&](const StudyPaired& x) { return x.cell == c.name; });
    if (p == a.paired.end()) {
      out << ",,";
      for (size_t m = 0; m < StudyMetrics().size(); ++m) out << ",,,,";
      out << "\n";
      continue;
    }
    out << "," << CsvField(p->baseline) << "," << p->episodes;
    for (const StudyTest& t : p->metrics) {
      out << "," << Num(t.diff.estimate) << "," << Num(t.diff.lo) << "," << Num(t.diff.hi) << "," << Num(t.p_value);
    }
    out << "\n";
  }
  return out.str();
}

std::string StudyToJson(const StudyAnalysis& a) {
  ordered_json j = {{"study", a.name},
                    {"description", a.description},
                    {"spec", a.spec_path},
                    {"episodes_per_scene", a.episodes_per_scene},
                    {"max_episodes", a.max_episodes},
                    {"command_line_set", a.command_line_set},
                    {"baseline", a.baseline},
                    {"statistics",
                     {{"confidence", a.bootstrap.confidence},
                      {"resamples", a.bootstrap.resamples},
                      {"seed", a.bootstrap.seed},
                      {"permutations", a.permutation.permutations}}}};
  ordered_json factors = ordered_json::array();
  for (size_t f = 0; f < a.factor_names.size(); ++f)
    factors.push_back({{"name", a.factor_names[f]}, {"levels", a.factor_levels[f]}});
  j["factors"] = factors;
  ordered_json cells = ordered_json::array();
  for (const StudyCellSummary& c : a.cells) {
    const RunSummary& s = c.summary;
    ordered_json cj;
    cj["cell"] = c.name;
    cj["arm"] = c.arm;
    ordered_json levels = ordered_json::object();
    for (size_t f = 0; f < c.levels.size(); ++f)
      levels[a.factor_names.empty() ? std::to_string(f) : a.factor_names[f + 1]] = c.levels[f];
    cj["levels"] = levels;
    cj["dir"] = c.dir;
    cj["episodes"] = s.episodes;
    cj["errors"] = s.errors;
    for (size_t m = 0; m < StudyMetrics().size(); ++m) cj[StudyMetricName(StudyMetrics()[m])] = IntervalJson(c.ci[m]);
    cj["mean_steps"] = s.mean_steps;
    // The counters of the cell's summary.json, in its order.
    WriteRunCounters(s, &cj);
    cj["false_goal_registrations"] = c.false_goal_registrations;
    ordered_json causes = ordered_json::object();
    for (const auto& [name, n] : c.failure_causes) causes[name] = n;
    cj["failure_causes"] = causes;
    ordered_json categories = ordered_json::array();
    for (const StudyCategory& k : c.categories) {
      categories.push_back({{"category", k.category},
                            {"episodes", k.episodes},
                            {"success_rate", IntervalJson(k.success_rate)},
                            {"spl", IntervalJson(k.spl)}});
    }
    cj["categories"] = categories;
    const auto p =
        std::find_if(a.paired.begin(), a.paired.end(), [&](const StudyPaired& x) { return x.cell == c.name; });
    if (p != a.paired.end()) {
      ordered_json pj;
      pj["baseline"] = p->baseline;
      pj["episodes"] = p->episodes;
      for (size_t m = 0; m < StudyMetrics().size(); ++m)
        pj[StudyMetricName(StudyMetrics()[m])] = TestJson(p->metrics[m]);
      pj["success_rate"]["only_cell"] = p->only_cell;
      pj["success_rate"]["only_baseline"] = p->only_baseline;
      cj["vs_baseline"] = pj;
    } else {
      cj["vs_baseline"] = nullptr;
    }
    cells.push_back(cj);
  }
  j["cells"] = cells;
  ordered_json effects = ordered_json::array();
  for (const StudyEffect& e : a.effects) {
    ordered_json ej;
    ej["kind"] = e.kind;
    ej["factors"] = e.factors;
    ej["levels"] = e.levels;
    ej["references"] = e.references;
    ej["cells"] = e.cells;
    ej["episodes"] = e.episodes;
    for (size_t m = 0; m < StudyMetrics().size(); ++m) ej[StudyMetricName(StudyMetrics()[m])] = TestJson(e.metrics[m]);
    effects.push_back(ej);
  }
  j["effects"] = effects;
  j["wall_s"] = a.wall_s;
  j["scene_load_s"] = a.scene_load_s;
  j["git_revision"] = GitRevision();
  return j.dump(2) + "\n";
}

Status WriteStudyReport(const StudySpec& spec, const std::vector<StudyCell>& cells,
                        const std::vector<std::string>& dirs, const std::string& out_dir, StudyResult* result) {
  BN_ASSIGN_OR_RETURN(StudyAnalysis analysis, AnalyzeStudy(spec, cells, dirs));
  analysis.wall_s = result->wall_s;
  analysis.scene_load_s = result->scene_load_s;
  result->table = StudyToMarkdown(analysis);
  const fs::path out(out_dir);
  result->markdown_path = (out / "study.md").string();
  result->csv_path = (out / "study.csv").string();
  result->json_path = (out / "study.json").string();
  for (const auto& [path, text] :
       std::vector<std::pair<std::string, std::string>>{{result->markdown_path, result->table},
                                                        {result->csv_path, StudyToCsv(analysis)},
                                                        {result->json_path, StudyToJson(analysis)}}) {
    const std::string tmp = path + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      f << text;
      if (!f) return IoError("cannot write " + tmp);
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) return IoError("cannot write " + path + ": " + ec.message());
  }
  return Status::Ok();
}

}  // namespace bn
