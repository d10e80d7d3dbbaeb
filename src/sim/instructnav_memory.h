#pragma once
// What InstructNav-GT remembers beyond FPE's episode map (seed-code-facts §4, §5.4):
//  * the object entities in the order they were first seen: the DCoN prompt's 'observed object' list is
//    [entity['class'] for entity in object_entities] (one entry per entity, duplicates kept). With GT
//    instance ids an entity is an instance (kernels/seen_objects.h explains what is not reproduced);
//  * the fine cells under every entity's points, per instance, so a plan can build the semantic map of any
//    class the LLM names (the Landmark, or 'door' & co for Enter/Exit). FPE's map keeps cells only for the
//    goal classes (its target layer); these keys are the same cells for every eligible instance;
//  * the 12 views of the last scan: each view's point cloud (the frame's 0.05 m voxel means, all heights:
//    the code's temporary_pcd[i] = mapper.current_pcd) and, for the odd views the panorama tiles, its RGB.
// View i is the frame the agent sees at scan step i (rotation_count == i before that step's right turn), so
// view i looks 30 deg x i to the right of the planning heading.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/depth_voxels.h"
#include "kernels/grid.h"
#include "src/sim/fpe_map.h"
#include "src/sim/instructnav_panorama.h"

namespace bn {

struct InstructNavMemory {
  std::vector<int32_t> entities;         // instance ids, first-accepted order (ascending within a frame)
  std::vector<int32_t> frames_accepted;  // per instance id: SeenObject::frames_accepted at the last update
  std::vector<uint64_t> cells;           // sorted, unique: instance id << 32 | fine cell index
  std::array<std::vector<kernels::Point3f>, kPanoramaViews> view_clouds;
  std::array<std::vector<uint8_t>, kPanoramaViews> view_rgb;  // [H][W][3], odd views only
  std::array<uint8_t, kPanoramaViews> view_captured{};        // 1 once captured during the current scan

  size_t Bytes() const;
};

struct InstructNavMemoryScratch {
  kernels::BackprojectedRow row;
  std::vector<kernels::Point3f> voxels;
  kernels::DepthVoxelScratch depth_voxels;
  std::vector<uint8_t> accepted_now;  // per instance id
  std::vector<uint64_t> keys, merged;
  // Per fine cell: (call << 32 | instance id + 1) of the last key written, so a frame's many points in one
  // cell produce one key without sorting them all.
  std::vector<uint64_t> cell_stamp;
  uint64_t calls = 0;
};

// A new episode: no entities, no views. `map` must be reset for the episode already (its object table).
void ResetInstructNavMemory(const FpeEpisodeMap& map, InstructNavMemory* memory);

// Forgets the views of the previous scan (at the start of a new one).
void ClearScanViews(InstructNavMemory* memory);

// After MapFrame(params, frame, map): instances whose frames_accepted grew were accepted in this frame; the
// ones accepted for the first time join `entities` and the fine cells of all their points (valid depth,
// params' stride and depth range, BackprojectDepth's rule) join `cells`. When view >= 0 the frame is also
// stored as scan view `view` (its 0.05 m voxel means; with rgb != nullptr, its RGB [H][W][3] too).
// `mapped`: the scratch of the MapFrame call on this very frame; its voxel means are reused instead of
// computing them again (nullptr: recompute; the results are the same).
void ObserveFrame(const FpeMapParams& params, const FpeFrame& frame, const FpeEpisodeMap& map, const uint8_t* rgb,
                  int view, InstructNavMemoryScratch* scratch, InstructNavMemory* memory,
                  const FpeMapScratch* mapped = nullptr);

// The DCoN's 'observed object' list: the class name of every entity, in `entities` order.
std::vector<std::string> ObservedObjectNames(const InstructNavMemory& memory,
                                             const std::vector<int32_t>& object_category,
                                             const std::vector<std::string>& category_names);

// seeds (fine grid, map.fine.cell_count()) != 0 under the cells of every entity whose class name is one of
// `classes` (exact string equality, as `entity['class'] in target_class`): bit 1 for true instances, bit 2 for
// ids >= true_instances (a detector's false positives; -1: every id is true). Returns how many cells were set.
size_t EntityClassSeeds(const InstructNavMemory& memory, const FpeEpisodeMap& map,
                        const std::vector<int32_t>& object_category, const std::vector<std::string>& category_names,
                        const std::vector<std::string>& classes, std::vector<uint8_t>* seeds,
                        int32_t true_instances = -1);

}  // namespace bn
