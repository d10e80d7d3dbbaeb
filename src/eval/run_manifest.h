#pragma once
// The run manifest, <out>/run.json: what a results folder was made from. `batchnav eval` writes it once the run
// is set up (config, dataset, simulator, policy and LLM client all valid) and before the first row, and
// `--resume` refuses a folder whose manifest disagrees with the new run. Sharding (one manifest per shard) and
// the study runner (a cell whose config changed) use the same hash and compare.
//
//   {"format": 1, "config_hash": "<sha256>", "config": {...resolved config...},
//    "episodes": {"count": 20, "hash": "<sha256>", "in_split": 2000},
//    "split_file": "...", "scenes_dir": "...", "git_revision": "...", "batchnav_version": "0.1.0",
//    "created_utc": "2025-01-01T12:00:00Z", "updated_utc": "..."}
//
// Result-neutral keys (ResultNeutralConfigKeys) are left out of the hash and the compare: how the run is
// executed (eval.threads, eval.batch, llm.max_in_flight), where things are (dataset.path, dataset.scenes_dir,
// dataset.episodes — the episodes' content is hashed instead —, llm.base_url, llm.cache_path) and the name of
// the key's environment variable (llm.api_key_env). Everything else may change a row. Command-line flags that
// are not config keys (--threads, --batch, --out, --quiet, --profile, --save-vis) do not enter the manifest;
// --episodes does, as the episode selection.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/sim/episode_source.h"

namespace bn {

class ConfigSchema;

inline constexpr char kRunManifestFile[] = "run.json";

struct RunManifest {
  std::string config_hash;             // ConfigHash(config_json)
  std::string config_json = "{}";      // the resolved config (ConfigTree::ToJson), compact
  int64_t episode_count = 0;           // the run's episodes, in file order ...
  std::string episode_hash;            // ... and EpisodeListHash over them
  int64_t episodes_in_split = 0;       // before --episodes
  std::string split_file, scenes_dir;  // where they were read from (recorded, not compared)
  std::string git_revision, batchnav_version;
  std::string created_utc, updated_utc;
};

// The config keys that cannot change an episodes.jsonl row (see the header comment), sorted.
const std::vector<std::string>& ResultNeutralConfigKeys();
bool IsResultNeutralConfigKey(const std::string& key);

// SHA-256 (hex) over the resolved config's result-affecting keys: "key=<value as JSON>\n" sorted by key.
// `config_json` is nested objects as ConfigTree::ToJson writes them; "{}" hashes to the hash of nothing.
std::string ConfigHash(const std::string& config_json);

// The dotted keys whose values differ between two resolved configs (nested JSON objects as ConfigTree::ToJson
// writes them), sorted; result-neutral keys are skipped unless `include_neutral`. A key present on one side
// only differs, except — when `schema` is given — if the present value is the schema's default (a key added
// by a newer batchnav, at the value the older one behaved as). Malformed JSON compares as empty.
std::vector<std::string> DifferingConfigKeys(const std::string& a_json, const std::string& b_json,
                                             const ConfigSchema* schema = nullptr, bool include_neutral = false);

// SHA-256 (hex) over what decides each episode's results, in order: scene id, episode id, goal category and id,
// start pose, view points, goal object ids (exact float bits) and the validation error, if any.
class EpisodeListHasher {
 public:
  EpisodeListHasher();
  ~EpisodeListHasher();
  void Add(const RunEpisode& episode);
  int64_t count() const { return count_; }
  std::string Hex() const;  // of the episodes added so far

 private:
  struct State;
  State* state_;
  int64_t count_ = 0;
};
// The hash of episodes[0, count).
std::string EpisodeListHash(const std::vector<RunEpisode>& episodes, size_t count);

// The manifest of a run over `episodes` (its selection, in order) of a split holding `episodes_in_split`.
RunManifest MakeRunManifest(const std::string& config_json, const std::vector<RunEpisode>& episodes,
                            size_t episodes_in_split, const std::string& split_file, const std::string& scenes_dir);

std::string RunManifestToJson(const RunManifest& manifest);
// ParseError naming `path` when the text is not a manifest of this format.
Result<RunManifest> RunManifestFromJson(const std::string& text, const std::string& path);
// <dir>/run.json, written atomically (temporary file + rename).
Status WriteRunManifest(const std::string& dir, const RunManifest& manifest);
// nullopt when <dir>/run.json does not exist.
Result<std::optional<RunManifest>> ReadRunManifest(const std::string& dir);

// Ok when a run with `config_json` over `episodes` (the new run's selection, in order) may continue the run
// recorded in `recorded`: the result-affecting config keys agree and the recorded episodes are a prefix of the
// new selection (so --episodes may grow on resume, never shrink). Otherwise InvalidArgument naming the folder,
// each differing key with both values, or the episode counts / the mismatching episode list.
Status CheckRunContinues(const RunManifest& recorded, const std::string& config_json,
                         const std::vector<RunEpisode>& episodes, const std::string& folder,
                         const ConfigSchema& schema);

}  // namespace bn
