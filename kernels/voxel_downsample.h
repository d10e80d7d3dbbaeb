#pragma once
// Voxel down-sampling with Open3D tensor semantics (t.geometry.PointCloud.voxel_down_sample, Open3D 0.18,
// reduction "mean"): voxel = floor(p / v) per axis in float32, aligned to the frame origin; output = the mean
// of each voxel's points. The seed voxelises every frame at 0.05 m before anything else (SCR mapper.py:75-78),
// so the navigable-ray seeds and the scene/obstacle points are these means, not raw pixels. The map stage
// computes them straight from the depth image (depth_voxels.h); this is the kernel for a materialised cloud
// and the reference the one-pass kernel is tested against. Pure.
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"
#include "kernels/voxel_index.h"

namespace bn::kernels {

struct VoxelScratch {
  VoxelIndex index;
  std::vector<double> sum_x, sum_y, sum_h;  // by voxel ordinal
  std::vector<int32_t> count;
  std::vector<int64_t> point_keys;  // per input point: the keys are computed in a separate, vectorisable pass
};

// points_out receives one mean per occupied voxel, in order of each voxel's first point (Open3D's order is
// its hash map's; ours is deterministic). Sums are double, in point order. Errors: kInvalidArgument for
// voxel_m <= 0; kBufferTooSmall when points_out is shorter than the number of voxels (points.size() always
// suffices).
KernelStatus VoxelDownsample(Span<const Point3f> points, float voxel_m, VoxelScratch* scratch, Span<Point3f> points_out,
                             std::size_t* num_voxels);

}  // namespace bn::kernels
