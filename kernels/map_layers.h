#pragma once
// Per-episode fine map layers (0.05 m cells) and the per-step updates that turn one frame's points into
// them: obstacles, navigable free space (the seed's ray interpolation), explored cells and the trajectory.
// seed-code-facts §3 (SCR mapper.py@46b9ea8f:68-136). Runs in the map stage. Pure, thread-compatible
// (each episode owns its layers; scratch is per thread).
//
// How this reproduces the seed's point clouds on a fixed grid:
//  * The seed keeps 3-D clouds voxelised at 0.05 m with Open3D's tensor voxel_down_sample, whose voxels are
//    aligned to multiples of the voxel size in the mapper frame and whose points are voxel means. Our fine
//    layers are 2-D columns of the same 0.05 m voxels, so the fine GridGeometry origin must be a multiple
//    of 0.05 m (e.g. -k * 0.05); a column stands for all of its voxels and the cell centre stands for the
//    voxel means (an offset of at most half a cell, 0.025 m, per axis).
//  * Obstacles: the seed's obstacle cloud is the accumulated scene restricted to -0.7 < h < 0.8. We keep
//    the *lowest* obstacle height per column (the value its 3-D clearance test needs, see value_maps.h).
//    Bands are applied to each frame's 0.05 m voxel means (VoxelDownsample), not to the scene voxels
//    re-averaged across frames.
//  * Navigable: the seed's navigable cloud is the union over frames of the 0.2 m voxel means of the ray
//    samples, re-voxelised at 0.05 m. We do the per-frame 0.2 m voxel means exactly (origin-aligned 3-D
//    voxels) and mark the fine column of each mean, keeping the running mean of their heights.
//  * Explored: there is no explored mask in the seed; ours (cells holding any scene point) exists only for
//    the paper's frontier definition (frontier.h).
#include <cstdint>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"
#include "kernels/voxel_index.h"

namespace bn::kernels {

// Height thresholds in the mapper frame (metres relative to the initial camera height). Defaults are the
// final SCR mapper (floor_height = -0.8, ceiling_height = 0.8).
struct HeightBands {
  float scene_min_h = -1.0f;         // scene memory keeps h > floor - 0.2                     (mapper :92)
  float ceiling_h = 0.8f;            // "useful" scene: h < ceiling                            (mapper :93)
  float obstacle_min_h = -0.7f;      // obstacles: useful points with h > floor + 0.1          (mapper :130)
  float nav_seed_max_h = -0.4f;      // ray seeds: frame points with h < floor + 0.4          (mapper :105)
  float nav_band_min_h = -1.0f;      // ray samples kept when band_min < h < band_max          (mapper :112)
  float nav_band_max_h = -0.5f;      //   band_max = floor + 0.3
  float default_standing_h = -0.8f;  // standing height when a frame has no seed (floor)        (mapper :107)

  // The final SCR mapper (default).
  static HeightBands Scrutinized() { return HeightBands{}; }
  friend bool operator==(const HeightBands& a, const HeightBands& b) {
    return a.scene_min_h == b.scene_min_h && a.ceiling_h == b.ceiling_h && a.obstacle_min_h == b.obstacle_min_h &&
           a.nav_seed_max_h == b.nav_seed_max_h && a.nav_band_min_h == b.nav_band_min_h &&
           a.nav_band_max_h == b.nav_band_max_h && a.default_standing_h == b.default_standing_h;
  }
  // Original InstructNav mapper (INAV mapper.py:78-82): seeds h < floor, band -1.0 < h < -0.6.
  static HeightBands InstructNavOriginal() {
    HeightBands b;
    b.nav_seed_max_h = -0.8f;
    b.nav_band_max_h = -0.6f;
    return b;
  }
};

// Views of one episode's fine layers (caller-owned, all with geometry.width x geometry.height cells).
struct FineLayers {
  GridGeometry geometry;
  GridView<float> obstacle_min_h;  // +inf: no obstacle point in the column; else the lowest obstacle height
  GridView<float> nav_h;           // NaN: not navigable; else mean height of the navigable points merged here
  GridView<uint16_t> nav_count;    // navigable points merged into the column (saturates at 65535)
  GridView<uint8_t> explored;      // 1 where any scene point (scene_min_h < h < ceiling_h) fell, else 0
};

// kInvalidArgument when a layer's shape differs from the geometry or the resolution is not positive.
KernelStatus ValidateFineLayers(const FineLayers& layers);

// Sets every layer to "nothing observed".
void ResetFineLayers(const FineLayers& layers);

struct SceneUpdateStats {
  std::size_t obstacle_points = 0;  // points inside the obstacle band that landed in the grid
  std::size_t explored_points = 0;  // points inside the scene band that landed in the grid
  std::size_t outside_grid = 0;     // scene-band points outside the grid (the grid is too small)
};

// Adds one frame's points to the obstacle and explored layers. Pass the frame's 0.05 m voxel means
// (VoxelDownsample), as the seed merges its voxelised current cloud into the scene.
void AccumulateScenePoints(Span<const Point3f> points, const HeightBands& bands, const FineLayers& layers,
                           SceneUpdateStats* stats);

struct NavRayParams {
  int32_t samples_per_ray = 25;  // np.linspace(standing, seed, 25): endpoints included   (mapper :111)
  float frame_voxel_m = 0.2f;    // per-frame voxel_down_sample(grid_resolution)          (mapper :116)
};

// Scratch for AccumulateNavigableRays: a dense box of voxel ordinals over the frame's sample box, or the
// shared voxel hash when the box is huge; per-voxel sums by ordinal. Grows on first use, then is reused
// without allocation.
struct NavRayScratch {
  struct Sum {
    double x, y, h;
    int32_t count;
    int32_t exact;  // 1: samples add one by one (order-free); 0: per run of consecutive samples, as the seed
  };
  std::vector<int32_t> dense_ordinal;  // box cell -> voxel ordinal, -1 (all -1 between calls)
  std::vector<int32_t> dense_cells;    // the cells set this call
  VoxelIndex index;
  std::vector<Sum> sums;  // by voxel ordinal (first-touch order)
  struct Partial {
    double x, y, h;
    int64_t count;
  };
  std::vector<Partial> partials;  // [4 * ordinal + lane]: exact voxels' sums, four lanes
};

struct NavRayStats {
  std::size_t seeds = 0;         // frame points below nav_seed_max_h
  std::size_t samples_kept = 0;  // ray samples inside the band
  std::size_t voxels = 0;        // 0.2 m voxel means produced this frame
  std::size_t outside_grid = 0;  // voxel means outside the fine grid
  float standing_h = 0;          // the standing height used
};

// The seed's free-space estimate (mapper :105-117) for one frame. frame_points: the frame's 0.05 m voxel
// means (VoxelDownsample; the seed's current_pcd is voxelised before the seeds are selected). Seeds = points with
// h < nav_seed_max_h; standing point = (agent x, agent y, mean seed height); for every seed, samples_per_ray
// points evenly spaced from the standing point to the seed (both included); keep samples with
// nav_band_min_h < h < nav_band_max_h; average them per frame_voxel_m 3-D voxel (floor(p / v), aligned to
// the mapper origin); each voxel mean marks its fine column navigable (nav_h running mean, nav_count + 1).
// agent_x_m, agent_y_m: the camera position in the mapper frame. Navigable cells are never cleared.
void AccumulateNavigableRays(Span<const Point3f> frame_points, double agent_x_m, double agent_y_m,
                             const HeightBands& bands, const NavRayParams& params, NavRayScratch* scratch,
                             const FineLayers& layers, NavRayStats* stats);

// The trajectory layer: marks the fine cell under the camera with the camera height (mapper :73 appends the
// camera position on every step, rotations included). traj_h: NaN = never visited. Returns false when the
// camera is outside the grid.
bool MarkTrajectory(const MapCameraPose& camera, const GridGeometry& geometry, GridView<float> traj_h);

// The navigable points of the value maps: linear indices (iy * width + ix) of the navigable fine cells in
// row-major order. This order is our deterministic stand-in for Open3D's point order and decides argmax ties.
// Errors: kBufferTooSmall when cells_out is shorter than the number of navigable cells.
KernelStatus CollectNavigableCells(ConstGridView<float> nav_h, Span<int32_t> cells_out, std::size_t* count);

// Bounds of the navigable cells, optionally together with the obstacle cells (the seed's frontier grid
// spans obstacle U navigable, its costmap navigable only).
CellBounds NavigableBounds(ConstGridView<float> nav_h, ConstGridView<float> obstacle_min_h, bool include_obstacles);

}  // namespace bn::kernels
