#include "src/eval/run_manifest.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>

#include "src/core/json_depth.h"
#include "src/core/log.h"
#include "src/data/gzip.h"
#include "src/eval/config.h"
#include "src/llm/sha256.h"

namespace bn {

namespace {

using Json = nlohmann::ordered_json;

constexpr int kManifestFormat = 1;

// Dotted key -> the value as compact JSON text, for nested objects as ConfigTree::ToJson writes them.
std::map<std::string, std::string> Flatten(const std::string& config_json) {
  std::map<std::string, std::string> out;
  if (!CheckJsonNesting(config_json, "config").ok()) return out;
  const Json root = Json::parse(config_json, nullptr, /*allow_exceptions=*/false);
  if (!root.is_object()) return out;
  std::vector<std::pair<std::string, const Json*>> stack{{"", &root}};
  while (!stack.empty()) {
    auto [prefix, node] = stack.back();
    stack.pop_back();
    for (const auto& [k, v] : node->items()) {
      const std::string key = prefix.empty() ? k : prefix + "." + k;
      if (v.is_object() && !v.empty()) {
        stack.emplace_back(key, &v);
      } else {
        out[key] = v.dump(-1, ' ', false, Json::error_handler_t::replace);
      }
    }
  }
  return out;
}

std::string DefaultText(const ConfigSchema& schema, const std::string& key) {
  const ConfigKey* k = schema.Find(key);
  if (!k) return "";
  Json j;
  std::visit([&](const auto& v) { j = v; }, k->default_value);
  return j.dump();
}

std::string Shorten(const std::string& text) { return text.size() > 80 ? text.substr(0, 77) + "..." : text; }

}  // namespace

const std::vector<std::string>& ResultNeutralConfigKeys() {
  static const std::vector<std::string> kKeys = {
      "dataset.episodes",  // where the split file is; its episodes are hashed instead
      "dataset.path",      // where our layout is
      "dataset.scenes_dir",
      "eval.batch",  // rows do not depend on batch size or threads (the determinism contract)
      "eval.threads",
      "llm.api_key_env",  // the name of the variable, not the key
      "llm.base_url",     // where the server listens; the model and sampling keys stay in the hash
      "llm.cache_path",     "llm.max_in_flight",
  };
  return kKeys;
}

bool IsResultNeutralConfigKey(const std::string& key) {
  const auto& keys = ResultNeutralConfigKeys();
  return std::binary_search(keys.begin(), keys.end(), key);
}

std::string ConfigHash(const std::string& config_json) {
  llm::Sha256 sha;
  for (const auto& [key, value] : Flatten(config_json)) {
    if (IsResultNeutralConfigKey(key)) continue;
    sha.Update(key);
    sha.Update("=");
    sha.Update(value);
    sha.Update("\n");
  }
  return sha.FinishHex();
}

std::vector<std::string> DifferingConfigKeys(const std::string& a_json, const std::string& b_json,
                                             const ConfigSchema* schema, bool include_neutral) {
  const auto a = Flatten(a_json), b = Flatten(b_json);
  std::vector<std::string> keys;
  auto consider = [&](const std::string& key, const std::string* va, const std::string* vb) {
    if (!include_neutral && IsResultNeutralConfigKey(key)) return;
    if (va && vb) {
      if (*va != *vb) keys.push_back(key);
      return;
    }
    const std::string& present = va ? *va : *vb;
    if (schema && DefaultText(*schema, key) == present) return;
    keys.push_back(key);
  };
  for (const auto& [key, value] : a) {
    auto it = b.find(key);
    consider(key, &value, it == b.end() ? nullptr : &it->second);
  }
  for (const auto& [key, value] : b) {
    if (!a.count(key)) consider(key, nullptr, &value);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

struct EpisodeListHasher::State {
  llm::Sha256 sha;
};

EpisodeListHasher::EpisodeListHasher() : state_(new State) {}
EpisodeListHasher::~EpisodeListHasher() { delete state_; }

void EpisodeListHasher::Add(const RunEpisode& e) {
  // Length-prefixed fields, numbers by their bits: two different episodes never serialise alike.
  auto text = [&](const std::string& s) {
    const uint64_t n = s.size();
    state_->sha.Update(std::string_view(reinterpret_cast<const char*>(&n), sizeof(n)));
    state_->sha.Update(s);
  };
  auto bytes = [&](const void* p, size_t n) { state_->sha.Update(std::string_view(static_cast<const char*>(p), n)); };
  const EpisodeSpec& s = e.spec;
  text(s.scene_id);
  text(s.episode_id);
  text(s.object_category);
  bytes(&s.object_goal, sizeof(s.object_goal));
  const float pose[4] = {s.start.position.x, s.start.position.y, s.start.position.z, s.start.yaw_rad};
  bytes(pose, sizeof(pose));
  const uint64_t nv = s.view_points.size(), ng = s.goal_object_ids.size();
  bytes(&nv, sizeof(nv));
  for (const Vec3f& v : s.view_points) {
    const float p[3] = {v.x, v.y, v.z};
    bytes(p, sizeof(p));
  }
  bytes(&ng, sizeof(ng));
  if (ng) bytes(s.goal_object_ids.data(), ng * sizeof(int32_t));
  text(e.error);
  ++count_;
}

std::string EpisodeListHasher::Hex() const {
  llm::Sha256 copy = state_->sha;
  return copy.FinishHex();
}

std::string EpisodeListHash(const std::vector<RunEpisode>& episodes, size_t count) {
  EpisodeListHasher h;
  for (size_t i = 0; i < std::min(count, episodes.size()); ++i) h.Add(episodes[i]);
  return h.Hex();
}

RunManifest MakeRunManifest(const std::string& config_json, const std::vector<RunEpisode>& episodes,
                            size_t episodes_in_split, const std::string& split_file, const std::string& scenes_dir) {
  RunManifest m;
  m.config_json = config_json;
  m.config_hash = ConfigHash(config_json);
  m.episode_count = static_cast<int64_t>(episodes.size());
  m.episode_hash = EpisodeListHash(episodes, episodes.size());
  m.episodes_in_split = static_cast<int64_t>(std::max(episodes_in_split, episodes.size()));
  m.split_file = split_file;
  m.scenes_dir = scenes_dir;
  m.git_revision = GitRevision();
  m.batchnav_version = BatchnavVersion();
  m.created_utc = m.updated_utc = UtcNow();
  return m;
}

std::string RunManifestToJson(const RunManifest& m) {
  Json config = Json::parse(m.config_json, nullptr, false);
  if (config.is_discarded()) config = Json::object();
  const Json j = {
      {"format", kManifestFormat},
      {"config_hash", m.config_hash},
      {"config", config},
      {"episodes", {{"count", m.episode_count}, {"hash", m.episode_hash}, {"in_split", m.episodes_in_split}}},
      {"split_file", m.split_file},
      {"scenes_dir", m.scenes_dir},
      {"git_revision", m.git_revision},
      {"batchnav_version", m.batchnav_version},
      {"created_utc", m.created_utc},
      {"updated_utc", m.updated_utc}};
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

Result<RunManifest> RunManifestFromJson(const std::string& text, const std::string& path) {
  BN_RETURN_IF_ERROR(CheckJsonNesting(text, path));
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return ParseError(path + ": not a JSON object (a batchnav run manifest)");
  auto string_of = [&](const Json& o, const char* key, std::string* out) -> Status {
    auto it = o.find(key);
    if (it == o.end() || !it->is_string()) return ParseError(path + ": field '" + key + "' must be a string");
    *out = it->get<std::string>();
    return Status::Ok();
  };
  auto int_of = [&](const Json& o, const char* key, int64_t* out) -> Status {
    auto it = o.find(key);
    if (it == o.end() || !it->is_number_integer() || (it->is_number_unsigned() && it->get<uint64_t>() > INT64_MAX)) {
      return ParseError(path + ": field '" + key + "' must be an integer");
    }
    *out = it->get<int64_t>();
    return Status::Ok();
  };
  int64_t format = 0;
  BN_RETURN_IF_ERROR(int_of(j, "format", &format));
  if (format != kManifestFormat) {
    return ParseError(path + ": run manifest format " + std::to_string(format) + " (this batchnav reads format " +
                      std::to_string(kManifestFormat) + ")");
  }
  RunManifest m;
  BN_RETURN_IF_ERROR(string_of(j, "config_hash", &m.config_hash));
  auto config = j.find("config");
  if (config == j.end() || !config->is_object()) return ParseError(path + ": field 'config' must be an object");
  m.config_json = config->dump(-1, ' ', false, Json::error_handler_t::replace);
  auto episodes = j.find("episodes");
  if (episodes == j.end() || !episodes->is_object()) return ParseError(path + ": field 'episodes' must be an object");
  BN_RETURN_IF_ERROR(int_of(*episodes, "count", &m.episode_count));
  BN_RETURN_IF_ERROR(string_of(*episodes, "hash", &m.episode_hash));
  BN_RETURN_IF_ERROR(int_of(*episodes, "in_split", &m.episodes_in_split));
  if (m.episode_count < 0 || m.episodes_in_split < m.episode_count) {
    return ParseError(path + ": episode counts are inconsistent");
  }
  for (auto [key, out] : {std::pair<const char*, std::string*>{"split_file", &m.split_file},
                          {"scenes_dir", &m.scenes_dir},
                          {"git_revision", &m.git_revision},
                          {"batchnav_version", &m.batchnav_version},
                          {"created_utc", &m.created_utc},
                          {"updated_utc", &m.updated_utc}}) {
    BN_RETURN_IF_ERROR(string_of(j, key, out));
  }
  return m;
}

Status WriteRunManifest(const std::string& dir, const RunManifest& manifest) {
  return WriteFileBytes((std::filesystem::path(dir) / kRunManifestFile).string(), RunManifestToJson(manifest));
}

Result<std::optional<RunManifest>> ReadRunManifest(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kRunManifestFile).string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::optional<RunManifest>();
  BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(path));
  BN_ASSIGN_OR_RETURN(RunManifest m, RunManifestFromJson(text, path));
  return std::optional<RunManifest>(std::move(m));
}

Status CheckRunContinues(const RunManifest& recorded, const std::string& config_json,
                         const std::vector<RunEpisode>& episodes, const std::string& folder,
                         const ConfigSchema& schema) {
  const std::string manifest = (std::filesystem::path(folder) / kRunManifestFile).string();
  if (recorded.config_hash != ConfigHash(config_json)) {
    const std::vector<std::string> keys = DifferingConfigKeys(recorded.config_json, config_json, &schema);
    if (!keys.empty()) {
      const auto before = Flatten(recorded.config_json), now = Flatten(config_json);
      std::string list;
      for (const std::string& k : keys) {
        auto b = before.find(k), n = now.find(k);
        list += "\n  " + k + ": " + (b == before.end() ? "(absent)" : Shorten(b->second)) + " in the folder, " +
                (n == now.end() ? "(absent)" : Shorten(n->second)) + " now";
      }
      return InvalidArgument("--resume: " + folder + " holds a run with another config (" + manifest + "); " +
                             std::to_string(keys.size()) + " key" + (keys.size() == 1 ? " differs" : "s differ") + ":" +
                             list +
                             "\nresume with the same config, or start a new run with --overwrite or another --out");
    }
  }
  const size_t count = static_cast<size_t>(recorded.episode_count);
  if (episodes.size() < count) {
    return InvalidArgument("--resume: " + folder + " holds a run over " + std::to_string(count) +
                           " episodes; this run selects " + std::to_string(episodes.size()) +
                           " (--episodes may grow on resume, not shrink)");
  }
  if (EpisodeListHash(episodes, count) != recorded.episode_hash) {
    return InvalidArgument("--resume: " + folder +
                           " holds a run over other episodes (another dataset, split or "
                           "episode file: the first " +
                           std::to_string(count) + " episodes differ from " + recorded.split_file + "'s)");
  }
  return Status::Ok();
}

}  // namespace bn
