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

namespace {

struct Pending {
  int32_t node;
  double bound2;  // squared distance from the query to the splitting plane in front of the node
};

// The exact squared distance from q to its nearest tree point, if one lies within sqrt(limit2) (a point at
// exactly the limit counts); false otherwise. The tree must not be empty.
bool NearestSquared(const PointTree& tree, const Point3f& q, double limit2, std::vector<Pending>* stack, double* out) {
  const Point3f* pts = tree.points.data();
  const double qx = q.x, qy = q.y, qh = q.h;
  double best2 = limit2;
  bool found = false;
  auto better = [&](double d2) { return d2 < best2 || (!found && d2 <= best2); };
  stack->clear();
  stack->push_back({0, 0.0});
  while (!stack->empty()) {
    const Pending p = stack->back();
    stack->pop_back();
    // A deferred far child may be out of reach of the best distance found since it was pushed.
    if (!better(p.bound2)) continue;
    const PointTree::Node* n = &tree.nodes[static_cast<size_t>(p.node)];
    while (n->axis >= 0) {
      const double diff = (n->axis == 0 ? qx : (n->axis == 1 ? qy : qh)) - static_cast<double>(n->split);
      const int32_t near = diff < 0 ? n->begin : n->begin + 1;
      const int32_t far = diff < 0 ? n->begin + 1 : n->begin;
      if (better(diff * diff)) stack->push_back({far, diff * diff});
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
  *out = best2;
  return found;
}

// True when some tree point lies within sqrt(r2) of q (<=); stops at the first one.
bool AnyWithin(const PointTree& tree, const Point3f& q, double r2, std::vector<Pending>* stack) {
  const Point3f* pts = tree.points.data();
  const double qx = q.x, qy = q.y, qh = q.h;
  stack->clear();
  stack->push_back({0, 0.0});
  while (!stack->empty()) {
    const Pending p = stack->back();
    stack->pop_back();
    const PointTree::Node* n = &tree.nodes[static_cast<size_t>(p.node)];
    while (n->axis >= 0) {
      const double diff = (n->axis == 0 ? qx : (n->axis == 1 ? qy : qh)) - static_cast<double>(n->split);
      if (diff * diff <= r2) stack->push_back({diff < 0 ? n->begin + 1 : n->begin, diff * diff});
      n = &tree.nodes[static_cast<size_t>(diff < 0 ? n->begin : n->begin + 1)];
    }
    for (int32_t i = n->begin; i < n->end; ++i) {
      const double dx = qx - pts[i].x, dy = qy - pts[i].y, dh = qh - pts[i].h;
      if (dx * dx + dy * dy + dh * dh <= r2) return true;
    }
  }
  return false;
}

}  // namespace

KernelStatus NearestPointDistance3d(const PointTree& tree, Span<const Point3f> queries, double max_distance_m,
                                    Span<float> out) {
  if (out.size() != queries.size()) return KernelStatus::kInvalidArgument;
  if (tree.empty()) {
    std::fill(out.begin(), out.end(), kInfiniteDistance);
    return KernelStatus::kOk;
  }
  const double limit2 =
      std::isfinite(max_distance_m) ? max_distance_m * max_distance_m : std::numeric_limits<double>::infinity();
  std::vector<Pending> stack;
  stack.reserve(64);
  for (size_t i = 0; i < queries.size(); ++i) {
    double d2 = 0;
    out[i] =
        NearestSquared(tree, queries[i], limit2, &stack, &d2) ? static_cast<float>(std::sqrt(d2)) : kInfiniteDistance;
  }
  return KernelStatus::kOk;
}

float FarthestNearestPointDistance3d(const PointTree& tree, Span<const Point3f> queries) {
  if (tree.empty() || queries.empty()) return -1.0f;
  // Queries far outside the cloud's bounding box go first, so the running maximum is large early and
  // most later queries stop at their first point inside it.
  float lo[3] = {tree.points[0].x, tree.points[0].y, tree.points[0].h}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const Point3f& p : tree.points) {
    lo[0] = std::min(lo[0], p.x), hi[0] = std::max(hi[0], p.x);
    lo[1] = std::min(lo[1], p.y), hi[1] = std::max(hi[1], p.y);
    lo[2] = std::min(lo[2], p.h), hi[2] = std::max(hi[2], p.h);
  }
  std::vector<std::pair<double, int32_t>> order(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) {
    const double v[3] = {queries[i].x, queries[i].y, queries[i].h};
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double e = v[a] < lo[a] ? lo[a] - v[a] : (v[a] > hi[a] ? v[a] - hi[a] : 0.0);
      d2 += e * e;
    }
    order[i] = {d2, static_cast<int32_t>(i)};
  }
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
  std::vector<Pending> stack;
  stack.reserve(64);
  double best2 = -1.0;
  for (const auto& entry : order) {
    const Point3f& q = queries[static_cast<size_t>(entry.second)];
    // A point within the current maximum: this query cannot raise it.
    if (best2 >= 0 && AnyWithin(tree, q, best2, &stack)) continue;
    double d2 = 0;
    NearestSquared(tree, q, std::numeric_limits<double>::infinity(), &stack, &d2);
    best2 = std::max(best2, d2);
  }
  // float(sqrt(.)) is monotone, so this is also the largest of NearestPointDistance3d's outputs.
  return static_cast<float>(std::sqrt(best2));
}

}  // namespace bn::kernels
