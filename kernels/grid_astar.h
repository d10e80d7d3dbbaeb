#pragma once
// Planning on the 0.2 m grid: the seed's costmap, python-pathfinding's weights and its A* (seed-code-facts
// §6.1-6.2; INAV projection.py:64-79, path_planning.py:8-20; python-pathfinding 1.0.x AStarFinder with
// DiagonalMovement.always). Plan stage. Pure, thread-compatible.
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

// cost = 1 - (max V over the navigable fine cells binned into each coarse cell), 1 where none (float32).
// Fine cell centres are binned with floor((c - origin) / res) (+1e-6 cell slack), clipped into the grid.
// The seed's grid: coarse = BoundingBoxGeometryOfCells(fine, NavigableBounds(nav_h, {}, false), 0.2).
// The seed bins 3-D points into (x, y, h) voxels where the last point written wins and then takes the max
// over h; with our one value per column the max over the column is the order-independent equivalent.
// Errors: kInvalidArgument when values.size() != nav_cells.size() or cost_out's shape != coarse.
KernelStatus BuildCostmap(const GridGeometry& fine, Span<const int32_t> nav_cells, Span<const float> values,
                          const GridGeometry& coarse, GridView<float> cost_out);

// python-pathfinding weights from a costmap (path_planning.py:9-11): cost == 1 -> 10, then
// int32(cost * 100) in float32. So unknown/masked cells weigh 1000, free cells int(100 (1 - V)) in [0, 90],
// and V > 0.99 gives weight 0 = unwalkable. transpose = true writes the seed's layout: its matrix is
// indexed [ix][iy] and pathfinding reads matrix[y][x], so node.x = iy and node.y = ix; weights_out then has
// width = cost.height and height = cost.width. Errors: kInvalidArgument on a shape mismatch.
KernelStatus CostmapToPathfindingWeights(ConstGridView<float> cost, bool transpose, GridView<int32_t> weights_out);

// The pathfinding node of map cell (ix, iy) in the transposed (seed) layout, and back.
inline Cell SeedLayoutNode(int32_t ix, int32_t iy) { return Cell{iy, ix}; }
inline Cell MapCellOfSeedNode(const Cell& node) { return Cell{node.y, node.x}; }

enum class AStarHeuristic {
  kOctileTimesMinWeight,   // octile * min walkable weight (seed-code-facts §6.2; admissible, default)
  kOctileTimesNodeWeight,  // octile * weight of the node (python-pathfinding <= 1.0.13, issue #65; not admissible)
  kOctile,                 // plain octile (admissible because walkable weights are >= 1)
  kZero,                   // Dijkstra
};

struct AStarParams {
  AStarHeuristic heuristic = AStarHeuristic::kOctileTimesMinWeight;
};

struct AStarScratch {
  struct Entry {
    double f;
    int64_t order;
    int32_t node;
  };
  std::vector<double> g;
  std::vector<double> h;
  std::vector<int32_t> parent;
  std::vector<uint8_t> state;  // 0 new, 1 open, 2 closed
  std::vector<Entry> heap;
  std::vector<int32_t> trace;
};

struct AStarStats {
  int64_t expansions = 0;  // heap pops that expanded a node
  int64_t pushes = 0;
  double path_cost = 0;  // g of the goal (sum of step costs), 0 when no path
};

// python-pathfinding's AStarFinder(diagonal_movement=always) on `weights` (pathfinding layout: node (x, y)
// has weight weights(x, y); >= 1 walkable with that weight, <= 0 blocked):
//  * neighbours in the order up (y-1), right, down, left, up-left, up-right, down-right, down-left; only
//    walkable ones; diagonals always allowed (corner cutting);
//  * step cost (1 or sqrt 2) * weight(destination); g and f = g + h in double;
//  * the open list pops the smallest (f, push counter): equal f -> first pushed; a node reached again with a
//    strictly smaller g is re-pushed; closed nodes are never reopened; the start is expanded even if blocked.
// path_out receives the nodes from start to goal inclusive ([start] when start == goal); *path_len = 0 when
// the goal is unreachable or blocked. Errors: kInvalidArgument when start/goal lie outside the grid;
// kBufferTooSmall when the path does not fit (path_out.size() >= width * height always suffices).
KernelStatus AStarPathfinding(ConstGridView<int32_t> weights, Cell start, Cell goal, const AStarParams& params,
                              AStarScratch* scratch, Span<Cell> path_out, std::size_t* path_len, AStarStats* stats);

// Smallest walkable weight (>= 1) of a grid; 0 when nothing is walkable.
int32_t MinWalkableWeight(ConstGridView<int32_t> weights);

}  // namespace bn::kernels
