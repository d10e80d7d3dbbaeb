#include "kernels/grid_astar.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

KernelStatus BuildCostmap(const GridGeometry& fine, Span<const int32_t> nav_cells, Span<const float> values,
                          const GridGeometry& coarse, GridView<float> cost) {
  if (values.size() != nav_cells.size() || cost.width != coarse.width || cost.height != coarse.height ||
      !(coarse.resolution_m > 0) || fine.width <= 0) {
    return KernelStatus::kInvalidArgument;
  }
  // Max value per coarse cell, kept in the cost grid itself as -value (0 = nothing yet); then 1 - max.
  FillGrid(cost, 0.0f);
  constexpr double kSlack = 1e-6;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t fx = nav_cells[i] % fine.width, fy = nav_cells[i] / fine.width;
    const int32_t cx = GridGeometry::Clamp(
        static_cast<int32_t>(std::floor((fine.CenterX(fx) - coarse.origin_x_m) / coarse.resolution_m + kSlack)),
        coarse.width);
    const int32_t cy = GridGeometry::Clamp(
        static_cast<int32_t>(std::floor((fine.CenterY(fy) - coarse.origin_y_m) / coarse.resolution_m + kSlack)),
        coarse.height);
    float& m = cost(cx, cy);
    m = std::max(m, values[i]);  // np.zeros start: cells without points keep value 0
  }
  for (int32_t y = 0; y < cost.height; ++y) {
    float* r = cost.row(y);
    for (int32_t x = 0; x < cost.width; ++x) r[x] = 1.0f - r[x];
  }
  return KernelStatus::kOk;
}

KernelStatus CostmapToPathfindingWeights(ConstGridView<float> cost, bool transpose, GridView<int32_t> w) {
  const bool shape_ok = transpose ? (w.width == cost.height && w.height == cost.width) : SameShape(w, cost);
  if (!shape_ok) return KernelStatus::kInvalidArgument;
  for (int32_t y = 0; y < cost.height; ++y) {
    const float* r = cost.row(y);
    for (int32_t x = 0; x < cost.width; ++x) {
      float c = r[x];
      if (c == 1.0f) c = 10.0f;                                 // planmap[planmap == 1] = 10
      const int32_t weight = static_cast<int32_t>(c * 100.0f);  // (planmap * 100).astype(np.int32), float32
      if (transpose)
        w(y, x) = weight;
      else
        w(x, y) = weight;
    }
  }
  return KernelStatus::kOk;
}

int32_t MinWalkableWeight(ConstGridView<int32_t> weights) {
  int32_t m = 0;
  for (int32_t y = 0; y < weights.height; ++y) {
    const int32_t* r = weights.row(y);
    for (int32_t x = 0; x < weights.width; ++x) {
      if (r[x] >= 1 && (m == 0 || r[x] < m)) m = r[x];
    }
  }
  return m;
}

namespace {

const double kSqrt2 = std::sqrt(2.0);

// python-pathfinding's octile(dx, dy) on absolute differences.
double Octile(int32_t dx, int32_t dy) {
  const double f = kSqrt2 - 1.0;
  return dx < dy ? f * dx + dy : f * dy + dx;
}

struct HeapLess {
  bool operator()(const AStarScratch::Entry& a, const AStarScratch::Entry& b) const {
    // std heap is a max-heap: "a < b" means a pops later.
    if (a.f != b.f) return a.f > b.f;
    return a.order > b.order;
  }
};

}  // namespace

KernelStatus AStarPathfinding(ConstGridView<int32_t> weights, Cell start, Cell goal, const AStarParams& params,
                              AStarScratch* s, Span<Cell> path_out, std::size_t* path_len, AStarStats* stats) {
  *path_len = 0;
  AStarStats st;
  const int32_t W = weights.width, H = weights.height;
  if (!weights.contains(start.x, start.y) || !weights.contains(goal.x, goal.y)) return KernelStatus::kInvalidArgument;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  s->g.resize(n);
  s->h.resize(n);
  s->parent.resize(n);
  s->state.assign(n, 0);
  s->heap.clear();

  double h_scale = 1.0;
  if (params.heuristic == AStarHeuristic::kOctileTimesMinWeight) h_scale = MinWalkableWeight(weights);
  auto heuristic = [&](int32_t x, int32_t y) -> double {
    switch (params.heuristic) {
      case AStarHeuristic::kZero: return 0.0;
      case AStarHeuristic::kOctile: return Octile(std::abs(x - goal.x), std::abs(y - goal.y));
      case AStarHeuristic::kOctileTimesMinWeight: return Octile(std::abs(x - goal.x), std::abs(y - goal.y)) * h_scale;
      case AStarHeuristic::kOctileTimesNodeWeight:
        return Octile(std::abs(x - goal.x), std::abs(y - goal.y)) * static_cast<double>(weights(x, y));
    }
    return 0.0;
  };
  auto walkable = [&](int32_t x, int32_t y) { return x >= 0 && y >= 0 && x < W && y < H && weights(x, y) >= 1; };

  const int32_t start_i = start.y * W + start.x, goal_i = goal.y * W + goal.x;
  s->g[start_i] = 0;
  s->h[start_i] = 0;
  s->parent[start_i] = -1;
  s->state[start_i] = 1;
  int64_t pushed = 0;
  s->heap.push_back({0.0, 0, start_i});  // the start enters with f = 0 and order 0

  // Neighbour offsets in pathfinding's order: up, right, down, left, then the four diagonals.
  static const int32_t kDx[8] = {0, 1, 0, -1, -1, 1, 1, -1};
  static const int32_t kDy[8] = {-1, 0, 1, 0, -1, -1, 1, 1};
  bool found = false;
  while (!s->heap.empty()) {
    std::pop_heap(s->heap.begin(), s->heap.end(), HeapLess());
    const AStarScratch::Entry e = s->heap.back();
    s->heap.pop_back();
    if (s->state[e.node] == 2) continue;  // a superseded entry of an expanded node
    s->state[e.node] = 2;
    ++st.expansions;
    if (e.node == goal_i) {
      found = true;
      break;
    }
    const int32_t x = e.node % W, y = e.node / W;
    const double gx = s->g[e.node];
    for (int k = 0; k < 8; ++k) {
      const int32_t nx = x + kDx[k], ny = y + kDy[k];
      if (!walkable(nx, ny)) continue;
      const int32_t j = ny * W + nx;
      if (s->state[j] == 2) continue;
      const double step = (k < 4 ? 1.0 : kSqrt2) * static_cast<double>(weights(nx, ny));
      const double ng = gx + step;
      if (s->state[j] == 0 || ng < s->g[j]) {
        if (s->state[j] == 0) s->h[j] = heuristic(nx, ny);  // node.h = node.h or heuristic(...)
        s->g[j] = ng;
        s->parent[j] = e.node;
        s->state[j] = 1;
        s->heap.push_back({ng + s->h[j], ++pushed, j});
        std::push_heap(s->heap.begin(), s->heap.end(), HeapLess());
      }
    }
  }
  st.pushes = pushed;
  if (!found) {
    if (stats) *stats = st;
    return KernelStatus::kOk;
  }
  s->trace.clear();
  for (int32_t i = goal_i; i >= 0; i = s->parent[i]) s->trace.push_back(i);
  if (s->trace.size() > path_out.size()) {
    if (stats) *stats = st;
    return KernelStatus::kBufferTooSmall;
  }
  const std::size_t len = s->trace.size();
  for (std::size_t t = 0; t < len; ++t) {
    const int32_t i = s->trace[len - 1 - t];
    path_out[t] = Cell{i % W, i / W};
  }
  *path_len = len;
  st.path_cost = s->g[goal_i];
  if (stats) *stats = st;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
