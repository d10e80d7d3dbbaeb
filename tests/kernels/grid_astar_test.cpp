#include "kernels/grid_astar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <random>
#include <vector>

namespace bn::kernels {
namespace {

struct Weights {
  int w, h;
  std::vector<int32_t> data;
  Weights(int w_, int h_, int32_t v = 1) : w(w_), h(h_), data(w_ * h_, v) {}
  int32_t& at(int x, int y) { return data[y * w + x]; }
  ConstGridView<int32_t> view() const { return ConstGridView<int32_t>(data.data(), w, h); }
};

std::vector<Cell> Plan(const Weights& wt, Cell s, Cell g, AStarParams p = {}, AStarStats* stats = nullptr) {
  std::vector<Cell> path(wt.w * wt.h);
  std::size_t n = 0;
  AStarScratch scratch;
  EXPECT_EQ(AStarPathfinding(wt.view(), s, g, p, &scratch, path, &n, stats), KernelStatus::kOk);
  path.resize(n);
  return path;
}

double PathCost(const Weights& wt, const std::vector<Cell>& path) {
  double c = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const bool diag = path[i].x != path[i - 1].x && path[i].y != path[i - 1].y;
    c += (diag ? std::sqrt(2.0) : 1.0) * wt.data[path[i].y * wt.w + path[i].x];
  }
  return c;
}

// Plain Dijkstra with the same move set and costs.
double DijkstraCost(const Weights& wt, Cell s, Cell g) {
  std::vector<double> dist(wt.w * wt.h, INFINITY);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  dist[s.y * wt.w + s.x] = 0;
  pq.push({0, s.y * wt.w + s.x});
  while (!pq.empty()) {
    auto [d, i] = pq.top();
    pq.pop();
    if (d > dist[i]) continue;
    const int x = i % wt.w, y = i / wt.w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= wt.w || ny >= wt.h || wt.data[ny * wt.w + nx] < 1) continue;
        const double nd = d + ((dx && dy) ? std::sqrt(2.0) : 1.0) * wt.data[ny * wt.w + nx];
        if (nd < dist[ny * wt.w + nx]) {
          dist[ny * wt.w + nx] = nd;
          pq.push({nd, ny * wt.w + nx});
        }
      }
    }
  }
  return dist[g.y * wt.w + g.x];
}

TEST(AStarPathfinding, IsOptimalAgainstDijkstraOnRandomGrids) {
  std::mt19937 rng(21);
  int reachable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 2 + static_cast<int>(rng() % 30), h = 2 + static_cast<int>(rng() % 30);
    Weights wt(w, h);
    // Seed-like weights: unknown 1000, free 0..90 (0 = unwalkable), a few very cheap cells.
    for (auto& v : wt.data) {
      const int r = static_cast<int>(rng() % 100);
      v = r < 15 ? 1000 : r < 20 ? 0 : static_cast<int32_t>(rng() % 91);
    }
    const Cell s{static_cast<int32_t>(rng() % w), static_cast<int32_t>(rng() % h)};
    const Cell g{static_cast<int32_t>(rng() % w), static_cast<int32_t>(rng() % h)};
    const double best = DijkstraCost(wt, s, g);
    AStarStats stats;
    const std::vector<Cell> path = Plan(wt, s, g, {}, &stats);
    if (!std::isfinite(best) || (wt.at(g.x, g.y) < 1 && !(s == g))) {
      EXPECT_TRUE(path.empty()) << trial;
      continue;
    }
    ASSERT_FALSE(path.empty()) << trial;
    ++reachable;
    EXPECT_EQ(path.front(), s);
    EXPECT_EQ(path.back(), g);
    for (std::size_t i = 1; i < path.size(); ++i) {
      ASSERT_LE(std::abs(path[i].x - path[i - 1].x), 1);
      ASSERT_LE(std::abs(path[i].y - path[i - 1].y), 1);
      ASSERT_GE(wt.at(path[i].x, path[i].y), 1);
    }
    EXPECT_NEAR(PathCost(wt, path), best, 1e-9 * std::max(1.0, best)) << trial;
    EXPECT_NEAR(stats.path_cost, best, 1e-9 * std::max(1.0, best));
  }
  EXPECT_GT(reachable, 100);
}

TEST(AStarPathfinding, EqualCostDetoursPreferTheUpperOneByNeighbourOrder) {
  // Centre blocked; from (0,1) to (2,1) both diagonal detours cost 2 sqrt 2. pathfinding pushes up-right
  // before down-right, and equal f pops in push order.
  Weights wt(3, 3);
  wt.at(1, 1) = 0;
  EXPECT_EQ(Plan(wt, {0, 1}, {2, 1}), (std::vector<Cell>{{0, 1}, {1, 0}, {2, 1}}));
  // Mirrored: from (2,1) to (0,1) the up-left diagonal comes before down-left.
  EXPECT_EQ(Plan(wt, {2, 1}, {0, 1}), (std::vector<Cell>{{2, 1}, {1, 0}, {0, 1}}));
}

TEST(AStarPathfinding, StepCostIsTheDestinationWeight) {
  Weights wt(3, 2);
  wt.at(1, 0) = 100;  // straight through costs 100 + 1; the dip below costs 2 sqrt 2
  AStarStats st;
  EXPECT_EQ(Plan(wt, {0, 0}, {2, 0}, {}, &st), (std::vector<Cell>{{0, 0}, {1, 1}, {2, 0}}));
  EXPECT_NEAR(st.path_cost, 2 * std::sqrt(2.0), 1e-12);
}

TEST(AStarPathfinding, CornerCuttingIsAllowed) {
  Weights wt(2, 2);
  wt.at(1, 0) = 0;
  wt.at(0, 1) = 0;
  EXPECT_EQ(Plan(wt, {0, 0}, {1, 1}), (std::vector<Cell>{{0, 0}, {1, 1}}));
}

TEST(AStarPathfinding, UnwalkableGoalGivesAnEmptyPath) {
  Weights wt(4, 4);
  wt.at(3, 3) = 0;  // V > 0.99 -> weight 0 (the seed's approach / LFG target)
  EXPECT_TRUE(Plan(wt, {0, 0}, {3, 3}).empty());
}

TEST(AStarPathfinding, WalledOffGoalGivesAnEmptyPath) {
  Weights wt(5, 3);
  for (int y = 0; y < 3; ++y) wt.at(2, y) = 0;
  EXPECT_TRUE(Plan(wt, {0, 1}, {4, 1}).empty());
}

TEST(AStarPathfinding, StartEqualsGoalGivesTheStartOnly) {
  Weights wt(3, 3);
  wt.at(1, 1) = 0;  // even a blocked start is expanded
  EXPECT_EQ(Plan(wt, {1, 1}, {1, 1}), (std::vector<Cell>{{1, 1}}));
}

TEST(AStarPathfinding, BlockedStartStillLeaves) {
  Weights wt(3, 1);
  wt.at(0, 0) = 0;
  EXPECT_EQ(Plan(wt, {0, 0}, {2, 0}), (std::vector<Cell>{{0, 0}, {1, 0}, {2, 0}}));
}

TEST(AStarPathfinding, HeuristicVariantsAgreeOnCostWhenAdmissible) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    Weights wt(20, 20);
    for (auto& v : wt.data) v = 1 + static_cast<int32_t>(rng() % 90);
    const Cell s{static_cast<int32_t>(rng() % 20), static_cast<int32_t>(rng() % 20)};
    const Cell g{static_cast<int32_t>(rng() % 20), static_cast<int32_t>(rng() % 20)};
    AStarStats a, b, c;
    AStarParams pa, pb, pc;
    pb.heuristic = AStarHeuristic::kOctile;
    pc.heuristic = AStarHeuristic::kZero;
    Plan(wt, s, g, pa, &a);
    Plan(wt, s, g, pb, &b);
    Plan(wt, s, g, pc, &c);
    EXPECT_NEAR(a.path_cost, c.path_cost, 1e-9 * c.path_cost);
    EXPECT_NEAR(b.path_cost, c.path_cost, 1e-9 * c.path_cost);
    EXPECT_LE(a.expansions, c.expansions);
  }
}

// The kernel's status for a plan with the default parameters into a path buffer of `capacity` cells.
KernelStatus PlanStatus(const Weights& wt, Cell start, Cell goal, std::size_t capacity) {
  std::vector<Cell> path(capacity);
  std::size_t n = 0;
  AStarScratch s;
  return AStarPathfinding(wt.view(), start, goal, {}, &s, path, &n, nullptr);
}

TEST(AStarPathfinding, RejectsAStartOutsideTheGrid) {
  EXPECT_EQ(PlanStatus(Weights(3, 3), {3, 0}, {0, 0}, 9), KernelStatus::kInvalidArgument);
}

TEST(AStarPathfinding, ReportsATooShortPathBuffer) {
  EXPECT_EQ(PlanStatus(Weights(5, 1), {0, 0}, {4, 0}, 4), KernelStatus::kBufferTooSmall);
}

TEST(BuildCostmap, OneMinusTheColumnMaximum) {
  // Fine 0.05 m cells 0..7 in x, coarse 0.2 m cells aligned: fine 0-3 -> 0, 4-7 -> 1; coarse 2 is empty.
  const GridGeometry fine{0.0, 0.0, 0.05, 8, 1};
  const GridGeometry coarse{0.0, 0.0, 0.2, 3, 1};
  std::vector<int32_t> cells = {0, 2, 5};
  std::vector<float> v = {0.2f, 0.6f, 0.1f}, cost(3);
  ASSERT_EQ(BuildCostmap(fine, cells, v, coarse, GridView<float>(cost.data(), 3, 1)), KernelStatus::kOk);
  EXPECT_FLOAT_EQ(cost[0], 1.0f - 0.6f);
  EXPECT_FLOAT_EQ(cost[1], 1.0f - 0.1f);
  EXPECT_EQ(cost[2], 1.0f);
}

TEST(BuildCostmap, RejectsValuesOfAnotherLength) {
  const GridGeometry fine{0.0, 0.0, 0.05, 8, 1}, coarse{0.0, 0.0, 0.2, 2, 1};
  std::vector<int32_t> cells = {0, 2};
  std::vector<float> v = {0.2f}, cost(2);
  EXPECT_EQ(BuildCostmap(fine, cells, v, coarse, GridView<float>(cost.data(), 2, 1)), KernelStatus::kInvalidArgument);
}

TEST(CostmapToPathfindingWeights, SeedWeightsIncludingFloat32Truncation) {
  // V: 0 (none / masked), 1, 0.5, 0.995, 0.25, 0.1 (the clip floor).
  std::vector<float> v = {0.0f, 1.0f, 0.5f, 0.995f, 0.25f, 0.1f};
  std::vector<float> cost(6);
  for (int i = 0; i < 6; ++i) cost[i] = 1.0f - v[i];
  std::vector<int32_t> w(6);
  ASSERT_EQ(
      CostmapToPathfindingWeights(ConstGridView<float>(cost.data(), 6, 1), false, GridView<int32_t>(w.data(), 6, 1)),
      KernelStatus::kOk);
  // float32: 1 - 0.1f = 0.89999998f, * 100 rounds to 90.0f, so 90 (float64 arithmetic would give 89).
  EXPECT_EQ(w, (std::vector<int32_t>{1000, 0, 50, 0, 75, 90}));
}

TEST(CostmapToPathfindingWeights, TransposesIntoTheSeedLayout) {
  // cost(ix, iy) on a 3 x 2 map; the seed's matrix is [ix][iy] -> pathfinding node (x = iy, y = ix).
  std::vector<float> cost = {1.0f, 0.5f, 0.2f, 0.3f, 0.4f, 0.9f};
  std::vector<int32_t> w(6);
  ASSERT_EQ(
      CostmapToPathfindingWeights(ConstGridView<float>(cost.data(), 3, 2), true, GridView<int32_t>(w.data(), 2, 3)),
      KernelStatus::kOk);
  GridView<int32_t> wv(w.data(), 2, 3);
  EXPECT_EQ(wv(0, 0), 1000);
  EXPECT_EQ(wv(1, 0), 30);  // map (ix 0, iy 1)
  EXPECT_EQ(wv(0, 2), 20);  // map (ix 2, iy 0)
  const Cell node = SeedLayoutNode(2, 0);
  EXPECT_EQ(wv(node.x, node.y), 20);
  EXPECT_EQ(MapCellOfSeedNode(node), (Cell{2, 0}));
}

TEST(CostmapToPathfindingWeights, RejectsAWrongTransposedShape) {
  std::vector<float> cost(6, 1.0f);
  std::vector<int32_t> w(6);
  EXPECT_EQ(
      CostmapToPathfindingWeights(ConstGridView<float>(cost.data(), 3, 2), true, GridView<int32_t>(w.data(), 3, 2)),
      KernelStatus::kInvalidArgument);
}

TEST(MinWalkableWeight, IgnoresBlockedCells) {
  Weights wt(3, 1);
  wt.data = {0, 7, 3};
  EXPECT_EQ(MinWalkableWeight(wt.view()), 3);
  wt.data = {0, 0, -1};
  EXPECT_EQ(MinWalkableWeight(wt.view()), 0);
}

}  // namespace
}  // namespace bn::kernels
