#pragma once
// The voxel hash every per-frame voxel mean in the map stage uses (0.05 m frame voxels, 0.2 m navigable
// voxels): integer voxel coordinates packed into one key, and an open-addressing index from keys to dense
// ordinals 0, 1, 2, ... in first-insertion order. Callers keep their per-voxel sums in arrays indexed by the
// ordinal, so the order of the means (the order of each voxel's first point) comes for free and growing the
// table never moves the sums. Pure, thread-compatible (one index per thread).
#include <cmath>
#include <cstdint>
#include <vector>

namespace bn::kernels {

// Each coordinate is taken modulo 2^21 (exact for |k| < 2^20, i.e. +-52 km at 0.05 m); never negative.
inline int64_t PackVoxelKey(int64_t ix, int64_t iy, int64_t ih) {
  constexpr int64_t kBias = int64_t{1} << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  return ((ix + kBias) & kMask) | (((iy + kBias) & kMask) << 21) | (((ih + kBias) & kMask) << 42);
}

// No voxel: keys are never negative.
constexpr int64_t kNoVoxelKey = -1;

// Key: int64_t (PackVoxelKey) or int32_t (a caller's compact key for a bounded region).
template <class Key>
struct VoxelIndexOf {
  struct Slot {
    Key key;          // kNoVoxelKey = empty
    int32_t ordinal;  // of the key, when used
  };
  std::vector<Slot> table;     // size a power of two (one cache line access per probe)
  std::vector<Key> keys;       // by ordinal: the voxel keys in first-insertion order
  std::vector<int32_t> slots;  // by ordinal: the table slot holding it (for clearing)
};
using VoxelIndex = VoxelIndexOf<int64_t>;

// Forgets every voxel (O(voxels held)); the table keeps its capacity.
template <class Key>
void ClearVoxelIndex(VoxelIndexOf<Key>* index);

// The ordinal of `key` (>= 0), inserting it as index->keys.size() when new. Grows the table while it is more
// than half full.
template <class Key>
int32_t FindOrAddVoxel(VoxelIndexOf<Key>* index, Key key);

extern template void ClearVoxelIndex(VoxelIndexOf<int64_t>*);
extern template void ClearVoxelIndex(VoxelIndexOf<int32_t>*);
extern template int32_t FindOrAddVoxel(VoxelIndexOf<int64_t>*, int64_t);
extern template int32_t FindOrAddVoxel(VoxelIndexOf<int32_t>*, int32_t);

// Which voxel indices of an axis take exact order-free sums: every coordinate of such a voxel is at least 2^-5
// (so a multiple of 2^-28 as a float) and at most twice the smallest, which keeps every double partial sum of
// up to 2^28 float coordinates exact (kernels/depth_voxels.h has the argument). Floats, so the tests vectorise
// with the keys. Shared by DepthVoxelMeans and AccumulateNavigableRays.
struct ExactRange {
  float pos_min = 1;   // k >= pos_min
  float neg_max = -2;  // k <= neg_max
  bool Exact(float k) const { return (k >= pos_min) | (k <= neg_max); }
};

inline ExactRange ExactRangeOf(float voxel_m) {
  const double v = voxel_m, lo = std::ldexp(1.0, -5), slack = 1e-6;
  // k v >= 2^-5 with a margin for the rounding of p / v, and the voxel's largest coordinate below 2^(e+2)
  // for the exponent e of its smallest; from |k| = 3 on the ratio of the two is at most 1.5.
  auto ok = [&](double min, double max) { return min >= lo && max < std::ldexp(1.0, std::ilogb(min) + 2); };
  auto ok_pos = [&](int64_t k) { return ok(k * v * (1 - slack), (k + 1) * v * (1 + slack)); };
  auto ok_neg = [&](int64_t k) { return ok((-k - 1) * v * (1 - slack), -k * v * (1 + slack)); };  // k <= -2
  ExactRange r;
  int64_t k = 1;
  while (!ok_pos(k) || !ok_pos(k + 1)) ++k;
  r.pos_min = static_cast<float>(k);
  k = -2;
  while (!ok_neg(k) || !ok_neg(k - 1)) --k;
  r.neg_max = static_cast<float>(k);
  return r;
}

}  // namespace bn::kernels
