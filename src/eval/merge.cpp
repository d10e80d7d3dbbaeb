#include "src/eval/merge.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "src/data/gzip.h"
#include "src/eval/run_manifest.h"
#include "src/eval/shard.h"

namespace bn {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using Key = std::pair<std::string, std::string>;

// How many episodes a problem line names before it says "and K more".
constexpr size_t kNamedEpisodes = 5;

struct ShardFolder {
  std::string dir;
  ShardSpec spec;
  std::optional<ShardManifest> manifest;
  std::vector<std::string> lines;  // the complete lines of episodes.jsonl, as written
  std::vector<EpisodeRow> rows;    // parsed, one per line
  std::optional<ordered_json> summary;
};

std::string EpisodeName(const Key& key) { return "episode " + key.second + " of " + key.first; }

std::string Label(const ShardFolder& f) { return "shard " + f.spec.Name() + " (" + f.dir + ")"; }

// The folders named by the inputs: shard folders themselves, or every shards/I-of-N of a run folder.
Result<std::vector<ShardFolder>> FindShardFolders(const std::vector<std::string>& inputs) {
  if (inputs.empty())
    return InvalidArgument("no folder given: merge <run folder> or merge <shard folder>... --out DIR");
  std::vector<ShardFolder> folders;
  for (const std::string& input : inputs) {
    if (!fs::is_directory(input)) return NotFound(input + ": no such folder");
    if (fs::exists(fs::path(input) / kShardManifestFile)) {
      ShardFolder f;
      f.dir = input;
      folders.push_back(std::move(f));
      continue;
    }
    const fs::path shards = fs::path(input) / "shards";
    if (!fs::is_directory(shards)) {
      return InvalidArgument(input + ": neither a shard folder (no " + kShardManifestFile +
                             ") nor a run folder with shards/ (made by `batchnav eval --shard I/N --out " + input +
                             "`)");
    }
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(shards)) {
      if (entry.is_directory() && ParseShardName(entry.path().filename().string()).ok()) {
        names.push_back(entry.path().filename().string());
      }
    }
    if (names.empty()) return InvalidArgument(shards.string() + ": no shard folders (named I-of-N)");
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) {
      ShardFolder f;
      f.dir = (shards / name).string();
      f.spec = *ParseShardName(name);
      folders.push_back(std::move(f));
    }
  }
  return folders;
}

// Reads a folder's manifest, rows and summary. A torn last line (a shard still writing, or killed) is left out.
Status LoadShardFolder(ShardFolder* f) {
  const fs::path dir(f->dir);
  const std::string manifest_path = (dir / kShardManifestFile).string();
  if (fs::exists(manifest_path)) {
    BN_ASSIGN_OR_RETURN(ShardManifest m, ReadShardManifest(manifest_path));
    const auto named = ParseShardName(dir.filename().string());
    if (named.ok() && (m.shard.index != named->index || m.shard.count != named->count)) {
      return InvalidArgument(manifest_path + " describes shard " + m.shard.Name() + ", but its folder is named " +
                             dir.filename().string());
    }
    f->spec = m.shard;
    f->manifest = std::move(m);
  }
  const std::string episodes_path = (dir / "episodes.jsonl").string();
  std::string text;  // no episodes.jsonl yet: nothing done
  if (fs::exists(episodes_path)) {
    BN_ASSIGN_OR_RETURN(text, ReadFileBytes(episodes_path));
  }
  size_t begin = 0;
  int line_number = 0;
  while (begin < text.size()) {
    const size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;  // no newline yet: being written, or torn by a kill
    ++line_number;
    std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    if (line.empty()) continue;
    auto row = EpisodeRowFromJson(line);
    if (!row.ok()) return ParseError(episodes_path + ":" + std::to_string(line_number) + ": " + row.status().message());
    f->lines.push_back(std::move(line));
    f->rows.push_back(std::move(*row));
  }
  const std::string summary_path = (dir / "summary.json").string();
  if (fs::exists(summary_path)) {
    BN_ASSIGN_OR_RETURN(std::string summary, ReadFileBytes(summary_path));
    ordered_json j = ordered_json::parse(summary, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) f->summary = std::move(j);
  }
  return Status::Ok();
}

// Every manifest must describe a shard of the same run: same count, config, revision and selection.
Status CheckSameRun(const std::vector<ShardFolder>& folders) {
  const ShardFolder* first = nullptr;
  for (const ShardFolder& f : folders) {
    if (!first || f.spec.count != first->spec.count) {
      if (first) {
        return InvalidArgument("shards of different splits: " + Label(*first) + " and " + Label(f) +
                               "; merge the shards of one split (pass their folders) or remove the others");
      }
      first = &f;
    }
  }
  std::map<int, const ShardFolder*> by_index;
  for (const ShardFolder& f : folders) {
    auto [it, inserted] = by_index.emplace(f.spec.index, &f);
    if (!inserted)
      return InvalidArgument("shard " + f.spec.Name() + " is given twice: " + it->second->dir + " and " + f.dir);
  }
  const ShardFolder* reference = nullptr;
  for (const ShardFolder& f : folders) {
    if (!f.manifest) continue;
    if (!reference) {
      reference = &f;
      continue;
    }
    const ShardManifest& a = *reference->manifest;
    const ShardManifest& b = *f.manifest;
    const std::string pair = Label(*reference) + " and " + Label(f);
    if (a.config_hash != b.config_hash) {
      const std::string keys = DescribeConfigDifferences(a.config_json, b.config_json);
      return InvalidArgument(pair + " were run with different configs (config hash " + a.config_hash.substr(0, 12) +
                             " vs " + b.config_hash.substr(0, 12) + (keys.empty() ? "" : "; differing keys: " + keys) +
                             ")");
    }
    if (a.git_revision != b.git_revision) {
      return InvalidArgument(pair + " were run by different batchnav builds (git revision " + a.git_revision + " vs " +
                             b.git_revision + "); rerun the shards of one of them");
    }
    if (a.selection_hash != b.selection_hash || a.selected_episodes != b.selected_episodes) {
      return InvalidArgument(pair + " shard different episode selections (" + std::to_string(a.selected_episodes) +
                             " vs " + std::to_string(b.selected_episodes) + " episodes, or other episodes)");
    }
  }
  return Status::Ok();
}

double NumberOr(const ordered_json& j, const char* key, double fallback) {
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

// A shard's summary.json is its final one when it is of this shard and config and covers all its episodes.
bool SummaryIsFinal(const ShardFolder& f) {
  if (!f.summary || !f.manifest) return false;
  const ordered_json& j = *f.summary;
  auto shard = j.find("shard");
  if (shard == j.end() || !shard->is_object()) return false;
  if (NumberOr(*shard, "index", -1) != f.spec.index || NumberOr(*shard, "count", -1) != f.spec.count) return false;
  if (!j.contains("config_hash") || j["config_hash"] != f.manifest->config_hash) return false;
  return NumberOr(j, "episodes", -1) + NumberOr(j, "errors", -1) == static_cast<double>(f.manifest->episodes.size());
}

std::string NameSome(const std::vector<Key>& keys) {
  std::string text;
  for (size_t i = 0; i < keys.size() && i < kNamedEpisodes; ++i) text += (i ? ", " : "") + EpisodeName(keys[i]);
  if (keys.size() > kNamedEpisodes) text += ", and " + std::to_string(keys.size() - kNamedEpisodes) + " more";
  return text;
}

// Adds every number of `add` into `into` (profile seconds and counts), key by key.
void AddNumbers(ordered_json& into, const ordered_json& add) {
  for (const auto& [k, v] : add.items()) {
    if (v.is_number() && into.contains(k) && into[k].is_number()) {
      into[k] = into[k].get<double>() + v.get<double>();
    } else if (v.is_object() && into.contains(k) && into[k].is_object()) {
      AddNumbers(into[k], v);
    }
  }
}

struct Inspection {
  MergeResult result;
  std::vector<ShardFolder> folders;                     // by index
  std::map<int64_t, std::pair<size_t, size_t>> merged;  // selection position -> (folder, line)
  int reference = -1;                                   // a started shard's folder (its manifest describes the run)

  const ShardManifest* manifest() const {
    return reference < 0 ? nullptr : &*folders[static_cast<size_t>(reference)].manifest;
  }
};

Result<Inspection> Inspect(const std::vector<std::string>& inputs) {
  Inspection in;
  BN_ASSIGN_OR_RETURN(in.folders, FindShardFolders(inputs));
  for (ShardFolder& f : in.folders) BN_RETURN_IF_ERROR(LoadShardFolder(&f));
  BN_RETURN_IF_ERROR(CheckSameRun(in.folders));
  std::sort(in.folders.begin(), in.folders.end(),
            [](const ShardFolder& a, const ShardFolder& b) { return a.spec.index < b.spec.index; });
  MergeResult& r = in.result;
  r.shard_count = in.folders.front().spec.count;
  std::map<int, size_t> by_index;
  for (size_t i = 0; i < in.folders.size(); ++i) {
    by_index[in.folders[i].spec.index] = i;
    if (in.folders[i].manifest && in.reference < 0) in.reference = static_cast<int>(i);
  }
  if (in.manifest()) {
    r.selected_episodes = in.manifest()->selected_episodes;
    r.selection_hash = in.manifest()->selection_hash;
  }

  std::map<Key, const ShardFolder*> owner;  // the first shard holding each episode's row
  std::vector<std::string> duplicates;
  for (int index = 0; index < r.shard_count; ++index) {
    ShardStatus status;
    status.index = index;
    auto it = by_index.find(index);
    const ShardSpec spec{index, r.shard_count};
    if (it == by_index.end() || !in.folders[it->second].manifest) {
      // Its folder: the one found, or where `eval --shard` would make it when a single run folder was given.
      const bool one_run = inputs.size() == 1 && !fs::exists(fs::path(inputs[0]) / kShardManifestFile);
      status.dir = it != by_index.end() ? in.folders[it->second].dir
                   : one_run            ? (fs::path(inputs[0]) / "shards" / spec.Name()).string()
                                        : "";
      r.problems.push_back("shard " + spec.Name() + ": not started (" +
                           (status.dir.empty() ? std::string("no folder for it among the inputs")
                                               : "no " + (fs::path(status.dir) / kShardManifestFile).string()) +
                           ")");
      r.shards.push_back(status);
      continue;
    }
    const ShardFolder& f = in.folders[it->second];
    status.dir = f.dir;
    status.started = true;
    status.episodes = static_cast<int64_t>(f.manifest->episodes.size());
    std::map<Key, int64_t> position;
    for (const auto& e : f.manifest->episodes) position[{e.scene_id, e.episode_id}] = e.position;
    std::set<Key> seen;
    std::vector<Key> unexpected;
    for (size_t i = 0; i < f.rows.size(); ++i) {
      const Key key = f.rows[i].Key();
      auto pos = position.find(key);
      if (pos == position.end()) {
        unexpected.push_back(key);
        continue;
      }
      if (!seen.insert(key).second) {
        duplicates.push_back(EpisodeName(key) + ": more than one row in " + Label(f));
        ++r.duplicate_rows;
        continue;
      }
      auto [o, inserted] = owner.emplace(key, &f);
      if (!inserted) {
        duplicates.push_back(EpisodeName(key) + ": in " + Label(*o->second) + " and " + Label(f));
        ++r.duplicate_rows;
        continue;
      }
      in.merged[pos->second] = {it->second, i};
    }
    status.done = static_cast<int64_t>(seen.size());
    if (!unexpected.empty()) {
      r.problems.push_back(
          Label(f) + ": " + std::to_string(unexpected.size()) +
          " rows of episodes not assigned to it (its episodes.jsonl mixes runs): " + NameSome(unexpected));
      r.duplicate_rows += static_cast<int64_t>(unexpected.size());
    }
    std::vector<Key> missing;
    for (const auto& e : f.manifest->episodes) {
      if (!seen.count({e.scene_id, e.episode_id})) missing.push_back({e.scene_id, e.episode_id});
    }
    if (!missing.empty()) {
      r.problems.push_back(Label(f) + ": " + std::to_string(missing.size()) + " of " + std::to_string(status.episodes) +
                           " episodes missing (still running, or interrupted: `batchnav eval ... --shard " +
                           spec.Text() + " --resume` continues it): " + NameSome(missing));
    } else if (!SummaryIsFinal(f)) {
      r.problems.push_back(Label(f) +
                           ": every episode is done but its summary.json is not written yet (still finishing, "
                           "or killed at the end: `--resume` writes it)");
    } else {
      status.complete = true;
    }
    r.shards.push_back(status);
  }
  r.problems.insert(r.problems.end(), duplicates.begin(), duplicates.end());
  r.merged_episodes = static_cast<int64_t>(in.merged.size());
  r.missing_episodes = r.selected_episodes - r.merged_episodes;
  r.complete = r.problems.empty() && in.manifest() != nullptr;
  return in;
}

// The merged summary.json: SummaryJson over the merged rows, with the shards' wall-time fields added up, plus
// "merged" (each shard's timings, its folder relative to the merged one, and what was missing).
std::string MergedSummaryJson(const Inspection& in, const std::vector<EpisodeRow>& rows, const fs::path& out_dir,
                              RunSummary* summary) {
  const MergeResult& r = in.result;
  double wall_s = 0;
  int64_t agent_steps = 0, resumed = 0;
  std::set<int64_t> threads, batches;
  bool all_profiled = true;
  ordered_json profile, shards = ordered_json::array();
  for (const ShardFolder& f : in.folders) {
    ordered_json s;
    s["index"] = f.spec.index;
    s["dir"] =
        fs::absolute(f.dir).lexically_normal().lexically_relative(fs::absolute(out_dir).lexically_normal()).string();
    s["episodes"] = f.manifest ? ordered_json(f.manifest->episodes.size()) : ordered_json(nullptr);
    s["complete"] = SummaryIsFinal(f);
    if (f.summary) {
      const ordered_json& j = *f.summary;
      wall_s += NumberOr(j, "wall_s", 0);
      agent_steps += static_cast<int64_t>(NumberOr(j, "agent_steps", 0));
      resumed += static_cast<int64_t>(NumberOr(j, "resumed_episodes", 0));
      if (j.contains("threads") && j["threads"].is_number_integer()) threads.insert(j["threads"].get<int64_t>());
      if (j.contains("batch") && j["batch"].is_number_integer()) batches.insert(j["batch"].get<int64_t>());
      for (const char* key : {"wall_s", "agent_steps", "steps_per_s", "resumed_episodes", "threads", "batch"}) {
        s[key] = j.contains(key) ? j[key] : ordered_json(nullptr);
      }
      if (j.contains("profile") && j["profile"].is_object()) {
        if (profile.is_null()) {
          profile = j["profile"];
        } else {
          AddNumbers(profile, j["profile"]);
        }
      } else {
        all_profiled = false;
      }
    } else {
      all_profiled = false;
    }
    shards.push_back(s);
  }
  *summary = Summarize(rows, wall_s);
  summary->agent_steps = agent_steps;
  summary->steps_per_s = wall_s > 0 ? static_cast<double>(agent_steps) / wall_s : 0;

  const ShardManifest& m = *in.manifest();
  RunRecord record;
  record.method = m.method;
  record.privileged_controller = m.privileged_controller;
  record.resumed_episodes = resumed;
  if (threads.size() == 1) record.threads = static_cast<int>(*threads.begin());
  if (batches.size() == 1) record.batch = static_cast<int>(*batches.begin());
  record.git_revision = m.git_revision;
  record.config_hash = m.config_hash;
  record.config_json = m.config_json;
  if (all_profiled && !profile.is_null()) record.profile_json = profile.dump();
  ordered_json j = ordered_json::parse(SummaryJson(*summary, record));
  j["merged"] = {{"shards", r.shard_count},
                 {"complete", r.complete},
                 {"selected_episodes", r.selected_episodes},
                 {"missing_episodes", r.missing_episodes},
                 {"duplicate_rows", r.duplicate_rows},
                 {"problems", r.problems},
                 {"per_shard", shards}};
  return j.dump(2) + "\n";
}

}  // namespace

Result<MergeResult> InspectShards(const std::vector<std::string>& inputs) {
  BN_ASSIGN_OR_RETURN(Inspection in, Inspect(inputs));
  return in.result;
}

Result<MergeResult> MergeShards(const MergeOptions& options) {
  BN_ASSIGN_OR_RETURN(Inspection in, Inspect(options.inputs));
  MergeResult& r = in.result;
  if (!r.complete && !options.allow_partial) return r;
  if (!in.manifest()) return InvalidArgument("no shard has started yet: nothing to merge");

  std::string out_dir = options.out_dir;
  if (out_dir.empty()) {
    if (options.inputs.size() != 1 || fs::exists(fs::path(options.inputs[0]) / kShardManifestFile)) {
      return InvalidArgument("--out is required when merging shard folders (the merged files go there)");
    }
    out_dir = options.inputs[0];
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return IoError("cannot create " + out_dir + ": " + ec.message());
  for (const ShardFolder& f : in.folders) {
    if (fs::equivalent(f.dir, out_dir, ec)) return InvalidArgument("--out " + out_dir + " is one of the shard folders");
  }
  const fs::path out(out_dir);
  r.episodes_path = (out / "episodes.jsonl").string();
  r.summary_path = (out / "summary.json").string();
  if (fs::exists(r.episodes_path)) {
    std::ifstream in_summary(r.summary_path);
    const ordered_json old = ordered_json::parse(in_summary, nullptr, /*allow_exceptions=*/false);
    if (!old.is_object() || !old.contains("merged")) {
      return InvalidArgument(r.episodes_path + " was not written by `batchnav merge` (" + r.summary_path +
                             " has no \"merged\" field): not replacing it; merge into another --out");
    }
  }
  // <out>/run.json as one unsharded run over the whole selection writes it (so `eval --resume` and the
  // results-folder checks treat the merge as that run): a shard's manifest with the selection's episodes.
  BN_RETURN_IF_ERROR(ReadRunManifest(out_dir).status());  // an existing run.json that is not a manifest stays
  const std::string reference_dir = in.folders[static_cast<size_t>(in.reference)].dir;
  BN_ASSIGN_OR_RETURN(std::optional<RunManifest> run, ReadRunManifest(reference_dir));
  if (run) {
    run->episode_count = in.manifest()->selected_episodes;
    run->episode_hash = in.manifest()->selection_hash;
    run->episodes_in_split = std::max(run->episodes_in_split, run->episode_count);
  }

  std::vector<EpisodeRow> rows;
  std::string episodes_text;
  for (const auto& [position, at] : in.merged) {
    const ShardFolder& f = in.folders[at.first];
    rows.push_back(f.rows[at.second]);
    episodes_text += f.lines[at.second] + "\n";
  }
  const std::string summary_text = MergedSummaryJson(in, rows, out, &r.summary);
  // The summary first: an interrupted merge leaves a merged summary.json, so the next merge may replace both.
  BN_RETURN_IF_ERROR(WriteFileBytes(r.summary_path, summary_text));
  BN_RETURN_IF_ERROR(WriteFileBytes(r.episodes_path, episodes_text));
  if (run) BN_RETURN_IF_ERROR(WriteRunManifest(out_dir, *run));
  r.written = true;
  r.method = in.manifest()->method;
  r.privileged_controller = in.manifest()->privileged_controller;
  r.table = FormatResultsTable(r.method, r.summary, r.privileged_controller);
  return r;
}

}  // namespace bn
