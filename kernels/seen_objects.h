#pragma once
// Seen-object accumulator under ground-truth semantics (seed-code-facts §4; SCR image_percevior.py
// GT_Percevior, mapper.py:172-191). Runs in the map stage after BackprojectDepth, once per frame.
//
// The seed accepts an instance in a frame when its mask covers more than 0.1 % of the image and at least
// 10 of its pixels have valid depth, then keeps the (voxelised, DBSCAN-filtered) points as an object entity
// and merges entities by 3-D overlap. With GT instance ids the association is exact by id, so we key the
// memory by instance id and accumulate per instance: frames accepted, points, the point sum (centroid) and
// the fine cells of its points (the semantic map's source set). Not reproduced: the per-frame Open3D
// DBSCAN(0.3, 20) largest-cluster filter and its second >= 10 point check, and overlap-based merging of
// two instances into one entity (documented in kernels-readme.md).
#include <cstdint>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

struct SeenObjectRule {
  double min_area_fraction = 0.001;  // pixels > fraction * W * H   (seg.size * 0.001, about 307 px at 640x480)
  int32_t min_valid_points = 10;     // valid-depth pixels >= this   (mapper.py:183)
};

// Per-instance flags supplied by the caller (from the scene's object table and the episode goal).
enum SeenObjectFlags : uint8_t {
  kObjectEligible = 1,        // not an ignored class (unknown, wall, ceiling, floor, stairs, beam, book) and,
                              // with --track_target_only, a goal class
  kObjectPaintTarget = 2,     // its points' fine cells are marked in target_cells (e.g. goal-class objects)
  kObjectFalseDetection = 4,  // a detector's false positive: it marks its target cells with bit 2, true
                              // instances with bit 1, so a plan can tell what its goal came from
  kObjectCollectCells = 8,    // its points' fine cells are listed in accepted_cells (a memory of every instance)
};

// The accumulated memory of one instance. Centroid = sum / points (mapper frame).
struct SeenObject {
  int32_t frames_accepted = 0;
  int32_t last_pixels = 0;  // mask pixels in the last accepted frame
  int64_t points = 0;       // valid-depth points accumulated over accepted frames
  double sum_x = 0, sum_y = 0, sum_h = 0;
  bool seen() const { return frames_accepted > 0; }
};

struct SeenObjectScratch {
  struct Sum {
    double x, y, h;
  };
  std::vector<int32_t> pixels;        // per instance, this frame
  std::vector<int32_t> valid_points;  // per instance, this frame (0 = not a candidate, else 1 + count)
  std::vector<Sum> sums;              // per candidate instance, this frame: valid points' coordinate sums
  std::vector<int32_t> touched;       // instances with a non-zero pixel count this frame
  BackprojectedRow row;               // the depth-frame overload's back-projected rows
  // The depth-frame overload at pixel stride 1: pass 1's runs of eligible ids (row, columns [begin, end)), in
  // pixel order, which pass 2 visits instead of the pixels; per candidate, this frame's coordinate sums in
  // 8 lanes with the certificate that they are exact (sums of |v|, least non-zero |v|); the candidates whose
  // sums are not certified, which pass 2 sums again point by point.
  struct Run {
    int32_t row, begin, end, id;
  };
  struct alignas(64) LaneSums {
    double sum[3][8], abs_sum[3][8];
    float min_abs[3][8];
  };
  std::vector<Run> runs;
  std::vector<LaneSums> lane_sums;
  std::vector<uint8_t> resum;  // by instance id
  std::vector<int64_t> cells;  // per column of a row: fine cell, -1 outside the grid
  // accepted_cells: the candidates' keys, and per fine cell (call << 32 | id + 1) of the last key written
  // there, so that a frame's many points of one instance in one cell give one key without a sort.
  std::vector<uint64_t> cell_keys, cell_stamp;
  uint64_t calls = 0;
};

// instance_ids: H x W semantic image (GT instance id per pixel; ids outside [0, objects.size()) are
// ignored). points / pixel_index: BackprojectDepth's output for the same frame (pixel_stride 1 for the
// seed's counts). instance_flags: one entry per instance id. target_cells [opt, may be empty]: fine layer
// where each point of a kObjectPaintTarget instance accepted this frame sets bit 1 (bit 2 for a
// kObjectFalseDetection instance). objects: the memory, updated in place. accepted_out [opt]: instance ids
// accepted this frame, ascending. accepted_cells [opt, nullptr]: replaced by the keys (id << 32 | cy *
// fine.width + cx) of the fine cells under the points of every kObjectCollectCells instance accepted this
// frame (PointToCell with no slack; cells outside the grid left out), in point order with repeats (each
// (instance, cell) at least once; sort and unique them for a set).
// Errors: kInvalidArgument when spans disagree in length (points vs pixel_index, flags vs objects) or a
// pixel index is outside the image (checked only when some instance passes the area test: a frame where none
// does returns after the pixel pass); kBufferTooSmall when accepted_out cannot hold the accepted ids.
KernelStatus AccumulateSeenObjects(ConstGridView<int32_t> instance_ids, Span<const Point3f> points,
                                   Span<const int32_t> pixel_index, Span<const uint8_t> instance_flags,
                                   const SeenObjectRule& rule, const GridGeometry& fine, GridView<uint8_t> target_cells,
                                   Span<SeenObject> objects, SeenObjectScratch* scratch, Span<int32_t> accepted_out,
                                   std::size_t* num_accepted, std::vector<uint64_t>* accepted_cells = nullptr);

// The same on the depth frame itself: its valid pixels back-projected row by row (the map stage, which never
// materialises the cloud), and only the rows holding an instance a pass needs (the others' points count as one
// break between runs). The results are those of the overload above fed with BackprojectDepth's output, bit for
// bit. At pixel stride 1 the point pass visits the area pass's runs of candidates rather than the pixels and
// sums their coordinates in vector lanes; an instance's lane sums are kept only when they are certified to be
// exact (all its points are multiples of the unit of its least |v| and their |v| sum to under 2^52 of those
// units, so no partial sum in any order rounds), else it is summed again point by point in the seed's order. Errors:
// kInvalidArgument when the frame fails CheckDepthFrame, the id image's shape differs from the frame's or flags and
// objects disagree in length; kBufferTooSmall as above.
KernelStatus AccumulateSeenObjects(ConstGridView<int32_t> instance_ids, const DepthFrame& frame,
                                   Span<const uint8_t> instance_flags, const SeenObjectRule& rule,
                                   const GridGeometry& fine, GridView<uint8_t> target_cells, Span<SeenObject> objects,
                                   SeenObjectScratch* scratch, Span<int32_t> accepted_out, std::size_t* num_accepted,
                                   std::vector<uint64_t>* accepted_cells = nullptr);

// The sum of mask[id] over the pixels of an id image (ids outside [0, mask.size()) count 0): the number of goal
// pixels when mask holds 1 for goal instances. Chunks of 16 pixels of one id cost one lookup. Pure.
int64_t SumMaskOverIds(Span<const int32_t> ids, Span<const uint8_t> mask);

}  // namespace bn::kernels
