#include "kernels/voxel_downsample.h"

#include <cmath>

namespace bn::kernels {

KernelStatus VoxelDownsample(Span<const Point3f> points, float voxel_m, VoxelScratch* s, Span<Point3f> out,
                             std::size_t* n_out) {
  *n_out = 0;
  if (!(voxel_m > 0)) return KernelStatus::kInvalidArgument;
  ClearVoxelIndex(&s->index);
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
  // Pass 2: sums per voxel. Neighbouring pixels often share a voxel: the current voxel's sums stay in
  // registers while the key repeats (the same additions in the same order as summing in the table).
  int64_t last_key = kNoVoxelKey;
  int32_t ordinal = -1;
  double sx = 0, sy = 0, sh = 0;
  int32_t count = 0;
  auto store = [&] {
    if (ordinal < 0) return;
    const std::size_t o = static_cast<std::size_t>(ordinal);
    s->sum_x[o] = sx;
    s->sum_y[o] = sy;
    s->sum_h[o] = sh;
    s->count[o] = count;
  };
  for (std::size_t i = 0; i < np; ++i) {
    const Point3f& p = pts[i];
    const int64_t key = keys[i];
    if (key != last_key) {
      store();
      const std::size_t known = s->index.keys.size();
      ordinal = FindOrAddVoxel(&s->index, key);
      const std::size_t o = static_cast<std::size_t>(ordinal);
      if (s->index.keys.size() != known) {  // a new voxel: its sums start at zero
        if (o >= s->sum_x.size()) {
          s->sum_x.resize(o + 1);
          s->sum_y.resize(o + 1);
          s->sum_h.resize(o + 1);
          s->count.resize(o + 1);
        }
        s->sum_x[o] = s->sum_y[o] = s->sum_h[o] = 0;
        s->count[o] = 0;
      }
      last_key = key;
      sx = s->sum_x[o];
      sy = s->sum_y[o];
      sh = s->sum_h[o];
      count = s->count[o];
    }
    sx += p.x;
    sy += p.y;
    sh += p.h;
    count += 1;
  }
  store();
  const std::size_t nv = s->index.keys.size();
  if (out.size() < nv) return KernelStatus::kBufferTooSmall;
  for (std::size_t o = 0; o < nv; ++o) {
    const double c = s->count[o];
    out[o] = Point3f{static_cast<float>(s->sum_x[o] / c), static_cast<float>(s->sum_y[o] / c),
                     static_cast<float>(s->sum_h[o] / c)};
  }
  *n_out = nv;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
