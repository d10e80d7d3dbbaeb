#include "src/eval/shard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "src/data/gzip.h"
#include "src/eval/run_manifest.h"

namespace bn {

std::string ShardSpec::Name() const { return std::to_string(index) + "-of-" + std::to_string(count); }
std::string ShardSpec::Text() const { return std::to_string(index) + "/" + std::to_string(count); }

namespace {

// "<I><sep><N>" with decimal I, N and 0 <= I < N < 100000.
Result<ShardSpec> ParseIndexCount(const std::string& text, const std::string& sep, const std::string& what) {
  const size_t at = text.find(sep);
  auto bad = [&](const std::string& why) { return InvalidArgument(what + " '" + text + "': " + why); };
  if (at == std::string::npos || at == 0 || at + sep.size() >= text.size()) {
    return bad("expected I" + sep + "N (0-based shard I of N)");
  }
  const std::string i_text = text.substr(0, at), n_text = text.substr(at + sep.size());
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 5 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(i_text) || !digits(n_text)) return bad("I and N must be whole numbers below 100000");
  ShardSpec spec;
  spec.index = std::stoi(i_text);
  spec.count = std::stoi(n_text);
  if (spec.count < 1) return bad("N must be at least 1");
  if (spec.index >= spec.count) return bad("I must be in [0, N-1] (shards are numbered from 0)");
  return spec;
}

}  // namespace

Result<ShardSpec> ParseShardSpec(const std::string& text) { return ParseIndexCount(text, "/", "--shard"); }
Result<ShardSpec> ParseShardName(const std::string& name) { return ParseIndexCount(name, "-of-", "shard folder"); }

std::vector<int> PartitionEpisodesByScene(const std::vector<std::string>& scene_ids, int count) {
  const size_t total = scene_ids.size();
  std::vector<int> shard_of(total, 0);
  if (count <= 1 || total == 0) return shard_of;

  // Episodes grouped by scene (scenes in order of first appearance), each group in selection order.
  std::map<std::string, size_t> group_of;
  std::vector<std::vector<size_t>> groups;
  for (size_t i = 0; i < total; ++i) {
    auto [it, inserted] = group_of.emplace(scene_ids[i], groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  std::vector<size_t> order, boundaries{0};  // order: the concatenation; boundaries: scene starts in it, and total
  order.reserve(total);
  for (const auto& g : groups) {
    order.insert(order.end(), g.begin(), g.end());
    boundaries.push_back(order.size());
  }

  const double share = static_cast<double>(total) / count;
  const auto slack = static_cast<size_t>(std::floor(share * kShardBoundarySlack));
  std::vector<size_t> cuts;  // cuts[k]: first position of shard k+1 in `order`
  for (int k = 1; k < count; ++k) {
    const size_t ideal = total * static_cast<size_t>(k) / static_cast<size_t>(count);
    size_t cut = ideal;
    // The nearest scene boundary (the lower one on a tie), if it is close enough.
    const auto above = std::lower_bound(boundaries.begin(), boundaries.end(), ideal);
    size_t best = *above - ideal;
    size_t best_at = *above;
    if (above != boundaries.begin() && ideal - *(above - 1) <= best) {
      best = ideal - *(above - 1);
      best_at = *(above - 1);
    }
    if (best <= slack) cut = best_at;
    cuts.push_back(cut);
  }
  // slack < share / 2, so moved cuts keep their order; a cut can only coincide with its neighbour when a
  // shard is empty (fewer episodes than shards), which the loop below handles the same way.
  int shard = 0;
  for (size_t pos = 0; pos < total; ++pos) {
    while (shard < count - 1 && pos >= cuts[static_cast<size_t>(shard)]) ++shard;
    shard_of[order[pos]] = shard;
  }
  return shard_of;
}

std::vector<size_t> ShardEpisodePositions(const std::vector<std::string>& scene_ids, const ShardSpec& shard) {
  const std::vector<int> shard_of = PartitionEpisodesByScene(scene_ids, shard.count);
  std::vector<size_t> positions;
  for (size_t i = 0; i < shard_of.size(); ++i) {
    if (shard_of[i] == shard.index) positions.push_back(i);
  }
  return positions;
}

std::string ShardManifestJson(const ShardManifest& m) {
  const nlohmann::ordered_json j = {{"shard", {{"index", m.shard.index}, {"count", m.shard.count}}},
                                    {"method", m.method},
                                    {"privileged_controller", m.privileged_controller},
                                    {"git_revision", m.git_revision},
                                    {"config_hash", m.config_hash},
                                    {"selected_episodes", m.selected_episodes},
                                    {"selection_hash", m.selection_hash},
                                    {"config", nlohmann::ordered_json::parse(m.config_json, nullptr, false)}};
  // One line per episode keeps the file readable and diffable.
  std::string text = j.dump(2);
  text.erase(text.rfind('}'));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  text += ",\n  \"episodes\": [";
  for (size_t i = 0; i < m.episodes.size(); ++i) {
    const auto& e = m.episodes[i];
    text += (i ? ",\n    " : "\n    ") + nlohmann::json::array({e.position, e.scene_id, e.episode_id}).dump();
  }
  text += m.episodes.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return text;
}

Result<ShardManifest> ReadShardManifest(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(path));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return ParseError(path + ": not a JSON object");
  auto bad = [&](const std::string& field) {
    return ParseError(path + ": field '" + field + "' is missing or malformed");
  };
  ShardManifest m;
  const auto shard = j.find("shard");
  if (shard == j.end() || !shard->is_object() || !shard->contains("index") || !shard->contains("count") ||
      !shard->at("index").is_number_integer() || !shard->at("count").is_number_integer()) {
    return bad("shard");
  }
  m.shard.index = shard->at("index").get<int>();
  m.shard.count = shard->at("count").get<int>();
  if (m.shard.count < 1 || m.shard.index < 0 || m.shard.index >= m.shard.count) return bad("shard");
  for (const char* field : {"method", "git_revision", "config_hash", "selection_hash"}) {
    if (!j.contains(field) || !j[field].is_string()) return bad(field);
  }
  m.method = j["method"];
  m.git_revision = j["git_revision"];
  m.config_hash = j["config_hash"];
  m.selection_hash = j["selection_hash"];
  if (!j.contains("privileged_controller") || !j["privileged_controller"].is_boolean())
    return bad("privileged_controller");
  m.privileged_controller = j["privileged_controller"];
  if (!j.contains("selected_episodes") || !j["selected_episodes"].is_number_integer()) return bad("selected_episodes");
  m.selected_episodes = j["selected_episodes"];
  if (j.contains("config")) m.config_json = j["config"].dump();
  if (!j.contains("episodes") || !j["episodes"].is_array()) return bad("episodes");
  for (const auto& e : j["episodes"]) {
    if (!e.is_array() || e.size() != 3 || !e[0].is_number_integer() || !e[1].is_string() || !e[2].is_string()) {
      return bad("episodes");
    }
    m.episodes.push_back({e[0].get<int64_t>(), e[1].get<std::string>(), e[2].get<std::string>()});
  }
  return m;
}

ShardManifest SelectShard(const ShardSpec& shard, std::vector<RunEpisode>* episodes) {
  ShardManifest m;
  m.shard = shard;
  std::vector<std::string> scene_ids;
  for (const RunEpisode& e : *episodes) scene_ids.push_back(e.spec.scene_id);
  m.selected_episodes = static_cast<int64_t>(episodes->size());
  m.selection_hash = EpisodeListHash(*episodes, episodes->size());
  std::vector<RunEpisode> mine;
  for (size_t position : ShardEpisodePositions(scene_ids, shard)) {
    RunEpisode& e = (*episodes)[position];
    m.episodes.push_back({static_cast<int64_t>(position), e.spec.scene_id, e.spec.episode_id});
    mine.push_back(std::move(e));
  }
  *episodes = std::move(mine);
  return m;
}

Status CheckShardManifestMatches(const std::string& dir, const ShardManifest& expected) {
  const std::string path = (std::filesystem::path(dir) / kShardManifestFile).string();
  if (!std::filesystem::exists(path)) return Status::Ok();
  BN_ASSIGN_OR_RETURN(ShardManifest found, ReadShardManifest(path));
  const std::string prefix = "--resume: " + path + " was written by a different run: ";
  if (found.shard.index != expected.shard.index || found.shard.count != expected.shard.count) {
    return InvalidArgument(prefix + "it is shard " + found.shard.Text() + ", not " + expected.shard.Text());
  }
  if (found.config_hash != expected.config_hash) {
    return InvalidArgument(prefix + "it was run with another config (" +
                           DescribeConfigDifferences(found.config_json, expected.config_json) +
                           "); use the same config, or another --out");
  }
  if (found.selection_hash != expected.selection_hash) {
    return InvalidArgument(prefix + "it shards a different episode selection (" +
                           std::to_string(found.selected_episodes) + " vs " +
                           std::to_string(expected.selected_episodes) + " episodes, or other episodes)");
  }
  return Status::Ok();
}

std::string ShardSummaryJson(const ShardManifest& m) {
  nlohmann::ordered_json j;
  j["index"] = m.shard.index;
  j["count"] = m.shard.count;
  j["episodes"] = m.episodes.size();
  j["selected_episodes"] = m.selected_episodes;
  return j.dump();
}

std::string DescribeConfigDifferences(const std::string& a_json, const std::string& b_json) {
  const nlohmann::json a = nlohmann::json::parse(a_json, nullptr, false),
                       b = nlohmann::json::parse(b_json, nullptr, false);
  auto value = [](const nlohmann::json& j, const std::string& key) -> std::string {
    std::string pointer = "/" + key;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const nlohmann::json::json_pointer at(pointer);
    return j.is_object() && j.contains(at) ? j.at(at).dump() : "absent";
  };
  std::string text;
  for (const std::string& key : DifferingConfigKeys(a_json, b_json)) {
    text += (text.empty() ? "" : ", ") + key + " (" + value(a, key) + " vs " + value(b, key) + ")";
  }
  return text;
}

}  // namespace bn
