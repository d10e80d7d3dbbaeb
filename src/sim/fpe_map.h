#pragma once
// The FPE policy's per-episode map and its per-step update (the map stage): one frame's depth + GT semantic
// image -> the fine 0.05 m layers of kernels/map_layers.h (obstacle, navigable, explored, trajectory), the
// seen-object memory and the goal-object ("target") layer. seed-code-facts §2-§4; kernels-readme.md
// "How the FPE stage reproduces the seed".
//
// The map lives in the seed's mapper frame: x = X - X0, y = Z - Z0, h = Y - Y0 for a Habitat world point
// (X, Y, Z) and the initial camera position (X0, Y0, Z0). The fine grid is sized once per episode from the
// scene's mesh bounds (plus a margin), with its origin on the 0.05 m voxel lattice of that frame. Buffers
// are reused across the episodes of a slot (assign keeps the capacity), so steady state does not allocate.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/depth_voxels.h"
#include "kernels/grid.h"
#include "kernels/map_layers.h"
#include "kernels/seen_objects.h"
#include "src/core/vec.h"
#include "src/sim/fpe_profile.h"

namespace bn {

struct FpeMapParams {
  double resolution_m = 0.05;      // fine cells and the per-frame voxel (the seed's pcd_resolution)
  double grid_resolution_m = 0.2;  // the seed's grid_resolution: per-frame navigable voxels, frontier/plan grids
  double margin_m = 0.5;           // added around the scene bounds
  double max_extent_m = 50.0;      // a larger scene gets a window of this size centred on the start
  int pixel_stride = 1;            // back-projection stride (1 = every pixel, the seed)
  kernels::HeightBands bands = kernels::HeightBands::Scrutinized();
  kernels::DepthValidRange depth_valid;
  kernels::SeenObjectRule object_rule;
  // The seed's --track_target_only: only goal-class instances enter the memory. FPE reads nothing else (the
  // goal check and the semantic map use goal instances only), so its behaviour is the same either way.
  bool track_target_only = false;
  // MapFrame also lists the fine cells under every accepted instance (FpeMapScratch::accepted_cells), for a
  // policy that remembers them (InstructNav-GT's entity memory); FPE's own map does not change.
  bool collect_object_cells = false;
  // GT classes the perception ignores (GT_Percevior's list).
  std::vector<std::string> ignored_categories = {"unknown", "wall", "ceiling", "floor", "stairs", "beam", "book"};
};

template <class S>
class KeyTable;
// map.*
const KeyTable<FpeMapParams>& FpeMapParamsKeys();

// One episode's map. Plain data; the policy owns one per slot.
struct FpeEpisodeMap {
  kernels::GridGeometry fine;
  Vec3f origin_world;  // the initial camera position (X0, Y0, Z0)
  std::vector<float> obstacle_min_h, nav_h, traj_h;
  std::vector<uint16_t> nav_count;
  std::vector<uint8_t> explored;
  std::vector<uint8_t> target;               // under points of accepted goal-class instances: bit 1 true
                                             // instances, bit 2 a detector's false positives
  std::vector<kernels::SeenObject> objects;  // by instance id
  std::vector<uint8_t> object_flags;         // kernels::SeenObjectFlags by instance id
  std::vector<uint8_t> goal_object;          // 1 for instances of a goal class (by id)
  int64_t frames = 0;                        // frames mapped
  int64_t frames_without_depth = 0;
  int64_t points_outside_grid = 0;  // scene-band points that fell outside the grid (should stay 0)

  kernels::FineLayers Layers();
  // The same views for read-only kernels (FineLayers has mutable views; nothing writes through these).
  kernels::FineLayers Layers() const { return const_cast<FpeEpisodeMap*>(this)->Layers(); }
  kernels::ConstGridView<float> ObstacleView() const { return {obstacle_min_h.data(), fine.width, fine.height}; }
  kernels::ConstGridView<float> NavView() const { return {nav_h.data(), fine.width, fine.height}; }
  kernels::ConstGridView<float> TrajectoryView() const { return {traj_h.data(), fine.width, fine.height}; }
  kernels::ConstGridView<uint8_t> TargetView() const { return {target.data(), fine.width, fine.height}; }
  // A goal-class instance has been accepted in some frame (the seed's observed_goals is non-empty).
  bool GoalSeen() const;
  // Mapper-frame point of a Habitat world point.
  kernels::Point3f ToMap(const Vec3f& world) const {
    return {world.x - origin_world.x, world.z - origin_world.z, world.y - origin_world.y};
  }
  // Bytes held by this episode's buffers (sizes, not capacities).
  size_t Bytes() const;
};

// What the map needs to know about the scene and the episode.
struct FpeMapEpisodeInfo {
  Aabb scene_bounds;                                         // world frame
  Vec3f initial_camera_world;                                // start base position + camera height
  const std::vector<int32_t>* object_category = nullptr;     // instance id -> category index, -1 none
  const std::vector<std::string>* category_names = nullptr;  // category index -> name
  std::vector<std::string> goal_categories;                  // names that count as the goal
  int32_t true_instances = -1;                               // ids >= this are a detector's false positives (-1: none)
};

// The fine grid of an episode: the scene's xz bounds in the mapper frame grown by margin_m, origin snapped
// down onto the resolution lattice, each side capped at max_extent_m around the start.
kernels::GridGeometry FpeFineGeometry(const FpeMapParams& params, const Aabb& scene_bounds,
                                      const Vec3f& initial_camera_world);

// Resets `map` for a new episode (keeps the buffers' capacity).
void ResetEpisodeMap(const FpeMapParams& params, const FpeMapEpisodeInfo& info, FpeEpisodeMap* map);

// Per-thread scratch of the map stage (grows on first use).
struct FpeMapScratch {
  kernels::DepthVoxelScratch depth_voxels;
  std::vector<kernels::Point3f> voxels;
  kernels::NavRayScratch nav;
  kernels::SeenObjectScratch seen;
  std::vector<int32_t> accepted;
  // With params.collect_object_cells: the last MapFrame call's (instance id << 32 | fine cell index) keys under
  // the points of the instances it accepted (AccumulateSeenObjects' accepted_cells; repeats possible).
  std::vector<uint64_t> accepted_cells;
  // What the last MapFrame call left in voxels (the frame's 0.05 m voxel means), for a policy that reads the
  // same frame again; 0 when it had no valid depth.
  size_t frame_voxels = 0;
};

struct FpeFrame {
  const float* depth_m = nullptr;         // [H][W]
  const int32_t* instance_ids = nullptr;  // [H][W] what the policy sees (BatchSimulator::perceived_ids)
  kernels::PinholeIntrinsics intrinsics;
  kernels::MapCameraPose camera;  // mapper frame
};

// The frame as the kernels back-project it (params' depth range and pixel stride).
kernels::DepthFrame DepthFrameOf(const FpeMapParams& params, const FpeFrame& frame);

// The seed's mapper.update for one frame: trajectory first (every step), then - when the frame has valid
// depth - the 0.05 m voxel means (one pass over the depth image, no point cloud), obstacle/explored layers,
// navigable rays and seen objects.
void MapFrame(const FpeMapParams& params, const FpeFrame& frame, FpeEpisodeMap* map, FpeMapScratch* scratch,
              FpeProfile* profile);

}  // namespace bn
