#pragma once
// A depth image's 0.05 m voxel means (the seed's current_pcd) in one streaming pass over the image, without
// materialising its point cloud: the same means, in the same order, bit for bit, as BackprojectDepth followed
// by VoxelDownsample. Runs in the map stage once per episode per step. Pure, thread-compatible.
//
// Why the bits agree although the sums are formed differently: VoxelDownsample adds each voxel's float
// coordinates into a double in point order. Where a voxel's coordinates on an axis are all at least 2^-5 m
// from zero (voxel index not 0 or -1 at 0.05 m) and within a few kilometres, every one is a multiple of 2^-28
// and those double partial sums are exact, so the sum is the exact sum in any order; this kernel forms it as
// an int64 sum of coordinate * 2^28 per run of equal keys along a row (prefix-sum differences, no per-point
// dependency chain). Voxels touching the zero planes of the mapper frame (the slab at the initial camera
// height, and the two vertical planes through the initial position), and every voxel of a frame whose view
// reaches beyond the exact range, are summed in double in point order as before.
#include <array>
#include <cstdint>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"
#include "kernels/voxel_index.h"

namespace bn::kernels {

struct DepthVoxelScratch {
  struct Sums {
    int64_t x, y, h;  // fixed point (2^-28 m); unused when !exact (double_sums holds the sums)
    int32_t count;
    int32_t exact;    // 1: fixed-point sums
  };
  VoxelIndex index;
  std::vector<Sums> sums;                          // by voxel ordinal
  std::vector<std::array<double, 3>> double_sums;  // by voxel ordinal, for the voxels without fixed point
  // One image row (sampled columns), reused row after row; the int64 rows and the ordinals are padded by 16.
  BackprojectedRow row;
  std::vector<int64_t> key;                        // kNoVoxelKey for invalid depth
  std::vector<int64_t> fixed_x, fixed_y, fixed_h;  // coordinate * 2^28 for exact voxels, else 0
  std::vector<int32_t> ordinal_of_column, prev_ordinal_of_column;  // voxel of each column (-1: none)
};

// voxels_out receives one mean per occupied voxel of the frame's valid pixels in order of each voxel's first
// pixel (row-major over the sampled pixels); num_points [opt] the number of valid pixels. Errors:
// kInvalidArgument when the frame fails CheckDepthFrame or voxel_m <= 0; kBufferTooSmall when voxels_out is
// shorter than the number of voxels (the number of sampled pixels always suffices).
KernelStatus DepthVoxelMeans(const DepthFrame& frame, float voxel_m, DepthVoxelScratch* scratch, Span<Point3f> voxels_out,
                             std::size_t* num_voxels, std::size_t* num_points);

}  // namespace bn::kernels
