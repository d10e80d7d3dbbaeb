#include "src/sim/instructnav_memory.h"

#include <algorithm>
#include <cstring>
#include <iterator>

#include "kernels/depth_projection.h"
#include "src/sim/kernel_check.h"

namespace bn {

namespace k = bn::kernels;

size_t InstructNavMemory::Bytes() const {
  size_t b =
      entities.size() * sizeof(int32_t) + frames_accepted.size() * sizeof(int32_t) + cells.size() * sizeof(uint64_t);
  for (const auto& c : view_clouds) b += c.size() * sizeof(k::Point3f);
  for (const auto& v : view_rgb) b += v.size();
  return b;
}

void ResetInstructNavMemory(const FpeEpisodeMap& map, InstructNavMemory* m) {
  m->entities.clear();
  m->frames_accepted.assign(map.objects.size(), 0);
  m->cells.clear();
  ClearScanViews(m);
}

void ClearScanViews(InstructNavMemory* m) {
  for (auto& c : m->view_clouds) c.clear();
  m->view_captured.fill(0);
}

void ObserveFrame(const FpeMapParams& p, const FpeFrame& f, const FpeEpisodeMap& map, const uint8_t* rgb, int view,
                  InstructNavMemoryScratch* s, InstructNavMemory* m, const FpeMapScratch* mapped) {
  const size_t n_obj = map.objects.size();
  if (m->frames_accepted.size() != n_obj) m->frames_accepted.assign(n_obj, 0);
  s->accepted_now.assign(n_obj, 0);
  bool any_accepted = false;
  for (size_t id = 0; id < n_obj; ++id) {
    const int32_t now = map.objects[id].frames_accepted;
    if (now == m->frames_accepted[id]) continue;
    if (m->frames_accepted[id] == 0) m->entities.push_back(static_cast<int32_t>(id));
    m->frames_accepted[id] = now;
    s->accepted_now[id] = 1;
    any_accepted = true;
  }
  const bool capture = view >= 0 && view < kPanoramaViews;
  if (!any_accepted && !capture) return;

  const int32_t w = f.intrinsics.width_px, h = f.intrinsics.height_px;
  const k::DepthFrame depth = DepthFrameOf(p, f);
  if (any_accepted && f.instance_ids) {
    if (mapped && p.collect_object_cells) {
      // MapFrame keyed the cells of the instances it accepted in its seen-object pass over these points.
      s->keys.assign(mapped->accepted_cells.begin(), mapped->accepted_cells.end());
    } else {
      // The same cell rule as AccumulateSeenObjects' target painting, on the same points.
      s->keys.clear();
      if (s->cell_stamp.size() < map.fine.cell_count()) s->cell_stamp.assign(map.fine.cell_count(), 0);
      const uint64_t call = ++s->calls << 32;
      k::ForEachBackprojectedPoint(depth, &s->row, [&](int32_t pixel, float x, float y, float) {
        const int32_t id = f.instance_ids[pixel];
        if (id < 0 || static_cast<size_t>(id) >= n_obj || !s->accepted_now[static_cast<size_t>(id)]) return;
        k::Cell c;
        if (!k::PointToCell(map.fine, x, y, 0.0, &c)) return;
        const size_t cell = static_cast<size_t>(c.y) * static_cast<size_t>(map.fine.width) + static_cast<size_t>(c.x);
        const uint64_t stamp = call | static_cast<uint64_t>(id + 1);
        if (s->cell_stamp[cell] == stamp) return;  // another point of this instance in this cell, this frame
        s->cell_stamp[cell] = stamp;
        s->keys.push_back(static_cast<uint64_t>(id) << 32 | cell);
      });
    }
    std::sort(s->keys.begin(), s->keys.end());
    s->keys.erase(std::unique(s->keys.begin(), s->keys.end()), s->keys.end());
    s->merged.clear();
    s->merged.reserve(m->cells.size() + s->keys.size());
    std::set_union(m->cells.begin(), m->cells.end(), s->keys.begin(), s->keys.end(), std::back_inserter(s->merged));
    m->cells.swap(s->merged);
  }

  if (capture) {
    const size_t v = static_cast<size_t>(view);
    if (mapped) {
      // MapFrame's voxel means of this very frame.
      m->view_clouds[v].assign(mapped->voxels.begin(),
                               mapped->voxels.begin() + static_cast<std::ptrdiff_t>(mapped->frame_voxels));
    } else {
      s->voxels.resize(static_cast<size_t>(depth.SampledColumns()) * static_cast<size_t>(depth.SampledRows()));
      size_t nv = 0, n = 0;
      // MapFrame ran on the same frame with the same arguments, so this cannot fail.
      BN_KERNEL_CHECK(
          k::DepthVoxelMeans(depth, static_cast<float>(p.resolution_m), &s->depth_voxels, s->voxels, &nv, &n));
      m->view_clouds[v].assign(s->voxels.begin(), s->voxels.begin() + static_cast<std::ptrdiff_t>(nv));
    }
    if (rgb) {
      m->view_rgb[v].resize(static_cast<size_t>(w) * h * 3);
      std::memcpy(m->view_rgb[v].data(), rgb, m->view_rgb[v].size());
    }
    m->view_captured[v] = 1;
  }
}

std::vector<std::string> ObservedObjectNames(const InstructNavMemory& m, const std::vector<int32_t>& object_category,
                                             const std::vector<std::string>& category_names) {
  std::vector<std::string> out;
  out.reserve(m.entities.size());
  for (int32_t id : m.entities) {
    const size_t i = static_cast<size_t>(id);
    if (i >= object_category.size() || object_category[i] < 0) continue;
    out.push_back(category_names[static_cast<size_t>(object_category[i])]);
  }
  return out;
}

size_t EntityClassSeeds(const InstructNavMemory& m, const FpeEpisodeMap& map,
                        const std::vector<int32_t>& object_category, const std::vector<std::string>& category_names,
                        const std::vector<std::string>& classes, std::vector<uint8_t>* seeds, int32_t true_instances) {
  seeds->assign(map.fine.cell_count(), 0);
  if (classes.empty() || m.cells.empty()) return 0;
  // Which instances match, decided once per instance id.
  std::vector<uint8_t> match(object_category.size(), 0);
  bool any = false;
  for (size_t id = 0; id < object_category.size(); ++id) {
    const int32_t c = object_category[id];
    if (c < 0 || static_cast<size_t>(c) >= category_names.size()) continue;
    if (std::find(classes.begin(), classes.end(), category_names[static_cast<size_t>(c)]) != classes.end()) {
      match[id] = 1;
      any = true;
    }
  }
  if (!any) return 0;
  size_t set = 0;
  for (uint64_t key : m.cells) {
    const size_t id = static_cast<size_t>(key >> 32);
    if (id >= match.size() || !match[id]) continue;
    uint8_t& cell = (*seeds)[static_cast<size_t>(key & 0xffffffffu)];
    set += cell == 0;
    cell |= (true_instances >= 0 && id >= static_cast<size_t>(true_instances)) ? 2 : 1;
  }
  return set;
}

}  // namespace bn
