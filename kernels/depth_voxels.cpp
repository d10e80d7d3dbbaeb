#include "kernels/depth_voxels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/voxel_downsample.h"

namespace bn::kernels {

namespace {

constexpr float kFixedScale = 268435456.0f;  // 2^28
constexpr double kFixedUnit = 1.0 / 268435456.0;

// A frame's voxel keys as 31-bit integers: per axis the voxel index minus the camera's, biased to be
// non-negative, in as many bits as the view's reach on that axis needs.
struct CompactKeys {
  float origin[3];  // camera voxel index - bias, per axis (x, y, h)
  int32_t shift_x = 0, shift_y = 0;
  bool fits = false;
};

// bias: offsets from the camera voxel lie in [-bias, bias] on each axis.
CompactKeys CompactKeysOf(const float camera_index[3], const int64_t bias[3]) {
  CompactKeys c;
  int32_t bits[3];
  for (int a = 0; a < 3; ++a) {
    bits[a] = 1;
    while ((int64_t{1} << bits[a]) < 2 * bias[a] + 1) ++bits[a];
    c.origin[a] = camera_index[a] - static_cast<float>(bias[a]);
  }
  c.shift_y = bits[2];
  c.shift_x = bits[1] + bits[2];
  c.fits = bits[0] + bits[1] + bits[2] <= 31;
  return c;
}

// floor(p / v) as VoxelDownsample computes it (float division).
inline float VoxelFloor(float p, float voxel_m) { return std::floor(p / voxel_m); }

// The row scans work on chunks of 16 columns (one AVX-512 register). Their loops are kept rolled
// so that GCC vectorises them instead of unrolling them into scalar code first.
constexpr int32_t kChunk = 16;

// Sum of the first n (<= 16) of v[0, 16) (residuals below 2^24: no overflow).
inline int32_t ChunkSum(const int32_t* v, int32_t n) {
  int32_t sum = 0;
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) sum += i < n ? v[i] : 0;
  return sum;
}

// q[0] = 0, q[j + 1] = v[0] + ... + v[j] modulo 2^32, for j < cols rounded up to a chunk (v is padded with
// zeros). A run's sum is then one difference, exact as an int32 for runs of up to kMaxPrefixRun columns (each
// residual is below 2^24 in magnitude). The scan works a chunk at a time in a vector register (log-step
// shifts, then the previous chunk's total), so the row costs a few vector operations per 16 columns instead
// of a masked reduction per run.
constexpr int32_t kMaxPrefixRun = 128;
typedef uint32_t ChunkVector __attribute__((vector_size(4 * kChunk)));

void PrefixSums(const int32_t* __restrict v, int32_t cols, uint32_t* __restrict q) {
  const ChunkVector zero = {};
  ChunkVector carry = zero;
  q[0] = 0;
  for (int32_t c = 0; c < cols; c += kChunk) {
    ChunkVector x;
    std::memcpy(&x, v + c, sizeof(x));
    x += __builtin_shufflevector(zero, x, 0, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30);
    x += __builtin_shufflevector(zero, x, 0, 0, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29);
    x += __builtin_shufflevector(zero, x, 0, 0, 0, 0, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27);
    x += __builtin_shufflevector(zero, x, 0, 0, 0, 0, 0, 0, 0, 0, 16, 17, 18, 19, 20, 21, 22, 23);
    // The chunk's total is taken before the carry is added, so the carry chain is one addition per chunk.
    const ChunkVector total =
        __builtin_shufflevector(x, x, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15);
    x += carry;
    std::memcpy(q + c + 1, &x, sizeof(x));
    carry += total;
  }
}

// The sum of v[j0, j1) from its prefix sums (short runs) or by chunks (long ones).
inline int64_t RunSum(const int32_t* v, const uint32_t* q, int32_t j0, int32_t j1) {
  if (j1 - j0 <= kMaxPrefixRun) return static_cast<int32_t>(q[j1] - q[j0]);
  int64_t sum = 0;
  for (int32_t c = j0; c < j1; c += kChunk) sum += ChunkSum(v + c, std::min(kChunk, j1 - c));
  return sum;
}

inline void FillChunk(int32_t* out, int32_t value) {
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) out[i] = value;
}

// Compact voxel keys (-1 for invalid depth) and fixed-point residuals of one back-projected row, in one
// vectorised loop: for exact voxels (p - k v) * 2^28, else 0. fma(-k, v, p) is exact (the residual is a
// multiple of 2^-28 below 2^-4, so 24 bits hold it) and so is the scaling by a power of two.
// The restrict-qualified pointers spare GCC runtime aliasing checks it would give up on.
void VoxelKeys(const float* __restrict xs, const float* __restrict ys, const float* __restrict hs,
               const uint8_t* __restrict valid, int32_t cols, float voxel_m, const ExactRange& exact_range,
               const CompactKeys& compact, int32_t* __restrict keys, int32_t* __restrict rx, int32_t* __restrict ry,
               int32_t* __restrict rh) {
  const ExactRange er = exact_range;
  const float ox = compact.origin[0], oy = compact.origin[1], oh = compact.origin[2];
  const int32_t sx = compact.shift_x, sy = compact.shift_y;
  for (int32_t j = 0; j < cols; ++j) {
    const float px = xs[j], py = ys[j], ph = hs[j];
    const float kx = VoxelFloor(px, voxel_m), ky = VoxelFloor(py, voxel_m), kh = VoxelFloor(ph, voxel_m);
    // Invalid pixels sit at 0, never an exact voxel index.
    const float scale = (er.Exact(kx) & er.Exact(ky) & er.Exact(kh)) ? kFixedScale : 0.0f;
    const uint32_t key = (static_cast<uint32_t>(static_cast<int32_t>(kx - ox)) << sx) |
                         (static_cast<uint32_t>(static_cast<int32_t>(ky - oy)) << sy) |
                         static_cast<uint32_t>(static_cast<int32_t>(kh - oh));
    // Or-ing -1 into invalid pixels' keys: integer arithmetic GCC vectorises where a select would not.
    keys[j] = static_cast<int32_t>(key | (0u - static_cast<uint32_t>(1 - valid[j])));
    rx[j] = static_cast<int32_t>(std::fma(-kx, voxel_m, px) * scale);
    ry[j] = static_cast<int32_t>(std::fma(-ky, voxel_m, py) * scale);
    rh[j] = static_cast<int32_t>(std::fma(-kh, voxel_m, ph) * scale);
  }
}

// Set-bit positions of every byte value, for compacting 8 run-start flags at a time.
struct StartPositions {
  uint8_t at[256][8];
  constexpr StartPositions() : at() {
    for (int m = 0; m < 256; ++m) {
      int n = 0;
      for (int b = 0; b < 8; ++b) {
        if (m & (1 << b)) at[m][n++] = static_cast<uint8_t>(b);
      }
    }
  }
};
constexpr StartPositions kStartPositions;

// starts[0, n) = the columns where a run of equal keys begins, starts[n] = cols; returns n. keys[-1] and
// keys[cols] must hold a value no key equals; is_start has room for cols rounded up to 8, starts for that + 9.
// Branch-free: the flags of 8 columns become one byte (a multiply gathers the flag bytes' low bits) whose
// set-bit positions come from a table.
int32_t RunStarts(const int32_t* __restrict keys, int32_t cols, uint8_t* __restrict is_start,
                  int32_t* __restrict starts) {
  const int32_t padded = (cols + 7) & ~7;
  for (int32_t j = 0; j < padded; ++j) is_start[j] = j < cols && keys[j] != keys[j - 1];
  int32_t n = 0;
  for (int32_t j = 0; j < padded; j += 8) {
    uint64_t flags;
    std::memcpy(&flags, is_start + j, sizeof(flags));
    const uint32_t bits = static_cast<uint32_t>((flags * 0x0102040810204080ULL) >> 56);
    const uint8_t* at = kStartPositions.at[bits];
    for (int32_t t = 0; t < 8; ++t) starts[n + t] = j + at[t];
    n += __builtin_popcount(bits);
  }
  starts[n] = cols;
  return n;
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

  // How far a valid point can lie from the camera on each axis: |dx|, |dy| <= |x_cam| + d and
  // |dh| = |y_cam| (camera frame), for d up to the depth limit.
  const double d_max = std::max(std::fabs(static_cast<double>(b.hi)), std::fabs(static_cast<double>(b.lo)));
  const double lateral = (std::max(std::fabs(b.cx), std::fabs(k.width_px - 1 - b.cx)) + 1.0) / k.focal_px;
  const double vertical = (std::max(std::fabs(b.cy), std::fabs(k.height_px - 1 - b.cy)) + 1.0) / k.focal_px;
  const double reach[3] = {d_max * (1 + lateral), d_max * (1 + lateral), d_max * vertical};
  const double camera[3] = {b.tx, b.ty, b.th};
  float camera_index[3];
  int64_t bias[3];
  double extent = 0;
  for (int a = 0; a < 3; ++a) {
    camera_index[a] = VoxelFloor(static_cast<float>(camera[a]), voxel_m);
    bias[a] = static_cast<int64_t>(std::ceil(reach[a] / voxel_m)) + 3;  // + the rounding of p / v and the floors
    extent = std::max(extent, std::fabs(camera[a]) + reach[a] + voxel_m);
  }
  const CompactKeys compact = CompactKeysOf(camera_index, bias);
  // The fast path needs (a) the int64 fixed-point sums of all sampled points not to overflow, (b) voxel
  // indices far inside the reference's 21-bit key fields (|index| < 2^19: its keys never wrap, so both
  // partition the points alike), (c) the compact keys to fit, (d) a voxel in [2^-5, 2^-4) m (0.05 m: the
  // seed's), a multiple of 2^-28 whose residuals fit a float. Otherwise: the reference itself.
  const bool fast = sampled <= (int64_t{1} << 26) && extent / voxel_m < static_cast<double>(1 << 19) &&
                    static_cast<double>(sampled) * extent * kFixedScale < std::ldexp(1.0, 62) && compact.fits &&
                    voxel_m >= 0.03125f && voxel_m < 0.0625f;
  if (!fast) {
    s->cloud.resize(static_cast<std::size_t>(sampled));
    std::size_t n = 0;
    if (const KernelStatus st = BackprojectDepth(frame.depth_m, k, pose, frame.params, s->cloud, {}, &n);
        st != KernelStatus::kOk) {
      return st;
    }
    if (num_points) *num_points = n;
    return VoxelDownsample(Span<const Point3f>(s->cloud.data(), n), voxel_m, &s->reference, out, num_voxels);
  }
  const ExactRange exact_range = ExactRangeOf(voxel_m);

  // Row buffers. keys has one guard before and one after the row; the int64 rows and the ordinals are
  // padded by one 16-column chunk, since the sums and fills below work on whole chunks.
  ResizeBackprojectedRow(frame, &s->row);
  const std::size_t padded = static_cast<std::size_t>(cols) + kChunk;
  s->key.assign(static_cast<std::size_t>(cols) + 2, -2);  // -2: no key (>= 0) nor invalid depth (-1)
  s->prev_key.assign(static_cast<std::size_t>(cols) + 2, -2);
  for (auto* v : {&s->residual_x, &s->residual_y, &s->residual_h}) v->assign(padded, 0);
  for (auto* v : {&s->prefix_x, &s->prefix_y, &s->prefix_h}) v->resize(padded + 1);
  s->is_start.resize(static_cast<std::size_t>(cols) + 8);
  s->run_start.resize(static_cast<std::size_t>(cols) + 17);
  s->ordinal_of_column.assign(padded, -1);
  s->prev_ordinal_of_column.assign(padded, -1);  // no previous row: every hint misses
  ClearVoxelIndex(&s->index);

  const float* xs = s->row.x.data();
  const float* ys = s->row.y.data();
  const float* hs = s->row.h.data();
  int32_t* keys = s->key.data() + 1;
  int32_t* rx = s->residual_x.data();
  int32_t* ry = s->residual_y.data();
  int32_t* rh = s->residual_h.data();
  uint32_t* qx = s->prefix_x.data();
  uint32_t* qy = s->prefix_y.data();
  uint32_t* qh = s->prefix_h.data();
  const int64_t fixed_voxel = static_cast<int64_t>(static_cast<double>(voxel_m) * kFixedScale);  // exact
  const int32_t* starts = s->run_start.data();
  const std::vector<int32_t>& known_keys = s->index.keys;
  std::size_t valid_points = 0;
  for (int32_t r = 0; r < k.height_px; r += frame.params.pixel_stride) {
    BackprojectRow(frame, b, r, &s->row);
    VoxelKeys(xs, ys, hs, s->row.valid.data(), cols, voxel_m, exact_range, compact, keys, rx, ry, rh);
    const int32_t runs = RunStarts(keys, cols, s->is_start.data(), s->run_start.data());
    PrefixSums(rx, cols, qx);
    PrefixSums(ry, cols, qy);
    PrefixSums(rh, cols, qh);
    // One table update per run of equal keys. The voxels of the previous row above the run (its first,
    // last and middle column) are tried before the hash: vertical neighbours mostly share a voxel.
    const int32_t* prev_key = s->prev_key.data() + 1;
    const int32_t* prev = s->prev_ordinal_of_column.data();
    int32_t* ordinal_of = s->ordinal_of_column.data();
    for (int32_t ri = 0; ri < runs; ++ri) {
      const int32_t j0 = starts[ri], j1 = starts[ri + 1];
      const int32_t key = keys[j0];
      if (key < 0) continue;  // invalid depth; the stale ordinals above it are only hints
      valid_points += static_cast<std::size_t>(j1 - j0);
      const int32_t last = j1 - 1, mid = (j0 + j1) >> 1;
      int32_t o = prev_key[mid] == key ? prev[mid] : -1;
      o = prev_key[last] == key ? prev[last] : o;
      o = prev_key[j0] == key ? prev[j0] : o;
      if (o < 0) {
        const std::size_t before = known_keys.size();
        o = FindOrAddVoxel(&s->index, key);
        if (known_keys.size() != before) {
          const std::size_t oi = static_cast<std::size_t>(o);
          if (oi >= s->sums.size()) {
            s->sums.resize(oi + 1);
            s->voxels.resize(oi + 1);
          }
          const float kx = VoxelFloor(xs[j0], voxel_m), ky = VoxelFloor(ys[j0], voxel_m),
                      kh = VoxelFloor(hs[j0], voxel_m);
          const bool exact = exact_range.Exact(kx) && exact_range.Exact(ky) && exact_range.Exact(kh);
          s->sums[oi] = DepthVoxelScratch::Sums{0, 0, 0, 0, exact ? 1 : 0};
          s->voxels[oi] = DepthVoxelScratch::Voxel{
              static_cast<int32_t>(kx), static_cast<int32_t>(ky), static_cast<int32_t>(kh), {0.0, 0.0, 0.0}};
        }
      }
      DepthVoxelScratch::Sums& sum = s->sums[static_cast<std::size_t>(o)];
      sum.count += j1 - j0;
      // Non-exact voxels have zero residuals and add their coordinates in point order, as the reference does.
      sum.x += RunSum(rx, qx, j0, j1);
      sum.y += RunSum(ry, qy, j0, j1);
      sum.h += RunSum(rh, qh, j0, j1);
      if (!sum.exact) {
        std::array<double, 3>& d = s->voxels[static_cast<std::size_t>(o)].double_sum;
        for (int32_t j = j0; j < j1; ++j) {
          d[0] += xs[j];
          d[1] += ys[j];
          d[2] += hs[j];
        }
      }
      for (int32_t c = j0; c < j1; c += kChunk) FillChunk(ordinal_of + c, o);
    }
    std::swap(s->key, s->prev_key);
    keys = s->key.data() + 1;
    std::swap(s->ordinal_of_column, s->prev_ordinal_of_column);
  }

  const std::size_t nv = known_keys.size();
  if (out.size() < nv) return KernelStatus::kBufferTooSmall;
  for (std::size_t o = 0; o < nv; ++o) {
    const DepthVoxelScratch::Sums& sum = s->sums[o];
    const DepthVoxelScratch::Voxel& voxel = s->voxels[o];
    const double c = sum.count;
    if (sum.exact) {
      // The exact coordinate sums in units of 2^-28: residuals + count * k * v.
      auto mean = [&](int64_t residuals, int32_t k) {
        return static_cast<float>(static_cast<double>(residuals + sum.count * (k * fixed_voxel)) * kFixedUnit / c);
      };
      out[o] = Point3f{mean(sum.x, voxel.kx), mean(sum.y, voxel.ky), mean(sum.h, voxel.kh)};
    } else {
      const std::array<double, 3>& d = voxel.double_sum;
      out[o] = Point3f{static_cast<float>(d[0] / c), static_cast<float>(d[1] / c), static_cast<float>(d[2] / c)};
    }
  }
  *num_voxels = nv;
  if (num_points) *num_points = valid_points;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
