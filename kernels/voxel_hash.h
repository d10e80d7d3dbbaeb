#pragma once
// Per-voxel point sums in an open-addressing hash table, shared by VoxelDownsample and AccumulateNavigableRays.
// Keys pack three voxel indices in [-2^20, 2^20) into 21 bits each; slots are listed in first-insertion order
// (`used`), and growth keeps that order, so what a caller reads back does not depend on the table's size.
// Inline: VoxelSlot runs once per run of same-voxel points in the map stage.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace bn::kernels {

struct VoxelTable {
  std::vector<int64_t> keys;  // kEmptyVoxelKey where free; the size is a power of two
  std::vector<double> sum_x, sum_y, sum_h;
  std::vector<int32_t> count;
  std::vector<int32_t> used;  // slots in first-insertion order
};

constexpr int64_t kEmptyVoxelKey = -1;

inline int64_t PackVoxelKey(int64_t x, int64_t y, int64_t h) {
  constexpr int64_t kBias = int64_t{1} << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  return ((x + kBias) & kMask) | (((y + kBias) & kMask) << 21) | (((h + kBias) & kMask) << 42);
}

// The murmur3 finaliser's first half: packed keys differ in few bits, the slot index needs them spread.
inline uint64_t MixVoxelKey(int64_t k) {
  uint64_t x = static_cast<uint64_t>(k);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

// An empty table of `capacity` slots (a power of two).
inline void InitVoxelTable(VoxelTable* t, std::size_t capacity) {
  t->keys.assign(capacity, kEmptyVoxelKey);
  t->sum_x.assign(capacity, 0);
  t->sum_y.assign(capacity, 0);
  t->sum_h.assign(capacity, 0);
  t->count.assign(capacity, 0);
  t->used.clear();
  t->used.reserve(capacity / 2);
}

// Empties the table, keeping its capacity; `initial_capacity` on first use (or after a bad resize).
inline void ResetVoxelTable(VoxelTable* t, std::size_t initial_capacity) {
  if (t->keys.empty() || (t->keys.size() & (t->keys.size() - 1)) != 0) {
    InitVoxelTable(t, initial_capacity);
    return;
  }
  for (int32_t slot : t->used) t->keys[static_cast<std::size_t>(slot)] = kEmptyVoxelKey;
  t->used.clear();
}

// The slot of `key`, inserted with zero sums when new. The caller keeps the table at most half full
// (GrowVoxelTableIfHalfFull before each insertion).
inline int32_t VoxelSlot(VoxelTable* t, int64_t key) {
  const std::size_t mask = t->keys.size() - 1;
  for (std::size_t i = MixVoxelKey(key) & mask;; i = (i + 1) & mask) {
    if (t->keys[i] == key) return static_cast<int32_t>(i);
    if (t->keys[i] == kEmptyVoxelKey) {
      t->keys[i] = key;
      t->sum_x[i] = t->sum_y[i] = t->sum_h[i] = 0;
      t->count[i] = 0;
      t->used.push_back(static_cast<int32_t>(i));
      return static_cast<int32_t>(i);
    }
  }
}

// Doubles the table while it is half full, keeping the insertion order of the used slots.
inline void GrowVoxelTableIfHalfFull(VoxelTable* t) {
  if (t->used.size() * 2 < t->keys.size()) return;
  VoxelTable old;
  std::swap(old, *t);
  InitVoxelTable(t, old.keys.size() * 2);
  for (int32_t slot : old.used) {
    const int32_t j = VoxelSlot(t, old.keys[static_cast<std::size_t>(slot)]);
    t->sum_x[j] = old.sum_x[slot];
    t->sum_y[j] = old.sum_y[slot];
    t->sum_h[j] = old.sum_h[slot];
    t->count[j] = old.count[slot];
  }
}

}  // namespace bn::kernels
