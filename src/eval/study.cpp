#include "src/eval/study.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "src/core/repo_paths.h"
#include "src/data/gzip.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/eval/run_manifest.h"
#include "src/eval/study_report.h"
#include "src/sim/episode_source.h"

namespace bn {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Reads one spec file; every message starts with "<file>:<line>: ".
class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)), dir_(fs::absolute(file_).parent_path()) {}

  std::string Where(const YAML::Node& n) const { return file_ + ":" + std::to_string(n.Mark().line + 1); }
  Status Error(const YAML::Node& n, const std::string& key, const std::string& what) const {
    return InvalidArgument(Where(n) + ": " + key + ": " + what);
  }

  // Every key of `map` is one of `allowed`.
  Status Keys(const YAML::Node& map, const std::string& prefix, const std::vector<std::string>& allowed) const {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string list;
      for (size_t i = 0; i < allowed.size(); ++i) list += (i ? ", " : "") + allowed[i];
      return InvalidArgument(Where(it->first) + ": unknown key '" + prefix + key + "' in the study spec (expected " +
                             list + ")");
    }
    return Status::Ok();
  }

  Result<std::string> Scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) return Error(n, key, "expected a non-empty string");
    return n.Scalar();
  }

  // The node as a T, or "expected <what>".
  template <class T>
  Result<T> As(const YAML::Node& n, const std::string& key, const char* what) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      return Error(n, key, std::string("expected ") + what);
    }
  }

  // An integer in [lo, hi].
  Result<int64_t> Integer(const YAML::Node& n, const std::string& key, int64_t lo, int64_t hi) const {
    BN_ASSIGN_OR_RETURN(int64_t v, As<int64_t>(n, key, "an integer"));
    if (v < lo || v > hi)
      return Error(n, key,
                   std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  // A number in (lo, hi).
  Result<double> Number(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    BN_ASSIGN_OR_RETURN(double v, As<double>(n, key, "a number"));
    if (!(v > lo && v < hi))
      return Error(n, key, "must be in (" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
    return v;
  }

  // A list of strings (a single string is a list of one).
  Result<std::vector<std::string>> Strings(const YAML::Node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (n.IsScalar()) {
      out.push_back(n.Scalar());
      return out;
    }
    if (!n.IsSequence()) return Error(n, key, "expected a list of strings");
    for (const auto& e : n) {
      if (!e.IsScalar()) return Error(e, key, "expected a list of strings");
      out.push_back(e.Scalar());
    }
    return out;
  }

  // A name that is safe as a folder name and unambiguous in cell names.
  Result<std::string> Name(const YAML::Node& n, const std::string& key) const {
    BN_ASSIGN_OR_RETURN(std::string name, Scalar(n, key));
    for (char c : name) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '-' || c == '.';
      if (!ok) return Error(n, key, "'" + name + "' may only hold letters, digits, '_', '-' and '.'");
    }
    if (name.find("__") != std::string::npos)
      return Error(n, key, "'" + name + "' must not contain '__' (it separates cell name parts)");
    if (name.front() == '.') return Error(n, key, "'" + name + "' must not start with '.'");
    return name;
  }

  // A config file relative to the spec; it must exist.
  Result<std::string> ConfigFile(const YAML::Node& n, const std::string& key) const {
    BN_ASSIGN_OR_RETURN(std::string rel, Scalar(n, key));
    const fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : dir_ / rel;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      return Error(n, key, "config file " + p.lexically_normal().string() + " not found");
    return fs::weakly_canonical(p, ec).string();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  fs::path dir_;
};

Result<StudyLevel> ReadLevel(const SpecReader& r, const std::string& factor, const YAML::Node& n,
                             const std::string& key) {
  StudyLevel level;
  if (n.IsScalar()) {
    BN_ASSIGN_OR_RETURN(level.name, r.Name(n, key));
    const std::string rel = "configs/" + factor + "/" + level.name + ".yaml";
    const std::string found = FindRepoFile(rel);
    std::error_code ec;
    if (!fs::is_regular_file(found, ec)) {
      return r.Error(n, key,
                     "level '" + level.name + "' names no preset (" + rel +
                         " not found); give {name: ..., config: FILE} and/or set: [...]");
    }
    level.config = fs::weakly_canonical(fs::absolute(found), ec).string();
    return level;
  }
  if (!n.IsMap()) return r.Error(n, key, "a level is a preset name or a map {name, config, set}");
  BN_RETURN_IF_ERROR(r.Keys(n, key + ".", {"name", "config", "set"}));
  if (!n["name"]) return r.Error(n, key + ".name", "missing");
  BN_ASSIGN_OR_RETURN(level.name, r.Name(n["name"], key + ".name"));
  if (n["config"]) {
    BN_ASSIGN_OR_RETURN(level.config, r.ConfigFile(n["config"], key + ".config"));
  }
  if (n["set"]) {
    BN_ASSIGN_OR_RETURN(level.set, r.Strings(n["set"], key + ".set"));
  }
  if (level.config.empty() && level.set.empty()) return r.Error(n, key, "a level needs a config and/or set");
  return level;
}

}  // namespace

Result<StudySpec> LoadStudySpec(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFound("study spec " + path + " not found");
  BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(path));
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML does not parse: " + e.msg);
  }
  const SpecReader r(path);
  if (!root.IsMap())
    return InvalidArgument(path + ": a study spec is a map (name, dataset, set, arms, factors, baseline, ...)");
  BN_RETURN_IF_ERROR(
      r.Keys(root, "", {"name", "description", "dataset", "set", "arms", "factors", "baseline", "statistics"}));
  StudySpec spec;
  spec.path = path;
  spec.name = fs::path(path).stem().string();
  if (root["name"]) {
    BN_ASSIGN_OR_RETURN(spec.name, r.Name(root["name"], "name"));
  }
  if (root["description"]) {
    BN_ASSIGN_OR_RETURN(spec.description, r.Scalar(root["description"], "description"));
  }
  if (const YAML::Node d = root["dataset"]) {
    if (!d.IsMap()) return r.Error(d, "dataset", "expected a map {episodes_per_scene, episodes}");
    BN_RETURN_IF_ERROR(r.Keys(d, "dataset.", {"episodes_per_scene", "episodes"}));
    if (d["episodes_per_scene"]) {
      BN_ASSIGN_OR_RETURN(spec.episodes_per_scene,
                          r.Integer(d["episodes_per_scene"], "dataset.episodes_per_scene", 1, 1000000000));
    }
    if (d["episodes"]) {
      BN_ASSIGN_OR_RETURN(spec.episodes, r.Integer(d["episodes"], "dataset.episodes", 1, 1000000000));
    }
  }
  if (root["set"]) {
    BN_ASSIGN_OR_RETURN(spec.set, r.Strings(root["set"], "set"));
  }

  const YAML::Node arms = root["arms"];
  if (!arms) return InvalidArgument(path + ": arms: missing (a list of {name, config, set})");
  if (!arms.IsSequence() || arms.size() == 0)
    return r.Error(arms, "arms", "expected a non-empty list of {name, config, set}");
  for (size_t i = 0; i < arms.size(); ++i) {
    const std::string key = "arms[" + std::to_string(i) + "]";
    const YAML::Node a = arms[i];
    if (!a.IsMap()) return r.Error(a, key, "expected a map {name, config, set}");
    BN_RETURN_IF_ERROR(r.Keys(a, key + ".", {"name", "config", "set"}));
    if (!a["name"]) return r.Error(a, key + ".name", "missing");
    if (!a["config"]) return r.Error(a, key + ".config", "missing");
    StudyArm arm;
    BN_ASSIGN_OR_RETURN(arm.name, r.Name(a["name"], key + ".name"));
    BN_ASSIGN_OR_RETURN(arm.config, r.ConfigFile(a["config"], key + ".config"));
    if (a["set"]) {
      BN_ASSIGN_OR_RETURN(arm.set, r.Strings(a["set"], key + ".set"));
    }
    for (const StudyArm& other : spec.arms) {
      if (other.name == arm.name) return r.Error(a["name"], key + ".name", "arm '" + arm.name + "' is named twice");
    }
    spec.arms.push_back(std::move(arm));
  }

  if (const YAML::Node factors = root["factors"]) {
    if (!factors.IsMap()) return r.Error(factors, "factors", "expected a map of factor name -> list of levels");
    for (auto it = factors.begin(); it != factors.end(); ++it) {
      StudyFactor factor;
      BN_ASSIGN_OR_RETURN(factor.name, r.Name(it->first, "factors"));
      const std::string key = "factors." + factor.name;
      if (factor.name == "arm") return r.Error(it->first, key, "'arm' is reserved for the arms");
      const YAML::Node levels = it->second;
      if (!levels.IsSequence() || levels.size() == 0)
        return r.Error(it->first, key, "expected a non-empty list of levels");
      for (size_t i = 0; i < levels.size(); ++i) {
        BN_ASSIGN_OR_RETURN(StudyLevel level,
                            ReadLevel(r, factor.name, levels[i], key + "[" + std::to_string(i) + "]"));
        for (const StudyLevel& other : factor.levels) {
          if (other.name == level.name) return r.Error(levels[i], key, "level '" + level.name + "' is listed twice");
        }
        factor.levels.push_back(std::move(level));
      }
      spec.factors.push_back(std::move(factor));
    }
  }

  if (!root["baseline"]) return InvalidArgument(path + ": baseline: missing (the name of one of the arms)");
  BN_ASSIGN_OR_RETURN(std::string baseline, r.Scalar(root["baseline"], "baseline"));
  spec.baseline = spec.arms.size();
  for (size_t i = 0; i < spec.arms.size(); ++i) {
    if (spec.arms[i].name == baseline) spec.baseline = i;
  }
  if (spec.baseline == spec.arms.size()) {
    std::string names;
    for (size_t i = 0; i < spec.arms.size(); ++i) names += (i ? ", " : "") + spec.arms[i].name;
    return r.Error(root["baseline"], "baseline", "'" + baseline + "' is not one of the arms (" + names + ")");
  }

  if (const YAML::Node s = root["statistics"]) {
    if (!s.IsMap()) return r.Error(s, "statistics", "expected a map {resamples, confidence, seed, permutations}");
    BN_RETURN_IF_ERROR(r.Keys(s, "statistics.", {"resamples", "confidence", "seed", "permutations"}));
    if (s["resamples"]) {
      BN_ASSIGN_OR_RETURN(spec.bootstrap.resamples, r.Integer(s["resamples"], "statistics.resamples", 100, 1000000));
    }
    if (s["confidence"]) {
      BN_ASSIGN_OR_RETURN(spec.bootstrap.confidence, r.Number(s["confidence"], "statistics.confidence", 0, 1));
    }
    if (s["seed"]) {
      BN_ASSIGN_OR_RETURN(int64_t seed, r.Integer(s["seed"], "statistics.seed", 0, INT64_MAX));
      spec.bootstrap.seed = spec.permutation.seed = static_cast<uint64_t>(seed);
    }
    if (s["permutations"]) {
      BN_ASSIGN_OR_RETURN(spec.permutation.permutations,
                          r.Integer(s["permutations"], "statistics.permutations", 100, 100000000));
    }
  }
  return spec;
}

size_t StudyCellIndex(const StudySpec& spec, size_t arm, const std::vector<size_t>& levels) {
  size_t index = arm;
  for (size_t f = 0; f < spec.factors.size(); ++f) index = index * spec.factors[f].levels.size() + levels[f];
  return index;
}

Result<std::vector<StudyCell>> BuildStudyCells(const StudySpec& spec) {
  std::vector<StudyCell> cells;
  const fs::path dir = fs::absolute(spec.path).parent_path();
  size_t combinations = 1;
  for (const StudyFactor& f : spec.factors) combinations *= f.levels.size();
  for (size_t a = 0; a < spec.arms.size(); ++a) {
    for (size_t combination = 0; combination < combinations; ++combination) {
      StudyCell cell;
      cell.arm = a;
      cell.levels.assign(spec.factors.size(), 0);
      for (size_t f = spec.factors.size(), rest = combination; f-- > 0;) {  // the last factor fastest
        cell.levels[f] = rest % spec.factors[f].levels.size();
        rest /= spec.factors[f].levels.size();
      }
      cell.name = spec.arms[a].name;
      std::string bases = "\"" + spec.arms[a].config + "\"";
      std::vector<std::string> overrides = spec.set;
      overrides.insert(overrides.end(), spec.arms[a].set.begin(), spec.arms[a].set.end());
      std::string what = "arm '" + spec.arms[a].name + "'";
      for (size_t f = 0; f < spec.factors.size(); ++f) {
        const StudyLevel& level = spec.factors[f].levels[cell.levels[f]];
        cell.name += "__" + level.name;
        what += ", " + spec.factors[f].name + " '" + level.name + "'";
        if (!level.config.empty()) bases += ", \"" + level.config + "\"";
        overrides.insert(overrides.end(), level.set.begin(), level.set.end());
      }
      if (spec.episodes_per_scene > 0)
        overrides.push_back("dataset.episodes_per_scene=" + std::to_string(spec.episodes_per_scene));
      overrides.insert(overrides.end(), spec.command_line_set.begin(), spec.command_line_set.end());
      auto config = LoadConfigFromString("base: [" + bases + "]\n", (dir / (cell.name + ".yaml")).string(), overrides);
      if (!config.ok()) return config.status().With(spec.path + ": cell '" + cell.name + "' (" + what + ")");
      cell.config = std::move(*config);
      cells.push_back(std::move(cell));
    }
  }
  return cells;
}

namespace {

// What a cell folder was made with: the cell, its resolved config and its episode selection.
ordered_json CellManifest(const StudySpec& spec, const StudyCell& cell) {
  ordered_json j;
  j["study"] = spec.name;
  j["cell"] = cell.name;
  j["arm"] = spec.arms[cell.arm].name;
  ordered_json levels = ordered_json::object();
  for (size_t f = 0; f < spec.factors.size(); ++f)
    levels[spec.factors[f].name] = spec.factors[f].levels[cell.levels[f]].name;
  j["levels"] = levels;
  j["max_episodes"] = spec.episodes;
  j["config"] = ordered_json::parse(cell.config.ToJson(-1));
  return j;
}

// "policy.k: 5 -> 3, max_episodes: 50 -> 200" for what differs between a cell folder's manifest and the
// spec's cell now: the result-affecting config keys (run_manifest.h's compare) and the episode cap.
std::string CellDifferences(const ordered_json& before, const ordered_json& now, const ConfigSchema& schema) {
  const std::string a = before.contains("config") ? before["config"].dump() : "{}";
  const std::string b = now["config"].dump();
  std::string out;
  auto add = [&](const std::string& key, const std::string& was, const std::string& is) {
    out += (out.empty() ? "" : ", ") + key + ": " + was + " -> " + is;
  };
  const ordered_json ja = before.contains("config") ? before["config"] : ordered_json::object();
  for (const std::string& key : DifferingConfigKeys(a, b, &schema)) {
    auto value = [&](const ordered_json& j) {
      const ordered_json* node = &j;
      size_t start = 0;
      for (size_t dot = key.find('.');; dot = key.find('.', start)) {
        const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (!node->is_object() || !node->contains(part)) return std::string("(absent)");
        node = &(*node)[part];
        if (dot == std::string::npos) break;
        start = dot + 1;
      }
      return node->dump();
    };
    add(key, value(ja), value(now["config"]));
  }
  if (before.value("max_episodes", int64_t{-1}) != now["max_episodes"].get<int64_t>()) {
    add("dataset.episodes (the study's cap)", std::to_string(before.value("max_episodes", int64_t{-1})),
        std::to_string(now["max_episodes"].get<int64_t>()));
  }
  return out;
}

Status WriteFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) return IoError("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return IoError("cannot write " + path.string() + ": " + ec.message());
  return Status::Ok();
}

std::string NavmeshKey(const NavMeshSettings& s) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.9g %.9g %.9g %.9g %.9g %.9g", s.cell_size_m, s.cell_height_m, s.agent_height_m,
                s.agent_radius_m, s.agent_max_climb_m, s.agent_max_slope_deg);
  return buf;
}

}  // namespace

std::string StudyCellManifestText(const StudySpec& spec, const StudyCell& cell) {
  return CellManifest(spec, cell).dump(2) + "\n";
}

Result<StudyResult> RunStudy(const StudyOptions& options) {
  const auto start = Clock::now();
  BN_ASSIGN_OR_RETURN(StudySpec spec, LoadStudySpec(options.spec_path));
  spec.command_line_set = options.set;
  BN_ASSIGN_OR_RETURN(std::vector<StudyCell> cells, BuildStudyCells(spec));
  StudyResult result;
  result.out_dir = options.out_dir.empty() ? "results/studies/" + spec.name : options.out_dir;
  const fs::path out(result.out_dir);
  std::error_code ec;

  // A study folder is only ever continued, never started over: its cells may hold hours of results.
  const bool existing = fs::exists(out / "cells", ec) || fs::exists(out / "study.json", ec);
  if (existing && !options.resume && !options.analyze_only) {
    return InvalidArgument(result.out_dir +
                           " already holds a study: pass --resume to continue it (finished cells are "
                           "kept), or choose another --out");
  }
  if (!existing && fs::exists(out, ec) && !fs::is_empty(out, ec)) {
    return InvalidArgument(result.out_dir + " exists and is not a study folder: choose another --out");
  }

  // Every cell folder must have been made with the config the spec now gives (checked before anything runs).
  std::vector<ordered_json> manifests;
  std::string refused;
  const ConfigSchema schema = DefaultSchema();
  for (const StudyCell& cell : cells) {
    manifests.push_back(CellManifest(spec, cell));
    const fs::path dir = out / "cells" / cell.name;
    if (!fs::exists(dir, ec)) continue;
    const fs::path manifest = dir / "cell.json";
    if (!fs::exists(manifest, ec)) {
      if (!fs::is_empty(dir, ec))
        refused += "\n  cell '" + cell.name + "': " + dir.string() + " holds files the study did not write";
      continue;
    }
    auto text = ReadFileBytes(manifest.string());
    const ordered_json before = text.ok() ? ordered_json::parse(*text, nullptr, false) : ordered_json();
    if (before.is_discarded() || !before.is_object()) {
      refused += "\n  cell '" + cell.name + "': " + manifest.string() + " does not parse";
      continue;
    }
    const std::string diff = CellDifferences(before, manifests.back(), schema);
    if (!diff.empty()) refused += "\n  cell '" + cell.name + "' ran with another config: " + diff;
  }
  if (!refused.empty()) {
    return InvalidArgument(
        spec.path + ": the study in " + result.out_dir + " does not match the spec:" + refused +
        "\n  (delete those cell folders to run them again with the new config, or use another --out)");
  }

  fs::create_directories(out / "cells", ec);
  if (ec) return IoError("cannot create " + (out / "cells").string() + ": " + ec.message());
  std::map<std::string, std::unique_ptr<ScenePool>> pools;  // by navmesh settings and scenes folder
  for (size_t i = 0; i < cells.size(); ++i) {
    const StudyCell& cell = cells[i];
    StudyCellRun run;
    run.name = cell.name;
    run.dir = (out / "cells" / cell.name).string();
    if (fs::exists(fs::path(run.dir) / "summary.json", ec)) {
      run.skipped = true;
      result.cells.push_back(run);
      continue;
    }
    if (options.analyze_only)
      return InvalidArgument("study " + spec.name + ": cell '" + cell.name + "' in " + run.dir + " is not complete");
    fs::create_directories(run.dir, ec);
    if (!fs::exists(fs::path(run.dir) / "cell.json", ec)) {
      BN_RETURN_IF_ERROR(WriteFileAtomically(fs::path(run.dir) / "cell.json", StudyCellManifestText(spec, cell)));
    }
    BN_ASSIGN_OR_RETURN(EvalOptions eval, EvalOptionsFromConfig(cell.config));
    eval.method = cell.name;
    eval.out_dir = run.dir;
    eval.max_episodes = spec.episodes;
    // Always a resume: the folder already holds cell.json, and a half-done cell continues its episodes.jsonl
    // (the eval's own run.json check applies as well).
    const bool continuing = fs::exists(fs::path(run.dir) / "episodes.jsonl", ec);
    eval.resume = true;
    if (options.threads >= 0) eval.threads = options.threads;
    if (options.batch > 0) eval.batch = options.batch;
    eval.progress = options.progress;
    // Scenes are keyed by scene_id within a pool, so cells share one only with the same scenes folder and the
    // same scene setup (up axis, scale, edits, the dataset's scene record) too.
    SceneSetup scenes = eval.scenes;
    BN_RETURN_IF_ERROR(ReadDatasetSceneRecord(eval.split_file, &scenes));
    std::unique_ptr<ScenePool>& pool =
        pools[NavmeshKey(eval.navmesh) + "|" + eval.scenes_dir + "|" + SceneSetupKey(scenes)];
    if (!pool) {
      pool = std::make_unique<ScenePool>(eval.navmesh, std::move(scenes), eval.scenes_dir);
      pool->set_keep_loaded(true);
    }
    eval.scene_pool = pool.get();
    if (options.progress) {
      std::printf("study %s: cell %zu/%zu %s%s\n", spec.name.c_str(), i + 1, cells.size(), cell.name.c_str(),
                  continuing ? " (resuming)" : "");
      std::fflush(stdout);
    }
    const auto cell_start = Clock::now();
    auto evaluated = RunEvaluation(eval);
    if (!evaluated.ok()) return evaluated.status().With("study " + spec.name + ": cell '" + cell.name + "'");
    run.wall_s = SecondsSince(cell_start);
    result.cells.push_back(run);
  }
  for (const auto& [key, pool] : pools) result.scene_load_s += pool->load_seconds();

  std::vector<std::string> dirs;
  for (const StudyCellRun& run : result.cells) dirs.push_back(run.dir);
  result.wall_s = SecondsSince(start);
  BN_RETURN_IF_ERROR(WriteStudyReport(spec, cells, dirs, result.out_dir, &result));
  return result;
}

}  // namespace bn
