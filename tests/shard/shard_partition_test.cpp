#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "src/eval/shard.h"

namespace bn {
namespace {

// Scene ids for consecutive scenes of the given sizes ("s0" x sizes[0], "s1" x sizes[1], ...).
std::vector<std::string> Scenes(const std::vector<int>& sizes) {
  std::vector<std::string> ids;
  for (size_t s = 0; s < sizes.size(); ++s)
    ids.insert(ids.end(), static_cast<size_t>(sizes[s]), "s" + std::to_string(s));
  return ids;
}

std::vector<int64_t> ShardSizes(const std::vector<int>& shard_of, int count) {
  std::vector<int64_t> sizes(static_cast<size_t>(count), 0);
  for (int s : shard_of) sizes[static_cast<size_t>(s)]++;
  return sizes;
}

// Scenes whose episodes went to more than one shard.
int SplitScenes(const std::vector<std::string>& scenes, const std::vector<int>& shard_of) {
  std::map<std::string, std::set<int>> shards;
  for (size_t i = 0; i < scenes.size(); ++i) shards[scenes[i]].insert(shard_of[i]);
  int split = 0;
  for (const auto& [scene, s] : shards) split += s.size() > 1;
  return split;
}

TEST(ShardSpec, ParsesIofN) {
  auto spec = ParseShardSpec("1/3");
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->index, 1);
  EXPECT_EQ(spec->count, 3);
  EXPECT_EQ(spec->Name(), "1-of-3");
  EXPECT_EQ(spec->Text(), "1/3");
  EXPECT_TRUE(ParseShardSpec("0/1").ok());
  auto named = ParseShardName("2-of-5");
  ASSERT_TRUE(named.ok());
  EXPECT_EQ(named->index, 2);
  EXPECT_EQ(named->count, 5);
  for (const char* bad : {"3/3", "-1/3", "a/3", "1/0", "1", "/3", "1/", "1/3/4", " 1/3", "1/999999"}) {
    auto r = ParseShardSpec(bad);
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find(std::string("'") + bad + "'"), std::string::npos) << r.status().message();
  }
  EXPECT_FALSE(ParseShardName("1-of-1x").ok());
}

TEST(ShardPartition, EqualScenesThatDivideStayWhole) {
  const auto scenes = Scenes(std::vector<int>(20, 100));  // data/proc-val: 20 houses x 100 episodes
  for (int n : {1, 2, 4, 5, 10, 20}) {
    const auto shard_of = PartitionEpisodesByScene(scenes, n);
    EXPECT_EQ(SplitScenes(scenes, shard_of), 0) << n;
    for (int64_t size : ShardSizes(shard_of, n)) EXPECT_EQ(size, 2000 / n) << n;
  }
}

TEST(ShardPartition, ASceneIsSplitWhenWholeScenesWouldUnbalance) {
  // 20 x 100 into 3 (slack: 5 % of 666.7 = 33 episodes): the cut at 666 is 34 from the nearest scene boundary
  // (700), so that scene is split; the cut at 1333 moves to the boundary at 1300.
  const auto scenes = Scenes(std::vector<int>(20, 100));
  const auto shard_of = PartitionEpisodesByScene(scenes, 3);
  EXPECT_EQ(ShardSizes(shard_of, 3), (std::vector<int64_t>{666, 634, 700}));
  EXPECT_EQ(SplitScenes(scenes, shard_of), 1);
  // The small test dataset: 2 scenes x 10 into 3.
  const auto small = Scenes({10, 10});
  EXPECT_EQ(ShardSizes(PartitionEpisodesByScene(small, 3), 3), (std::vector<int64_t>{6, 7, 7}));
}

TEST(ShardPartition, CutsMoveToANearbySceneBoundary) {
  // 400 episodes into 2: the ideal cut (200) is 5 from the boundary at 205, within the slack of 10.
  const auto scenes = Scenes({110, 95, 95, 100});
  const auto shard_of = PartitionEpisodesByScene(scenes, 2);
  EXPECT_EQ(ShardSizes(shard_of, 2), (std::vector<int64_t>{205, 195}));
  EXPECT_EQ(SplitScenes(scenes, shard_of), 0);
  // Shard 0 holds the first two scenes.
  for (size_t i = 0; i < scenes.size(); ++i) EXPECT_EQ(shard_of[i], i < 205 ? 0 : 1) << i;
}

TEST(ShardPartition, FewerEpisodesThanShards) {
  const auto scenes = Scenes({1, 1});
  const auto shard_of = PartitionEpisodesByScene(scenes, 4);
  EXPECT_EQ(ShardSizes(shard_of, 4), (std::vector<int64_t>{0, 1, 0, 1}));
  EXPECT_TRUE(PartitionEpisodesByScene({}, 3).empty());
}

TEST(ShardPartition, InterleavedScenesAreGrouped) {
  // a b a b a b ... : shard 0 takes scene a, shard 1 scene b, whatever the file order.
  std::vector<std::string> scenes;
  for (int i = 0; i < 40; ++i) scenes.push_back(i % 2 ? "b" : "a");
  const auto shard_of = PartitionEpisodesByScene(scenes, 2);
  for (size_t i = 0; i < scenes.size(); ++i) EXPECT_EQ(shard_of[i], scenes[i] == "a" ? 0 : 1) << i;
  const auto positions = ShardEpisodePositions(scenes, ShardSpec{1, 2});
  ASSERT_EQ(positions.size(), 20u);
  EXPECT_TRUE(std::is_sorted(positions.begin(), positions.end()));
  EXPECT_EQ(positions.front(), 1u);
}

// Random scene lists: the shards are disjoint and cover every episode, within the balance bound, split at most
// N-1 scenes, and are a function of the list and N only.
TEST(ShardPartition, PropertiesOnRandomSelections) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int scene_count = 1 + static_cast<int>(rng() % 30);
    std::vector<int> sizes;
    for (int s = 0; s < scene_count; ++s) sizes.push_back(1 + static_cast<int>(rng() % 200));
    std::vector<std::string> scenes = Scenes(sizes);
    if (trial % 3 == 0) std::shuffle(scenes.begin(), scenes.end(), rng);  // scenes interleaved in the file
    const int n = 1 + static_cast<int>(rng() % 8);
    const auto shard_of = PartitionEpisodesByScene(scenes, n);
    ASSERT_EQ(shard_of.size(), scenes.size());
    EXPECT_EQ(shard_of, PartitionEpisodesByScene(scenes, n));
    const double share = static_cast<double>(scenes.size()) / n;
    const double bound = 2 * std::floor(share * kShardBoundarySlack) + 1;
    const auto shard_sizes = ShardSizes(shard_of, n);
    for (int64_t size : shard_sizes) {
      EXPECT_LE(std::abs(static_cast<double>(size) - share), bound) << "trial " << trial;
    }
    EXPECT_LE(SplitScenes(scenes, shard_of), n - 1) << "trial " << trial;
    // The positions of all shards together are every episode exactly once.
    std::vector<size_t> all;
    for (int k = 0; k < n; ++k) {
      const auto positions = ShardEpisodePositions(scenes, ShardSpec{k, n});
      EXPECT_EQ(static_cast<int64_t>(positions.size()), shard_sizes[static_cast<size_t>(k)]);
      all.insert(all.end(), positions.begin(), positions.end());
    }
    std::sort(all.begin(), all.end());
    for (size_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i], i) << "trial " << trial;
  }
}

}  // namespace
}  // namespace bn
