#pragma once
// Coarse occupancy labels and frontier extraction (seed-code-facts §3.1; INAV projection.py:10-48).
// Runs in the plan stage (the seed recomputes frontiers every step; FPE only needs them at plan time).
// Pure, thread-compatible.
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/map_layers.h"
#include "kernels/span.h"

namespace bn::kernels {

// Coarse cell labels. 0/1/3 are the seed's values (obstacle 0, unknown 1, navigable 3); kSeen marks a
// cell that holds scene points but neither navigable nor obstacle ones (only the paper rule uses it).
enum CoarseLabel : uint8_t { kLabelObstacle = 0, kLabelUnknown = 1, kLabelSeen = 2, kLabelNavigable = 3 };

// Bins the fine layers into a coarse grid of any geometry: every fine cell centre goes to
// floor((c - origin) / res) (+1e-6 cell slack for lattice-aligned grids), clipped into the grid like the
// code's np.clip. A coarse cell is kLabelObstacle if any obstacle column maps into it ("obstacle overrides
// navigable"), else kLabelNavigable if any navigable column does, else kLabelSeen if any explored column
// does, else kLabelUnknown. labels_out must have coarse.width x coarse.height cells.
// The seed's frontier grid: coarse = BoundingBoxGeometryOfCells(fine, NavigableBounds(..., true), 0.2).
KernelStatus RasterizeCoarseLabels(const FineLayers& fine, const GridGeometry& coarse, GridView<uint8_t> labels_out);

enum class FrontierRule {
  // The seed code (default): cells on the outer contour of every external navigable blob
  // (cv2.findContours RETR_EXTERNAL + drawContours thickness 1), minus the 3x3-dilated obstacles.
  kCodeOuterContour,
  // The paper's text (§2 "differencing explored and unknown masks"): navigable cells with at least one
  // kLabelUnknown cell (or the outside of the grid) among their 8 neighbours.
  kPaperExploredUnknown,
};

struct FrontierScratch {
  std::vector<uint8_t> background;  // (W+2) x (H+2) flood fill of the outside
  std::vector<int32_t> stack;
  std::vector<uint8_t> obstacle_dilated;
};

// Frontier cells of a coarse label grid, in the seed's order: np.where over the code's [ix][iy] matrix,
// i.e. ascending ix, then ascending iy. frontier_mask [opt, may be empty]: 1 on frontier cells, else 0.
// Errors: kBufferTooSmall when cells_out cannot hold every frontier cell; kInvalidArgument when the mask's
// shape differs from the labels'.
KernelStatus ExtractFrontiers(ConstGridView<uint8_t> labels, FrontierRule rule, FrontierScratch* scratch,
                              Span<Cell> cells_out, std::size_t* count, GridView<uint8_t> frontier_mask);

enum class CellPointMode {
  kCorner,  // index * res + origin: the seed's frontier / path points
  kCenter,
};

// Cells -> mapper-frame points.
void CellsToPoints(Span<const Cell> cells, const GridGeometry& geometry, CellPointMode mode, Span<Point2d> points_out);

// Writes `value` into every cell of `mask` (geometry g) that contains a point; points outside are skipped.
// slack_cells: see PointToCell. Returns the number of points that landed in the grid.
std::size_t RasterizePoints(Span<const Point2d> points, const GridGeometry& g, double slack_cells, uint8_t value,
                            GridView<uint8_t> mask);

}  // namespace bn::kernels
