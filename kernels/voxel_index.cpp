#include "kernels/voxel_index.h"

namespace bn::kernels {

namespace {

constexpr std::size_t kInitialSlots = std::size_t{1} << 13;

uint64_t MixKey(int64_t key) {
  uint64_t x = static_cast<uint64_t>(key);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

template <class Key>
constexpr Key kEmpty = static_cast<Key>(kNoVoxelKey);

// Places ordinal `ordinal` of `key` into a free slot (the key is known to be absent).
template <class Key>
void Place(VoxelIndexOf<Key>* v, Key key, int32_t ordinal) {
  const std::size_t mask = v->table.size() - 1;
  std::size_t i = MixKey(key) & mask;
  while (v->table[i].key != kEmpty<Key>) i = (i + 1) & mask;
  v->table[i] = {key, ordinal};
  v->slots[static_cast<std::size_t>(ordinal)] = static_cast<int32_t>(i);
}

template <class Key>
void Rehash(VoxelIndexOf<Key>* v, std::size_t slots) {
  v->table.assign(slots, {kEmpty<Key>, 0});
  for (std::size_t o = 0; o < v->keys.size(); ++o) Place(v, v->keys[o], static_cast<int32_t>(o));
}

}  // namespace

template <class Key>
void ClearVoxelIndex(VoxelIndexOf<Key>* v) {
  if (v->table.empty()) v->table.assign(kInitialSlots, {kEmpty<Key>, 0});
  for (int32_t s : v->slots) v->table[static_cast<std::size_t>(s)].key = kEmpty<Key>;
  v->keys.clear();
  v->slots.clear();
}

template <class Key>
int32_t FindOrAddVoxel(VoxelIndexOf<Key>* v, Key key) {
  if (v->table.empty()) ClearVoxelIndex(v);
  const std::size_t mask = v->table.size() - 1;
  for (std::size_t i = MixKey(key) & mask;; i = (i + 1) & mask) {
    const typename VoxelIndexOf<Key>::Slot slot = v->table[i];
    if (slot.key == key) return slot.ordinal;
    if (slot.key != kEmpty<Key>) continue;
    const int32_t ordinal = static_cast<int32_t>(v->keys.size());
    v->keys.push_back(key);
    v->slots.push_back(static_cast<int32_t>(i));
    v->table[i] = {key, ordinal};
    if (v->keys.size() * 4 > v->table.size() * 3) Rehash(v, v->table.size() * 2);
    return ordinal;
  }
}

template void ClearVoxelIndex(VoxelIndexOf<int64_t>*);
template void ClearVoxelIndex(VoxelIndexOf<int32_t>*);
template int32_t FindOrAddVoxel(VoxelIndexOf<int64_t>*, int64_t);
template int32_t FindOrAddVoxel(VoxelIndexOf<int32_t>*, int32_t);

}  // namespace bn::kernels
