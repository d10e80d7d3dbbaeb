#include "kernels/dbscan.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

namespace {

constexpr int64_t kBias = int64_t{1} << 30;

int64_t Key(int64_t cx, int64_t cy) { return ((cx + kBias) << 32) | (cy + kBias); }

int32_t Find(std::vector<int32_t>& p, int32_t i) {
  while (p[i] != i) {
    p[i] = p[p[i]];
    i = p[i];
  }
  return i;
}

// Calls fn(j) for every point j of the 3x3 cells around point i's cell.
template <class Fn>
void ForCandidates(const DbscanScratch& s, int64_t cx, int64_t cy, Fn&& fn) {
  for (int64_t dx = -1; dx <= 1; ++dx) {
    for (int64_t dy = -1; dy <= 1; ++dy) {
      const int64_t k = Key(cx + dx, cy + dy);
      auto it = std::lower_bound(s.cell_keys.begin(), s.cell_keys.end(), k);
      if (it == s.cell_keys.end() || *it != k) continue;
      const std::size_t c = static_cast<std::size_t>(it - s.cell_keys.begin());
      for (int32_t t = s.cell_start[c]; t < s.cell_start[c + 1]; ++t) fn(s.order[t]);
    }
  }
}

}  // namespace

KernelStatus Dbscan2d(Span<const Point2d> points, double eps, int32_t min_samples, DbscanScratch* s,
                      Span<int32_t> labels, int32_t* num_clusters) {
  if (num_clusters) *num_clusters = 0;
  if (!(eps > 0) || min_samples < 1 || labels.size() != points.size()) return KernelStatus::kInvalidArgument;
  const int32_t n = static_cast<int32_t>(points.size());
  if (n == 0) return KernelStatus::kOk;
  const double eps2 = eps * eps;

  // Bucket the points into cells a hair larger than eps (so that rounding in the division can never put
  // two points at distance <= eps two cells apart), sorted by key, ties by index.
  const double cell = eps * (1.0 + 1e-9);
  s->keys.resize(n);
  s->order.resize(n);
  for (int32_t i = 0; i < n; ++i) {
    const int64_t kx = static_cast<int64_t>(std::floor(points[i].x / cell));
    const int64_t ky = static_cast<int64_t>(std::floor(points[i].y / cell));
    s->keys[i] = Key(kx, ky);
    s->order[i] = i;
  }
  std::sort(s->order.begin(), s->order.end(),
            [&](int32_t a, int32_t b) { return s->keys[a] != s->keys[b] ? s->keys[a] < s->keys[b] : a < b; });
  s->cell_keys.clear();
  s->cell_start.clear();
  for (int32_t t = 0; t < n; ++t) {
    const int64_t k = s->keys[s->order[t]];
    if (s->cell_keys.empty() || s->cell_keys.back() != k) {
      s->cell_keys.push_back(k);
      s->cell_start.push_back(t);
    }
  }
  s->cell_start.push_back(n);

  auto cell_of = [&](int32_t i, int64_t* kx, int64_t* ky) {
    *kx = (s->keys[i] >> 32) - kBias;
    *ky = (s->keys[i] & 0xffffffffLL) - kBias;
  };
  auto near = [&](int32_t i, int32_t j) {
    const double dx = points[i].x - points[j].x, dy = points[i].y - points[j].y;
    return dx * dx + dy * dy <= eps2;
  };

  // Core points.
  s->neighbours.assign(n, 0);
  if (min_samples > 1) {
    for (int32_t i = 0; i < n; ++i) {
      int64_t kx, ky;
      cell_of(i, &kx, &ky);
      int32_t c = 0;
      ForCandidates(*s, kx, ky, [&](int32_t j) { c += near(i, j) ? 1 : 0; });
      s->neighbours[i] = c;
    }
  }
  auto is_core = [&](int32_t i) { return min_samples <= 1 || s->neighbours[i] >= min_samples; };

  // Connected components of the core-core eps graph.
  s->parent.resize(n);
  for (int32_t i = 0; i < n; ++i) s->parent[i] = i;
  for (int32_t i = 0; i < n; ++i) {
    if (!is_core(i)) continue;
    int64_t kx, ky;
    cell_of(i, &kx, &ky);
    ForCandidates(*s, kx, ky, [&](int32_t j) {
      if (j <= i || !is_core(j) || !near(i, j)) return;
      const int32_t a = Find(s->parent, i), b = Find(s->parent, j);
      if (a != b) s->parent[std::max(a, b)] = std::min(a, b);
    });
  }
  // Number clusters by their lowest-index core point.
  s->root_label.assign(n, -1);
  int32_t next = 0;
  for (int32_t i = 0; i < n; ++i) {
    if (!is_core(i)) continue;
    const int32_t r = Find(s->parent, i);
    if (s->root_label[r] < 0) s->root_label[r] = next++;
    labels[i] = s->root_label[r];
  }
  // Border points: the lowest cluster among neighbouring cores; otherwise noise.
  for (int32_t i = 0; i < n; ++i) {
    if (is_core(i)) continue;
    int64_t kx, ky;
    cell_of(i, &kx, &ky);
    int32_t best = -1;
    ForCandidates(*s, kx, ky, [&](int32_t j) {
      if (!is_core(j) || !near(i, j)) return;
      const int32_t l = s->root_label[Find(s->parent, j)];
      if (best < 0 || l < best) best = l;
    });
    labels[i] = best;
  }
  if (num_clusters) *num_clusters = next;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
