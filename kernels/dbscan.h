#pragma once
// DBSCAN on 2-D points with sklearn's semantics and label order (seed-code-facts §3.2: the seed clusters
// the frontier points with sklearn.cluster.DBSCAN(eps=1.0, min_samples=1)). Grid-accelerated (cells of
// size eps, 3x3 neighbourhood), exactly equal to the brute-force algorithm. Plan stage. Pure.
//
// Semantics (sklearn _dbscan_inner): j is a neighbour of i iff |p_i - p_j|^2 <= eps^2 (i itself included);
// i is core iff it has >= min_samples neighbours. Clusters are numbered 0, 1, ... in the order of their
// lowest-index core point; a non-core point within eps of cores of several clusters takes the lowest
// cluster number; the rest is noise (-1; never with min_samples = 1).
// The seed runs DBSCAN on 3-D Habitat-world coordinates whose height is constant, so 2-D is the same
// clustering. Pairs at exactly eps apart are neighbours here; in the seed they depend on float64 rounding
// of the world coordinates (frontier points lie on a 0.2 m lattice, so 1.0 m pairs do occur).
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

struct DbscanScratch {
  std::vector<int64_t> keys;        // cell key per point
  std::vector<int32_t> order;       // points sorted by cell key
  std::vector<int64_t> cell_keys;   // unique keys, ascending
  std::vector<int32_t> cell_start;  // first index into order of each cell (+ sentinel)
  std::vector<int32_t> parent;      // union-find over core points
  std::vector<int32_t> neighbours;  // neighbour counts
  std::vector<int32_t> root_label;
};

// labels_out: one label per point. num_clusters [opt]. Errors: kInvalidArgument for eps <= 0,
// min_samples < 1 or labels_out.size() != points.size().
KernelStatus Dbscan2d(Span<const Point2d> points, double eps, int32_t min_samples, DbscanScratch* scratch,
                      Span<int32_t> labels_out, int32_t* num_clusters);

}  // namespace bn::kernels
