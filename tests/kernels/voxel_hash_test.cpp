// The shared per-voxel sums table: first-insertion order and sums survive growth; a reset empties it.
#include "kernels/voxel_hash.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <vector>

namespace bn::kernels {
namespace {

TEST(VoxelHash, PackedKeysDifferForNeighboursAndNegativeIndices) {
  std::set<int64_t> keys;
  for (int64_t x = -2; x <= 2; ++x) {
    for (int64_t y = -2; y <= 2; ++y) {
      for (int64_t h = -2; h <= 2; ++h) keys.insert(PackVoxelKey(x, y, h));
    }
  }
  EXPECT_EQ(keys.size(), 125u);
  EXPECT_EQ(keys.count(kEmptyVoxelKey), 0u);
  EXPECT_NE(PackVoxelKey(-(int64_t{1} << 20), 0, 0), PackVoxelKey((int64_t{1} << 20) - 1, 0, 0));
}

TEST(VoxelHash, GrowthKeepsFirstInsertionOrderAndSums) {
  VoxelTable t;
  ResetVoxelTable(&t, 8);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int64_t> coord(-300, 300);
  std::vector<int64_t> order;
  std::map<int64_t, std::pair<double, int32_t>> ref;
  for (int i = 0; i < 20000; ++i) {
    const int64_t key = PackVoxelKey(coord(rng), coord(rng), coord(rng) % 4);
    const double x = static_cast<double>(i % 97);
    GrowVoxelTableIfHalfFull(&t);
    const int32_t slot = VoxelSlot(&t, key);
    t.sum_x[slot] += x;
    t.count[slot] += 1;
    auto [it, inserted] = ref.emplace(key, std::make_pair(0.0, 0));
    if (inserted) order.push_back(key);
    it->second.first += x;
    it->second.second += 1;
  }
  ASSERT_GT(t.keys.size(), 8u * 1024);  // it grew many times
  EXPECT_LE(t.used.size() * 2, t.keys.size());
  ASSERT_EQ(t.used.size(), order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const int32_t slot = t.used[i];
    ASSERT_EQ(t.keys[slot], order[i]) << i;
    EXPECT_EQ(t.sum_x[slot], ref[order[i]].first);
    EXPECT_EQ(t.count[slot], ref[order[i]].second);
  }
}

TEST(VoxelHash, ResetEmptiesTheTableAndANewSlotStartsAtZero) {
  VoxelTable t;
  ResetVoxelTable(&t, 16);
  const int32_t a = VoxelSlot(&t, PackVoxelKey(1, 2, 3));
  t.sum_x[a] = 5;
  t.count[a] = 2;
  EXPECT_EQ(VoxelSlot(&t, PackVoxelKey(1, 2, 3)), a);
  ResetVoxelTable(&t, 16);
  EXPECT_TRUE(t.used.empty());
  EXPECT_EQ(t.keys.size(), 16u);
  const int32_t b = VoxelSlot(&t, PackVoxelKey(4, 5, 6));
  EXPECT_EQ(t.sum_x[b], 0);
  EXPECT_EQ(t.count[b], 0);
  const int32_t c = VoxelSlot(&t, PackVoxelKey(1, 2, 3));
  EXPECT_EQ(t.sum_x[c], 0);
  EXPECT_EQ(t.count[c], 0);
  EXPECT_EQ(t.used.size(), 2u);
}

}  // namespace
}  // namespace bn::kernels
