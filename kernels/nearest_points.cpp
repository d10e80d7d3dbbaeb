#include "kernels/nearest_points.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/distance_transform.h"

namespace bn::kernels {

namespace {

constexpr int32_t kLeafSize = 8;

float Coord(const Point3f& p, int32_t axis) { return axis == 0 ? p.x : (axis == 1 ? p.y : p.h); }

void BuildNode(PointTree* t, size_t node, int32_t lo, int32_t hi) {
  if (hi - lo <= kLeafSize) {
    t->nodes[node] = {0.f, -1, lo, hi};
    return;
  }
  float mn[3] = {t->points[lo].x, t->points[lo].y, t->points[lo].h}, mx[3] = {mn[0], mn[1], mn[2]};
  for (int32_t i = lo + 1; i < hi; ++i) {
    for (int32_t a = 0; a < 3; ++a) {
      const float v = Coord(t->points[i], a);
      mn[a] = std::min(mn[a], v);
      mx[a] = std::max(mx[a], v);
    }
  }
  int32_t axis = 0;
  for (int32_t a = 1; a < 3; ++a) {
    if (mx[a] - mn[a] > mx[axis] - mn[axis]) axis = a;
  }
  const int32_t mid = lo + (hi - lo) / 2;
  std::nth_element(t->points.begin() + lo, t->points.begin() + mid, t->points.begin() + hi,
                   [axis](const Point3f& a, const Point3f& b) { return Coord(a, axis) < Coord(b, axis); });
  const int32_t left = static_cast<int32_t>(t->nodes.size());
  t->nodes.resize(t->nodes.size() + 2);
  t->nodes[node] = {Coord(t->points[mid], axis), axis, left, 0};
  // Everything left of mid is <= the split, everything from mid on is >= it (nth_element's guarantee).
  BuildNode(t, static_cast<size_t>(left), lo, mid);
  BuildNode(t, static_cast<size_t>(left) + 1, mid, hi);
}

}  // namespace

void BuildPointTree(Span<const Point3f> points, PointTree* tree) {
  tree->points.assign(points.begin(), points.end());
  tree->nodes.clear();
  if (points.empty()) return;
  tree->nodes.resize(1);
  BuildNode(tree, 0, 0, static_cast<int32_t>(points.size()));
}

KernelStatus NearestPointDistance3d(const PointTree& tree, Span<const Point3f> queries, double max_distance_m,
                                    Span<float> out) {
  if (out.size() != queries.size()) return KernelStatus::kInvalidArgument;
  if (tree.empty()) {
    std::fill(out.begin(), out.end(), kInfiniteDistance);
    return KernelStatus::kOk;
  }
  const double limit2 = std::isfinite(max_distance_m) ? max_distance_m * max_distance_m
                                                      : std::numeric_limits<double>::infinity();
  // Depth of a median-split tree is about log2(n / kLeafSize) + 1; each level pushes at most one far child.
  struct Pending {
    int32_t node;
    double bound2;  // squared distance from the query to the splitting plane in front of the node
  };
  std::vector<Pending> stack;
  stack.reserve(64);
  const Point3f* pts = tree.points.data();
  for (size_t qi = 0; qi < queries.size(); ++qi) {
    const Point3f q = queries[qi];
    const double qx = q.x, qy = q.y, qh = q.h;
    double best2 = limit2;
    bool found = false;  // a point at exactly max_distance_m still counts
    auto better = [&](double d2) { return d2 < best2 || (!found && d2 <= best2); };
    stack.clear();
    stack.push_back({0, 0.0});
    while (!stack.empty()) {
      const Pending p = stack.back();
      stack.pop_back();
      // A deferred far child may be out of reach of the best distance found since it was pushed.
      if (!better(p.bound2)) continue;
      const PointTree::Node* n = &tree.nodes[static_cast<size_t>(p.node)];
      while (n->axis >= 0) {
        const double diff = (n->axis == 0 ? qx : (n->axis == 1 ? qy : qh)) - static_cast<double>(n->split);
        const int32_t near = diff < 0 ? n->begin : n->begin + 1;
        const int32_t far = diff < 0 ? n->begin + 1 : n->begin;
        if (better(diff * diff)) stack.push_back({far, diff * diff});
        n = &tree.nodes[static_cast<size_t>(near)];
      }
      for (int32_t i = n->begin; i < n->end; ++i) {
        const double dx = qx - pts[i].x, dy = qy - pts[i].y, dh = qh - pts[i].h;
        const double d2 = dx * dx + dy * dy + dh * dh;
        if (better(d2)) {
          best2 = d2;
          found = true;
        }
      }
    }
    out[qi] = found ? static_cast<float>(std::sqrt(best2)) : kInfiniteDistance;
  }
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
