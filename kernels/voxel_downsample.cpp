#include "kernels/voxel_downsample.h"

#include <cmath>
#include <utility>

namespace bn::kernels {

namespace {

constexpr int64_t kBias = int64_t{1} << 20;
constexpr int64_t kMask = (int64_t{1} << 21) - 1;
constexpr int64_t kEmpty = -1;

int64_t Pack(int64_t x, int64_t y, int64_t h) {
  return ((x + kBias) & kMask) | (((y + kBias) & kMask) << 21) | (((h + kBias) & kMask) << 42);
}

uint64_t Mix(int64_t k) {
  uint64_t x = static_cast<uint64_t>(k);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

void Init(VoxelScratch* s, std::size_t cap) {
  s->keys.assign(cap, kEmpty);
  s->sum_x.assign(cap, 0);
  s->sum_y.assign(cap, 0);
  s->sum_h.assign(cap, 0);
  s->count.assign(cap, 0);
  s->used.clear();
}

int32_t Slot(VoxelScratch* s, int64_t key) {
  const std::size_t mask = s->keys.size() - 1;
  for (std::size_t i = Mix(key) & mask;; i = (i + 1) & mask) {
    if (s->keys[i] == key) return static_cast<int32_t>(i);
    if (s->keys[i] == kEmpty) {
      s->keys[i] = key;
      s->used.push_back(static_cast<int32_t>(i));
      return static_cast<int32_t>(i);
    }
  }
}

// Doubles the table keeping the first-insertion order.
void Grow(VoxelScratch* s) {
  VoxelScratch old;
  std::swap(old, *s);
  std::swap(old.point_keys, s->point_keys);  // the caller is iterating over them
  Init(s, old.keys.size() * 2);
  for (int32_t i : old.used) {
    const int32_t j = Slot(s, old.keys[i]);
    s->sum_x[j] = old.sum_x[i];
    s->sum_y[j] = old.sum_y[i];
    s->sum_h[j] = old.sum_h[i];
    s->count[j] = old.count[i];
  }
}

}  // namespace

KernelStatus VoxelDownsample(Span<const Point3f> points, float voxel_m, VoxelScratch* s, Span<Point3f> out, std::size_t* n_out) {
  *n_out = 0;
  if (!(voxel_m > 0)) return KernelStatus::kInvalidArgument;
  // The table (a power of two, kept across calls) grows while more than half full, so it stays as small
  // as the number of voxels allows (cache-resident for a frame's ~10^4 voxels).
  if (s->keys.empty()) {
    Init(s, 1 << 14);
  } else {
    for (int32_t i : s->used) {
      s->keys[i] = kEmpty;
      s->sum_x[i] = s->sum_y[i] = s->sum_h[i] = 0;
      s->count[i] = 0;
    }
    s->used.clear();
  }
  // Neighbouring pixels often share a voxel: the current voxel's sums stay in registers while the key repeats
  // (the same additions in the same order as summing in the table, without a store-to-load chain per point).
  int64_t last_key = kEmpty;
  int32_t slot = -1;
  double sx = 0, sy = 0, sh = 0;
  int32_t count = 0;
  // Pass 1: voxel keys (floor in float32, converted through int32: every key the pack can hold fits).
  const std::size_t np = points.size();
  if (s->point_keys.size() < np) s->point_keys.resize(np);
  int64_t* keys = s->point_keys.data();
  const Point3f* pts = points.data();
  for (std::size_t i = 0; i < np; ++i) {
    keys[i] = Pack(static_cast<int32_t>(std::floor(pts[i].x / voxel_m)), static_cast<int32_t>(std::floor(pts[i].y / voxel_m)),
                   static_cast<int32_t>(std::floor(pts[i].h / voxel_m)));
  }
  // Pass 2: sums per voxel.
  for (std::size_t i = 0; i < np; ++i) {
    const Point3f& p = pts[i];
    const int64_t key = keys[i];
    if (key != last_key) {
      if (slot >= 0) {
        s->sum_x[slot] = sx;
        s->sum_y[slot] = sy;
        s->sum_h[slot] = sh;
        s->count[slot] = count;
      }
      if (s->used.size() * 2 >= s->keys.size()) Grow(s);
      slot = Slot(s, key);
      last_key = key;
      sx = s->sum_x[slot];
      sy = s->sum_y[slot];
      sh = s->sum_h[slot];
      count = s->count[slot];
    }
    sx += p.x;
    sy += p.y;
    sh += p.h;
    count += 1;
  }
  if (slot >= 0) {
    s->sum_x[slot] = sx;
    s->sum_y[slot] = sy;
    s->sum_h[slot] = sh;
    s->count[slot] = count;
  }
  if (out.size() < s->used.size()) return KernelStatus::kBufferTooSmall;
  std::size_t n = 0;
  for (int32_t i : s->used) {
    const double c = s->count[i];
    out[n++] = Point3f{static_cast<float>(s->sum_x[i] / c), static_cast<float>(s->sum_y[i] / c), static_cast<float>(s->sum_h[i] / c)};
  }
  *n_out = n;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
