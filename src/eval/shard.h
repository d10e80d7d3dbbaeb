#pragma once
// Splitting a run into N independent shards (`batchnav eval --shard I/N`) so that N machines evaluate one
// selection of episodes together and `batchnav merge` gives exactly the result of one unsplit run.
//
// The partition depends only on the selected episodes' scene ids (in selection order) and N, never on timing:
// scenes are taken in order of first appearance, each scene's episodes in selection order, and the
// concatenation is cut into N runs of equal length (sizes differ by at most one). A cut that falls inside a
// scene moves to the nearest scene boundary when that boundary is within kShardBoundarySlack of a share, so
// whole scenes stay together where that costs little balance; otherwise the scene is split and loaded by two
// shards. At most N-1 scenes are split, and each shard is within 2 * kShardBoundarySlack of the mean share.
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/sim/episode_source.h"

namespace bn {

// A cut may move this fraction of one shard's share (total / N episodes) to land on a scene boundary.
inline constexpr double kShardBoundarySlack = 0.05;

struct ShardSpec {
  int index = 0;  // 0-based
  int count = 1;  // 1 = the whole selection, no sharding

  bool sharded() const { return count > 1; }
  // "1-of-3": the shard's folder name under <out>/shards/.
  std::string Name() const;
  // "1/3", as given to --shard.
  std::string Text() const;
};

// "I/N" with 0 <= I < N (as given to --shard); errors name the text.
Result<ShardSpec> ParseShardSpec(const std::string& text);
// "I-of-N" (a shard folder's name) back to the spec; errors name the text.
Result<ShardSpec> ParseShardName(const std::string& name);

// The shard (0..count-1) of each episode, given the episodes' scene ids in selection order (see above).
std::vector<int> PartitionEpisodesByScene(const std::vector<std::string>& scene_ids, int count);

// The positions (into the selection, ascending) of the episodes in `shard`.
std::vector<size_t> ShardEpisodePositions(const std::vector<std::string>& scene_ids, const ShardSpec& shard);

// "key (value in a vs value in b)" for each result-affecting key that differs between two resolved configs
// (ConfigTree::ToJson text; the keys of run_manifest.h's DifferingConfigKeys), joined by ", ".
std::string DescribeConfigDifferences(const std::string& a_json, const std::string& b_json);

// <shard folder>/shard.json, written when a sharded run starts (before its first episode), so that `merge`
// can check shards against each other and name missing episodes while shards still run.
struct ShardManifest {
  ShardSpec shard;
  std::string method;
  bool privileged_controller = false;
  std::string git_revision;
  std::string config_hash;         // ConfigHash (run_manifest.h) of the resolved config
  std::string config_json = "{}";  // the resolved config
  int64_t selected_episodes = 0;   // in the whole selection (all shards)
  std::string selection_hash;      // EpisodeListHash (run_manifest.h) of the whole selection
  struct Episode {
    int64_t position = 0;  // in the whole selection
    std::string scene_id, episode_id;
  };
  std::vector<Episode> episodes;  // this shard's, in selection order
};

inline constexpr const char* kShardManifestFile = "shard.json";
std::string ShardManifestJson(const ShardManifest& manifest);
// Errors name the file and the field.
Result<ShardManifest> ReadShardManifest(const std::string& path);

// Keeps only `shard`'s episodes of the selection `episodes` (in selection order) and returns the shard's
// manifest with the shard, selection and episode fields filled; the caller adds method, config and revision.
ShardManifest SelectShard(const ShardSpec& shard, std::vector<RunEpisode>* episodes);

// For --resume into a shard folder: its shard.json, when there is one, must describe the same shard of the same
// selection under the same config; otherwise the error says what differs.
Status CheckShardManifestMatches(const std::string& dir, const ShardManifest& expected);

// summary.json's "shard" field: {"index", "count", "episodes" (this shard's), "selected_episodes" (all shards')}.
std::string ShardSummaryJson(const ShardManifest& manifest);

}  // namespace bn
