#include "src/sim/fpe_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/sim/kernel_check.h"

namespace bn {

namespace k = bn::kernels;

k::FineLayers FpeEpisodeMap::Layers() {
  return k::FineLayers{fine, k::GridView<float>(obstacle_min_h.data(), fine.width, fine.height),
                       k::GridView<float>(nav_h.data(), fine.width, fine.height),
                       k::GridView<uint16_t>(nav_count.data(), fine.width, fine.height),
                       k::GridView<uint8_t>(explored.data(), fine.width, fine.height)};
}

bool FpeEpisodeMap::GoalSeen() const {
  for (size_t id = 0; id < objects.size(); ++id) {
    if (goal_object[id] && (object_flags[id] & k::kObjectEligible) && objects[id].seen()) return true;
  }
  return false;
}

size_t FpeEpisodeMap::Bytes() const {
  return obstacle_min_h.size() * sizeof(float) + nav_h.size() * sizeof(float) + traj_h.size() * sizeof(float) +
         nav_count.size() * sizeof(uint16_t) + explored.size() + target.size() +
         objects.size() * sizeof(k::SeenObject) + object_flags.size() + goal_object.size() + sizeof(FpeEpisodeMap);
}

k::GridGeometry FpeFineGeometry(const FpeMapParams& p, const Aabb& bounds, const Vec3f& cam) {
  double lo_x = -p.max_extent_m / 2, hi_x = p.max_extent_m / 2, lo_y = lo_x, hi_y = hi_x;
  if (!bounds.Empty()) {
    lo_x = static_cast<double>(bounds.min.x) - cam.x - p.margin_m;
    hi_x = static_cast<double>(bounds.max.x) - cam.x + p.margin_m;
    lo_y = static_cast<double>(bounds.min.z) - cam.z - p.margin_m;
    hi_y = static_cast<double>(bounds.max.z) - cam.z + p.margin_m;
  }
  // A window of max_extent_m inside [lo, hi], as centred on the start (0) as the bounds allow.
  auto cap = [&](double* lo, double* hi) {
    if (*hi - *lo <= p.max_extent_m) return;
    const double start = std::clamp(-p.max_extent_m / 2, *lo, *hi - p.max_extent_m);
    *lo = start;
    *hi = start + p.max_extent_m;
  };
  cap(&lo_x, &hi_x);
  cap(&lo_y, &hi_y);
  // Origin on the voxel lattice of the mapper frame (Open3D voxels are floor(p / v)).
  const double res = p.resolution_m;
  const int64_t ix0 = static_cast<int64_t>(std::floor(lo_x / res)), ix1 = static_cast<int64_t>(std::ceil(hi_x / res));
  const int64_t iy0 = static_cast<int64_t>(std::floor(lo_y / res)), iy1 = static_cast<int64_t>(std::ceil(hi_y / res));
  k::GridGeometry g;
  g.resolution_m = res;
  g.origin_x_m = static_cast<double>(ix0) * res;
  g.origin_y_m = static_cast<double>(iy0) * res;
  g.width = static_cast<int32_t>(std::max<int64_t>(1, ix1 - ix0));
  g.height = static_cast<int32_t>(std::max<int64_t>(1, iy1 - iy0));
  return g;
}

void ResetEpisodeMap(const FpeMapParams& p, const FpeMapEpisodeInfo& info, FpeEpisodeMap* m) {
  m->fine = FpeFineGeometry(p, info.scene_bounds, info.initial_camera_world);
  m->origin_world = info.initial_camera_world;
  const size_t cells = m->fine.cell_count();
  m->obstacle_min_h.resize(cells);
  m->nav_h.resize(cells);
  m->nav_count.resize(cells);
  m->explored.resize(cells);
  k::ResetFineLayers(m->Layers());
  m->traj_h.assign(cells, std::numeric_limits<float>::quiet_NaN());
  m->target.assign(cells, 0);

  const size_t n = info.object_category ? info.object_category->size() : 0;
  m->objects.assign(n, k::SeenObject{});
  m->object_flags.assign(n, 0);
  m->goal_object.assign(n, 0);
  for (size_t id = 0; id < n; ++id) {
    const int32_t c = (*info.object_category)[id];
    if (c < 0 || !info.category_names || static_cast<size_t>(c) >= info.category_names->size()) continue;
    const std::string& name = (*info.category_names)[static_cast<size_t>(c)];
    const bool ignored =
        std::find(p.ignored_categories.begin(), p.ignored_categories.end(), name) != p.ignored_categories.end();
    const bool goal =
        std::find(info.goal_categories.begin(), info.goal_categories.end(), name) != info.goal_categories.end();
    const bool false_detection = info.true_instances >= 0 && id >= static_cast<size_t>(info.true_instances);
    if (!ignored && (goal || !p.track_target_only)) {
      m->object_flags[id] = k::kObjectEligible | (goal ? k::kObjectPaintTarget : 0) |
                            (false_detection ? k::kObjectFalseDetection : 0) |
                            (p.collect_object_cells ? k::kObjectCollectCells : 0);
    }
    m->goal_object[id] = goal ? 1 : 0;
  }
  m->frames = 0;
  m->frames_without_depth = 0;
  m->points_outside_grid = 0;
}

k::DepthFrame DepthFrameOf(const FpeMapParams& p, const FpeFrame& f) {
  k::BackprojectParams bp;
  bp.valid = p.depth_valid;
  bp.pixel_stride = p.pixel_stride;
  return k::DepthFrame{k::ConstGridView<float>(f.depth_m, f.intrinsics.width_px, f.intrinsics.height_px), f.intrinsics,
                       f.camera, bp};
}

void MapFrame(const FpeMapParams& p, const FpeFrame& f, FpeEpisodeMap* m, FpeMapScratch* s, FpeProfile* profile) {
  const int32_t w = f.intrinsics.width_px, h = f.intrinsics.height_px;
  k::FineLayers layers = m->Layers();
  {
    // mapper :73 appends the camera position on every step, before the early return for empty depth.
    FpeTimer t(profile, FpeKernel::kTrajectory);
    k::MarkTrajectory(f.camera, m->fine, k::GridView<float>(m->traj_h.data(), m->fine.width, m->fine.height));
  }
  ++m->frames;
  s->accepted_cells.clear();

  const k::DepthFrame depth = DepthFrameOf(p, f);
  const size_t sampled = static_cast<size_t>(depth.SampledColumns()) * static_cast<size_t>(depth.SampledRows());
  if (s->voxels.size() < sampled) s->voxels.resize(sampled);
  size_t n = 0, nv = 0;
  s->frame_voxels = 0;
  {
    FpeTimer t(profile, FpeKernel::kVoxelMeans);
    // Shapes were validated when the policy was built, the pose is the simulator's: the call cannot fail.
    BN_KERNEL_CHECK(
        k::DepthVoxelMeans(depth, static_cast<float>(p.resolution_m), &s->depth_voxels, s->voxels, &nv, &n));
  }
  if (n == 0) {
    ++m->frames_without_depth;
    return;
  }
  const k::Span<const k::Point3f> voxels(s->voxels.data(), nv);
  s->frame_voxels = nv;
  {
    FpeTimer t(profile, FpeKernel::kSceneLayers);
    k::SceneUpdateStats stats;
    k::AccumulateScenePoints(voxels, p.bands, layers, &stats);
    m->points_outside_grid += static_cast<int64_t>(stats.outside_grid);
  }
  {
    FpeTimer t(profile, FpeKernel::kNavigableRays);
    k::NavRayParams rp;
    rp.frame_voxel_m = static_cast<float>(p.grid_resolution_m);
    k::NavRayStats stats;
    k::AccumulateNavigableRays(voxels, f.camera.x_m, f.camera.y_m, p.bands, rp, &s->nav, layers, &stats);
  }
  if (!m->objects.empty() && f.instance_ids) {
    FpeTimer t(profile, FpeKernel::kSeenObjects);
    if (s->accepted.size() < m->objects.size()) s->accepted.resize(m->objects.size());
    size_t accepted = 0;
    BN_KERNEL_CHECK(k::AccumulateSeenObjects(
        k::ConstGridView<int32_t>(f.instance_ids, w, h), depth, m->object_flags, p.object_rule, m->fine,
        k::GridView<uint8_t>(m->target.data(), m->fine.width, m->fine.height), m->objects, &s->seen, s->accepted,
        &accepted, p.collect_object_cells ? &s->accepted_cells : nullptr));
  }
}

}  // namespace bn
