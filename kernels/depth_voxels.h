#pragma once
// A depth image's 0.05 m voxel means (the seed's current_pcd) in one streaming pass over the image, without
// materialising its point cloud: the same means, in the same order, bit for bit, as BackprojectDepth followed
// by VoxelDownsample. Runs in the map stage once per episode per step. Pure, thread-compatible.
//
// Why the bits agree although the sums are formed differently: VoxelDownsample adds each voxel's float
// coordinates into a double in point order. Where a voxel's coordinates on an axis are all at least 2^-5 m
// from zero (voxel index not 0 or -1 at 0.05 m) and within a few kilometres, every one is a multiple of 2^-28
// and every double partial sum is exact, so the sum is the exact sum, in any order. This kernel forms it in
// integers: per pixel the residual (p - k v) * 2^28 (exact in float for v in [2^-5, 2^-4)), summed per run of
// equal keys along a row, plus count * k * v * 2^28 at the end. Voxels touching the zero planes of the mapper
// frame (the slab at the initial camera height, the two vertical planes through the initial position) add
// their coordinates in double in point order, as the reference does. Frames the fast path does not cover
// (kilometres from the origin, other voxel sizes) run the reference itself.
//
// Per row: back-projection (BackprojectRow), compact 31-bit voxel keys relative to the camera's voxel and the
// residuals (one vectorised loop), the runs of equal keys (branch-free), the residuals' running sums along the
// row, then one voxel update per run (its sums as differences of running sums), with the voxel above the run
// (previous row) tried before the hash.
#include <array>
#include <cstdint>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"
#include "kernels/voxel_downsample.h"
#include "kernels/voxel_index.h"

namespace bn::kernels {

struct DepthVoxelScratch {
  struct Sums {
    int64_t x, y, h;  // sums of the fixed-point residuals (2^-28 m); 0 for non-exact voxels
    int32_t count;
    int32_t exact;  // 1: fixed-point sums; 0: Voxel::double_sum, in point order
  };
  struct Voxel {
    int32_t kx, ky, kh;  // voxel index
    std::array<double, 3> double_sum;
  };
  VoxelIndexOf<int32_t> index;  // the frame's compact voxel keys
  std::vector<Sums> sums;       // by voxel ordinal (touched by every run)
  std::vector<Voxel> voxels;    // by voxel ordinal
  // One image row (sampled columns), reused row after row.
  BackprojectedRow row;
  std::vector<int32_t> key, prev_key;                       // compact keys, -1 for invalid depth, one guard each side
  std::vector<int32_t> residual_x, residual_y, residual_h;  // (p - k v) * 2^28 for exact voxels, else 0
  std::vector<uint32_t> prefix_x, prefix_y, prefix_h;       // their running sums mod 2^32, 0 first
  std::vector<uint8_t> is_start;                            // a run of equal keys starts at the column
  std::vector<int32_t> run_start;                           // the columns where runs start, + the row end
  std::vector<int32_t> ordinal_of_column, prev_ordinal_of_column;  // voxel of each column (-1: none)
  // Frames outside the fast path's range (kilometres from the origin, huge images): the reference kernels.
  std::vector<Point3f> cloud;
  VoxelScratch reference;
};

// voxels_out receives one mean per occupied voxel of the frame's valid pixels in order of each voxel's first
// pixel (row-major over the sampled pixels); num_points [opt] the number of valid pixels. Errors:
// kInvalidArgument when the frame fails CheckDepthFrame or voxel_m <= 0; kBufferTooSmall when voxels_out is
// shorter than the number of voxels (the number of sampled pixels always suffices).
KernelStatus DepthVoxelMeans(const DepthFrame& frame, float voxel_m, DepthVoxelScratch* scratch,
                             Span<Point3f> voxels_out, std::size_t* num_voxels, std::size_t* num_points);

}  // namespace bn::kernels
