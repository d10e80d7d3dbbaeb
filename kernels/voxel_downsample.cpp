#include "kernels/voxel_downsample.h"

#include <cmath>

namespace bn::kernels {

KernelStatus VoxelDownsample(Span<const Point3f> points, float voxel_m, VoxelScratch* s, Span<Point3f> out, std::size_t* n_out) {
  *n_out = 0;
  if (!(voxel_m > 0)) return KernelStatus::kInvalidArgument;
  // The table (a power of two, kept across calls) grows while more than half full, so it stays as small
  // as the number of voxels allows (cache-resident for a frame's ~10^4 voxels).
  VoxelTable* t = &s->table;
  ResetVoxelTable(t, std::size_t{1} << 14);
  // Neighbouring pixels often share a voxel: the current voxel's sums stay in registers while the key repeats
  // (the same additions in the same order as summing in the table, without a store-to-load chain per point).
  int64_t last_key = kEmptyVoxelKey;
  int32_t slot = -1;
  double sx = 0, sy = 0, sh = 0;
  int32_t count = 0;
  // Pass 1: voxel keys (floor in float32, converted through int32: every key the pack can hold fits).
  const std::size_t np = points.size();
  if (s->point_keys.size() < np) s->point_keys.resize(np);
  int64_t* keys = s->point_keys.data();
  const Point3f* pts = points.data();
  for (std::size_t i = 0; i < np; ++i) {
    keys[i] = PackVoxelKey(static_cast<int32_t>(std::floor(pts[i].x / voxel_m)),
                           static_cast<int32_t>(std::floor(pts[i].y / voxel_m)),
                           static_cast<int32_t>(std::floor(pts[i].h / voxel_m)));
  }
  // Pass 2: sums per voxel.
  for (std::size_t i = 0; i < np; ++i) {
    const Point3f& p = pts[i];
    const int64_t key = keys[i];
    if (key != last_key) {
      if (slot >= 0) {
        t->sum_x[slot] = sx;
        t->sum_y[slot] = sy;
        t->sum_h[slot] = sh;
        t->count[slot] = count;
      }
      GrowVoxelTableIfHalfFull(t);
      slot = VoxelSlot(t, key);
      last_key = key;
      sx = t->sum_x[slot];
      sy = t->sum_y[slot];
      sh = t->sum_h[slot];
      count = t->count[slot];
    }
    sx += p.x;
    sy += p.y;
    sh += p.h;
    count += 1;
  }
  if (slot >= 0) {
    t->sum_x[slot] = sx;
    t->sum_y[slot] = sy;
    t->sum_h[slot] = sh;
    t->count[slot] = count;
  }
  if (out.size() < t->used.size()) return KernelStatus::kBufferTooSmall;
  std::size_t n = 0;
  for (int32_t i : t->used) {
    const double c = t->count[i];
    out[n++] = Point3f{static_cast<float>(t->sum_x[i] / c), static_cast<float>(t->sum_y[i] / c), static_cast<float>(t->sum_h[i] / c)};
  }
  *n_out = n;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
