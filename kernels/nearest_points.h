#pragma once
// Exact 3-D nearest-neighbour distances from query points to a point set (the seed's
// pointcloud_distance = torch.cdist(...).min(dim=1); seed-code-facts §2), for the value maps whose source
// is a 3-D cloud of arbitrary points: InstructNav's Move/Turn action maps (the navigable points inside a
// view frustum) and the intuition map (a panorama view's point cloud). Plan stage. Pure, thread-compatible.
//
// A static k-d tree (median splits on the widest axis, small leaves). Queries visit the far side of a split
// only when the splitting plane is nearer than the best distance so far, so the result is the exact minimum
// of the same double-precision squared distances a brute-force scan computes (tested for equality).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

// Caller-owned tree storage; BuildPointTree refills it (capacity is kept between builds).
struct PointTree {
  struct Node {
    float split = 0;    // inner: splitting coordinate
    int32_t axis = -1;  // inner: 0 = x, 1 = y, 2 = h; -1 = leaf
    int32_t begin = 0;  // leaf: range into points; inner: index of the left child (right = left + 1)
    int32_t end = 0;    // leaf: end of the range
  };
  std::vector<Point3f> points;  // the source points, reordered into leaf ranges
  std::vector<Node> nodes;      // nodes[0] is the root (empty tree: no nodes)
  bool empty() const { return points.empty(); }
};

// Builds the tree over `points` (copied). An empty input gives an empty tree.
void BuildPointTree(Span<const Point3f> points, PointTree* tree);

// out[i] = min_j |q_i - s_j| over the tree's points (3-D, computed in double as sqrt(dx^2 + dy^2 + dh^2),
// rounded to float). Queries whose nearest point is farther than max_distance_m get +inf (pass +inf for no
// cut-off). An empty tree gives +inf everywhere. Errors: kInvalidArgument when out.size() != queries.size().
KernelStatus NearestPointDistance3d(const PointTree& tree, Span<const Point3f> queries, double max_distance_m,
                                    Span<float> out);

// max_i min_j |q_i - s_j|: the largest nearest-point distance over the queries, equal to the maximum of
// NearestPointDistance3d's outputs (what a min-max normalisation needs besides the values within a radius).
// Much cheaper than every distance: a query is settled as soon as some point lies within the largest
// distance found so far. Empty tree or no queries: -1.
float FarthestNearestPointDistance3d(const PointTree& tree, Span<const Point3f> queries);

}  // namespace bn::kernels
