#include "kernels/voxel_index.h"

namespace bn::kernels {

namespace {

constexpr std::size_t kInitialSlots = std::size_t{1} << 14;

uint64_t MixKey(int64_t key) {
  uint64_t x = static_cast<uint64_t>(key);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

// Places ordinal `ordinal` of `key` into a free slot (the key is known to be absent).
void Place(VoxelIndex* v, int64_t key, int32_t ordinal) {
  const std::size_t mask = v->table.size() - 1;
  std::size_t i = MixKey(key) & mask;
  while (v->table[i].key != kNoVoxelKey) i = (i + 1) & mask;
  v->table[i] = {key, ordinal};
  v->slots[static_cast<std::size_t>(ordinal)] = static_cast<int32_t>(i);
}

void Rehash(VoxelIndex* v, std::size_t slots) {
  v->table.assign(slots, VoxelIndex::Slot{kNoVoxelKey, 0});
  for (std::size_t o = 0; o < v->keys.size(); ++o) Place(v, v->keys[o], static_cast<int32_t>(o));
}

}  // namespace

void ClearVoxelIndex(VoxelIndex* v) {
  if (v->table.empty()) v->table.assign(kInitialSlots, VoxelIndex::Slot{kNoVoxelKey, 0});
  for (int32_t s : v->slots) v->table[static_cast<std::size_t>(s)].key = kNoVoxelKey;
  v->keys.clear();
  v->slots.clear();
}

int32_t FindOrAddVoxel(VoxelIndex* v, int64_t key) {
  if (v->table.empty()) ClearVoxelIndex(v);
  const std::size_t mask = v->table.size() - 1;
  for (std::size_t i = MixKey(key) & mask;; i = (i + 1) & mask) {
    const VoxelIndex::Slot slot = v->table[i];
    if (slot.key == key) return slot.ordinal;
    if (slot.key != kNoVoxelKey) continue;
    const int32_t ordinal = static_cast<int32_t>(v->keys.size());
    v->keys.push_back(key);
    v->slots.push_back(static_cast<int32_t>(i));
    v->table[i] = {key, ordinal};
    if (v->keys.size() * 2 > v->table.size()) Rehash(v, v->table.size() * 2);
    return ordinal;
  }
}

}  // namespace bn::kernels
