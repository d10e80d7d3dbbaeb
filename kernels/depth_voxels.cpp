#include "kernels/depth_voxels.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

namespace {

constexpr float kFixedScale = 268435456.0f;  // 2^28
constexpr double kFixedUnit = 1.0 / 268435456.0;

// Which voxel indices of an axis take fixed-point sums: every coordinate of such a voxel is at least 2^-5
// (so a multiple of 2^-28 as a float) and at most twice the smallest, which keeps every double partial sum
// of up to 2^28 points exact (module comment in the header). Floats, so the tests vectorise with the keys.
struct ExactRange {
  float pos_min = 1;   // k >= pos_min
  float neg_max = -2;  // k <= neg_max
  bool Exact(float k) const { return (k >= pos_min) | (k <= neg_max); }
};

ExactRange ExactRangeOf(float voxel_m) {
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

// floor(p / v) as VoxelDownsample computes it (float division), clamped so that an absurd coordinate cannot
// overflow the conversion to int32.
inline float VoxelFloor(float p, float voxel_m) {
  float q = std::floor(p / voxel_m);
  q = q < -2147483648.0f ? -2147483648.0f : q;
  q = q > 2147483520.0f ? 2147483520.0f : q;
  return q;
}

// The row scans work on chunks of 16 columns (whole AVX-512 registers of int64 or two of them). Their loops
// are kept rolled so that GCC vectorises them instead of unrolling them into scalar code first.
constexpr int32_t kChunk = 16;
// Pads each row's keys: equal to no key and to kNoVoxelKey, so every run ends at the row end.
constexpr int64_t kRowEnd = kNoVoxelKey - 1;

// Length of the run of `key` at the start of keys[0, 16): the first position holding another key, or 16.
inline int32_t RunLength(const int64_t* keys, int64_t key) {
  int64_t len = kChunk;
#pragma GCC unroll 1
  for (int64_t i = 0; i < kChunk; ++i) {
    const int64_t at = keys[i] != key ? i : kChunk;
    len = at < len ? at : len;
  }
  return static_cast<int32_t>(len);
}

// Sum of the first n (<= 16) of v[0, 16).
inline int64_t ChunkSum(const int64_t* v, int32_t n) {
  int64_t sum = 0;
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) sum += i < n ? v[i] : 0;
  return sum;
}

inline void FillChunk(int32_t* out, int32_t value) {
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) out[i] = value;
}

// Voxel keys (kNoVoxelKey for invalid depth) and fixed-point coordinates (coordinate * fixed_scale for exact
// voxels, else 0; scaling by 2^28 is exact in float) of one back-projected row, in one vectorised loop.
void VoxelKeys(const float* __restrict xs, const float* __restrict ys, const float* __restrict hs,
               const uint8_t* __restrict valid, int32_t cols, float voxel_m, const ExactRange& exact_range,
               float fixed_scale, int64_t* __restrict keys, int64_t* __restrict fx, int64_t* __restrict fy,
               int64_t* __restrict fh) {
  const ExactRange er = exact_range;
  for (int32_t j = 0; j < cols; ++j) {
    const float px = xs[j], py = ys[j], ph = hs[j];
    const float kx = VoxelFloor(px, voxel_m), ky = VoxelFloor(py, voxel_m), kh = VoxelFloor(ph, voxel_m);
    // Invalid pixels sit at 0, never an exact voxel index.
    const float scale = er.Exact(kx) & er.Exact(ky) & er.Exact(kh) ? fixed_scale : 0.0f;
    // -1 (= kNoVoxelKey) or 0, or-ed into the key: integer arithmetic GCC vectorises where a select would not.
    keys[j] = PackVoxelKey(static_cast<int32_t>(kx), static_cast<int32_t>(ky), static_cast<int32_t>(kh)) |
              -static_cast<int64_t>(1 - valid[j]);
    fx[j] = static_cast<int64_t>(px * scale);
    fy[j] = static_cast<int64_t>(py * scale);
    fh[j] = static_cast<int64_t>(ph * scale);
  }
}

}  // namespace

KernelStatus DepthVoxelMeans(const DepthFrame& frame, float voxel_m, DepthVoxelScratch* s, Span<Point3f> out,
                             std::size_t* num_voxels, std::size_t* num_points) {
  *num_voxels = 0;
  if (num_points) *num_points = 0;
  if (CheckDepthFrame(frame) != KernelStatus::kOk || !(voxel_m > 0)) return KernelStatus::kInvalidArgument;
  const PinholeIntrinsics& k = frame.intrinsics;
  const MapCameraPose& pose = frame.pose;
  const int32_t cols = frame.SampledColumns();
  const int64_t sampled = static_cast<int64_t>(cols) * frame.SampledRows();
  const PixelBackprojector b = MakePixelBackprojector(k, pose, frame.params.valid);

  // Fixed-point sums need every coordinate the view can produce within a range where (a) the int64 sums of
  // all sampled points cannot overflow and (b) voxel keys are unique (|index| < 2^19, far inside the
  // pack's 2^20). A bound on |coordinate|: the camera position plus the longest ray to the depth limit.
  const double reach = std::max(std::fabs(static_cast<double>(b.hi)), std::fabs(static_cast<double>(b.lo))) *
                       (1.0 + (std::max(k.width_px, k.height_px) + 1.0) / k.focal_px);
  const double extent = std::max({std::fabs(pose.x_m), std::fabs(pose.y_m), std::fabs(pose.h_m)}) + reach + 1.0;
  const bool fixed_frame = sampled <= (int64_t{1} << 26) && extent / voxel_m < static_cast<double>(1 << 19) &&
                           static_cast<double>(sampled) * extent * kFixedScale < std::ldexp(1.0, 62);
  const float fixed_scale = fixed_frame ? kFixedScale : 0.0f;
  const ExactRange exact_range = ExactRangeOf(voxel_m);

  // Row buffers, padded by one 16-column chunk: the run scans and sums below read and write whole chunks.
  ResizeBackprojectedRow(frame, &s->row);
  const std::size_t padded = static_cast<std::size_t>(cols) + kChunk;
  for (auto* v : {&s->key, &s->fixed_x, &s->fixed_y, &s->fixed_h}) v->resize(padded);
  std::fill(s->key.begin() + cols, s->key.end(), kRowEnd);
  for (auto* v : {&s->fixed_x, &s->fixed_y, &s->fixed_h}) std::fill(v->begin() + cols, v->end(), 0);
  s->ordinal_of_column.resize(padded);
  s->prev_ordinal_of_column.assign(padded, -1);  // no previous row: every hint misses
  ClearVoxelIndex(&s->index);

  const float* xs = s->row.x.data();
  const float* ys = s->row.y.data();
  const float* hs = s->row.h.data();
  int64_t* keys = s->key.data();
  int64_t* fx = s->fixed_x.data();
  int64_t* fy = s->fixed_y.data();
  int64_t* fh = s->fixed_h.data();
  std::size_t valid_points = 0;
  for (int32_t r = 0; r < k.height_px; r += frame.params.pixel_stride) {
    BackprojectRow(frame, b, r, &s->row);
    VoxelKeys(xs, ys, hs, s->row.valid.data(), cols, voxel_m, exact_range, fixed_scale, keys, fx, fy, fh);
    // One table update per run of equal keys. The voxel of the same column in the previous row is tried
    // before the hash: vertical neighbours mostly share a voxel.
    const int32_t* prev_ordinal = s->prev_ordinal_of_column.data();
    int32_t* ordinal_of = s->ordinal_of_column.data();
    for (int32_t j0 = 0; j0 < cols;) {
      const int64_t key = keys[j0];
      int32_t j1 = j0;
      for (;;) {
        const int32_t len = RunLength(keys + j1, key);
        j1 += len;
        if (len < kChunk) break;
      }
      int32_t o = -1;
      if (key != kNoVoxelKey) {
        valid_points += static_cast<std::size_t>(j1 - j0);
        o = prev_ordinal[j0];
        if (o < 0 || s->index.keys[static_cast<std::size_t>(o)] != key) {
          const std::size_t known = s->index.keys.size();
          o = FindOrAddVoxel(&s->index, key);
          if (s->index.keys.size() != known) {
            const std::size_t oi = static_cast<std::size_t>(o);
            if (oi >= s->sums.size()) {
              s->sums.resize(oi + 1);
              s->double_sums.resize(oi + 1);
            }
            // Exact voxels have non-zero fixed-point coordinates (|p| >= 2^-5); the others carry zeros.
            const int32_t exact = fx[j0] != 0 ? 1 : 0;
            s->sums[oi] = DepthVoxelScratch::Sums{0, 0, 0, 0, exact};
            if (!exact) s->double_sums[oi] = {0.0, 0.0, 0.0};
          }
        }
        DepthVoxelScratch::Sums& sum = s->sums[static_cast<std::size_t>(o)];
        sum.count += j1 - j0;
        if (sum.exact) {
          for (int32_t c = j0; c < j1; c += kChunk) {
            const int32_t n = std::min(kChunk, j1 - c);
            sum.x += ChunkSum(fx + c, n);
            sum.y += ChunkSum(fy + c, n);
            sum.h += ChunkSum(fh + c, n);
          }
        } else {
          // In point order, as the reference adds them.
          std::array<double, 3>& d = s->double_sums[static_cast<std::size_t>(o)];
          for (int32_t j = j0; j < j1; ++j) {
            d[0] += xs[j];
            d[1] += ys[j];
            d[2] += hs[j];
          }
        }
      }
      for (int32_t c = j0; c < j1; c += kChunk) FillChunk(ordinal_of + c, o);
      j0 = j1;
    }
    std::swap(s->ordinal_of_column, s->prev_ordinal_of_column);
  }

  const std::size_t nv = s->index.keys.size();
  if (out.size() < nv) return KernelStatus::kBufferTooSmall;
  for (std::size_t o = 0; o < nv; ++o) {
    const DepthVoxelScratch::Sums& sum = s->sums[o];
    const double c = sum.count;
    if (sum.exact) {
      out[o] = Point3f{static_cast<float>(static_cast<double>(sum.x) * kFixedUnit / c),
                       static_cast<float>(static_cast<double>(sum.y) * kFixedUnit / c),
                       static_cast<float>(static_cast<double>(sum.h) * kFixedUnit / c)};
    } else {
      const std::array<double, 3>& d = s->double_sums[o];
      out[o] = Point3f{static_cast<float>(d[0] / c), static_cast<float>(d[1] / c), static_cast<float>(d[2] / c)};
    }
  }
  *num_voxels = nv;
  if (num_points) *num_points = valid_points;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
