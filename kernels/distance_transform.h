#pragma once
// Distance fields for the value maps. Plan stage. Pure, thread-compatible.
//
// The seed computes every value-map distance as a brute-force nearest-neighbour distance from each
// navigable point to a point set (torch.cdist; seed-code-facts §2). On our fixed grids the same numbers come
// from an exact Euclidean distance transform when the source points are cell centres of the grid the
// queries live on: EDT(cell) * res == min_q |centre(cell) - q| exactly (tested). Sources that are not cell
// centres (camera positions, arbitrary points) either get rasterised to their cell (error <= res/sqrt(2),
// 0.035 m on the 0.05 m grid) or go through NearestPointDistance2d, which is exact for any points.
#include <cstdint>
#include <limits>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

constexpr float kInfiniteDistance = std::numeric_limits<float>::infinity();

struct EdtScratch {
  std::vector<float> column_d2;     // W x H squared distance along columns
  std::vector<int32_t> column_arg;  // W x H row of the nearest seed in the column (-1: none)
  std::vector<int32_t> last;        // per column, during the column scans
  std::vector<int32_t> v;           // lower-envelope parabola apexes
  std::vector<double> z;            // lower-envelope breakpoints
};

// Exact squared Euclidean distance (in cells^2, between cell centres) from every cell to the nearest cell
// with seeds(x, y) != 0 (Felzenszwalb & Huttenlocher: a column pass, then a lower envelope of parabolas per
// row). Cells get +inf when there is no seed. Values are exact integers for grids up to 2896 cells a side.
// nearest_out [opt, may be empty]: the linear index (y * width + x) of a nearest seed, -1 when none (ties:
// an unspecified one of the nearest). Errors: kInvalidArgument when an output's shape differs.
KernelStatus EuclideanDistanceTransform(ConstGridView<uint8_t> seeds, EdtScratch* scratch, GridView<float> dist2_out,
                                        GridView<int32_t> nearest_out);

struct PointSetScratch {
  std::vector<int32_t> cell_start;  // bucket offsets (gw * gh + 1)
  std::vector<int32_t> order;       // source indices grouped by bucket
  std::vector<int32_t> bucket;      // bucket per source
  std::vector<int32_t> cursor;      // counting-sort cursors
};

// Exact nearest-neighbour distance (metres) from each query to the source set: out[i] = min_j |q_i - s_j|
// (computed in double as sqrt(dx^2 + dy^2), then rounded to float). Queries whose nearest source is farther
// than max_distance_m get +inf (pass +inf for no cut-off). No sources: all +inf. Sources are bucketed in a
// uniform grid and searched ring by ring. Errors: kInvalidArgument when out.size() != queries.size().
KernelStatus NearestPointDistance2d(Span<const Point2d> queries, Span<const Point2d> sources, double max_distance_m,
                                    PointSetScratch* scratch, Span<float> out);

}  // namespace bn::kernels
