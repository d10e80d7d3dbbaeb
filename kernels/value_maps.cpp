#include "kernels/value_maps.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

namespace {

struct MinMax {
  bool any = false;
  float min = 0, max = 0;
};

MinMax FiniteMinMax(Span<const float> d) {
  MinMax m;
  for (float v : d) {
    if (!std::isfinite(v)) continue;
    if (!m.any) {
      m.min = m.max = v;
      m.any = true;
    } else {
      m.min = std::min(m.min, v);
      m.max = std::max(m.max, v);
    }
  }
  return m;
}

}  // namespace

void NormalizeDistances(Span<const float> d, Normalization mode, Span<float> out) {
  const MinMax m = FiniteMinMax(d);
  if (!m.any) {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = 1.0f;
    return;
  }
  if (mode == Normalization::kCodeMinMax) {
    const float denom = (m.max - m.min) + 1e-6f;
    for (std::size_t i = 0; i < d.size(); ++i) out[i] = std::isfinite(d[i]) ? (d[i] - m.min) / denom : 1.0f;
  } else {
    for (std::size_t i = 0; i < d.size(); ++i) {
      out[i] = !std::isfinite(d[i]) ? 1.0f : (m.max > 0 ? d[i] / m.max : 0.0f);
    }
  }
}

void ProximityValueMap(Span<const float> d, float radius_m, Normalization mode, Span<float> out) {
  if (!FiniteMinMax(d).any) {
    for (float& v : out) v = 0.0f;
    return;
  }
  // Normalise into out first (d may alias out only through this function's own reads, done per element).
  NormalizeDistances(d, mode, out);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = d[i] > radius_m ? 0.0f : 1.0f - out[i];
}

void TrajectoryValueMap(Span<const float> d, Normalization mode, Span<float> out) {
  if (!FiniteMinMax(d).any) {
    for (float& v : out) v = 0.0f;
    return;
  }
  NormalizeDistances(d, mode, out);
}

void GatherPlanarDistances(ConstGridView<float> dist2, double resolution_m, Span<const int32_t> nav_cells,
                           Span<float> out) {
  const int32_t w = dist2.width;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const float d2 = dist2(c % w, c / w);
    out[i] =
        std::isfinite(d2) ? static_cast<float>(std::sqrt(static_cast<double>(d2)) * resolution_m) : kInfiniteDistance;
  }
}

void GatherDistancesWithHeight(ConstGridView<float> dist2, ConstGridView<int32_t> nearest, ConstGridView<float> seed_h,
                               ConstGridView<float> nav_h, double resolution_m, Span<const int32_t> nav_cells,
                               Span<float> out) {
  const int32_t w = dist2.width;
  const double r2 = resolution_m * resolution_m;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const int32_t x = c % w, y = c / w;
    const float d2 = dist2(x, y);
    const int32_t s = nearest(x, y);
    if (!std::isfinite(d2) || s < 0) {
      out[i] = kInfiniteDistance;
      continue;
    }
    const double dh = static_cast<double>(nav_h(x, y)) - static_cast<double>(seed_h(s % w, s / w));
    out[i] = static_cast<float>(std::sqrt(d2 * r2 + dh * dh));
  }
}

namespace {

// Exact 3-D distance from a navigable cell to the obstacle columns within `radius_cells` (window search);
// +inf when none is within the window.
float WindowObstacleDistance(ConstGridView<float> obst, int32_t x, int32_t y, float h, double res, int32_t radius_cells,
                             bool use_height) {
  double best2 = INFINITY;
  const int32_t x0 = std::max(0, x - radius_cells), x1 = std::min(obst.width - 1, x + radius_cells);
  const int32_t y0 = std::max(0, y - radius_cells), y1 = std::min(obst.height - 1, y + radius_cells);
  for (int32_t yy = y0; yy <= y1; ++yy) {
    const float* r = obst.row(yy);
    const double dy = (yy - y) * res;
    for (int32_t xx = x0; xx <= x1; ++xx) {
      const float z = r[xx];
      if (!std::isfinite(z)) continue;
      const double dx = (xx - x) * res;
      const double dh = use_height ? std::max(0.0, static_cast<double>(z) - h) : 0.0;
      const double d2 = dx * dx + dy * dy + dh * dh;
      if (d2 < best2) best2 = d2;
    }
  }
  return std::isfinite(best2) ? static_cast<float>(std::sqrt(best2)) : kInfiniteDistance;
}

// True when some obstacle column is within `clearance` (3-D, strictly) of the navigable cell; stops at the
// first one. Same distance arithmetic as WindowObstacleDistance.
bool WindowObstacleWithin(ConstGridView<float> obst, int32_t x, int32_t y, float h, double res, int32_t radius_cells,
                          float clearance) {
  const double c2 = static_cast<double>(clearance) * clearance;
  const int32_t y0 = std::max(0, y - radius_cells), y1 = std::min(obst.height - 1, y + radius_cells);
  for (int32_t yy = y0; yy <= y1; ++yy) {
    const float* r = obst.row(yy);
    const double dy = (yy - y) * res;
    // Only the columns inside the clearance disc can qualify.
    const double rem = c2 - dy * dy;
    if (rem < 0) continue;
    const int32_t span = static_cast<int32_t>(std::ceil(std::sqrt(rem) / res));
    const int32_t x0 = std::max(0, x - span), x1 = std::min(obst.width - 1, x + span);
    for (int32_t xx = x0; xx <= x1; ++xx) {
      const float z = r[xx];
      if (!std::isfinite(z)) continue;
      const double dx = (xx - x) * res;
      const double dh = std::max(0.0, static_cast<double>(z) - h);
      const double d2 = dx * dx + dy * dy + dh * dh;
      if (d2 > c2 * (1 + 1e-6)) continue;  // clearly outside; the exact float test below decides the rest
      if (static_cast<float>(std::sqrt(d2)) < clearance) return true;
    }
  }
  return false;
}

}  // namespace

KernelStatus ObstacleMask(ConstGridView<float> obst, ConstGridView<float> nav_h, double res,
                          Span<const int32_t> nav_cells, const ObstacleMaskParams& params, ObstacleMaskScratch* s,
                          Span<uint8_t> blocked) {
  if (!SameShape(obst, nav_h) || blocked.size() != nav_cells.size() || !(res > 0))
    return KernelStatus::kInvalidArgument;
  const int32_t w = obst.width, h = obst.height;
  const std::size_t cells = static_cast<std::size_t>(w) * h;
  s->seeds.assign(cells, 0);
  bool any_obstacle = false;
  for (int32_t y = 0; y < h; ++y) {
    for (int32_t x = 0; x < w; ++x) {
      if (std::isfinite(obst(x, y))) {
        s->seeds[static_cast<std::size_t>(y) * w + x] = 1;
        any_obstacle = true;
      }
    }
  }
  if (!any_obstacle) {
    std::fill(blocked.begin(), blocked.end(), uint8_t{1});
    return KernelStatus::kOk;
  }
  s->dist2.resize(cells);
  s->nearest.resize(cells);
  GridView<float> d2(s->dist2.data(), w, h);
  GridView<int32_t> near(s->nearest.data(), w, h);
  const KernelStatus st = EuclideanDistanceTransform(ConstGridView<uint8_t>(s->seeds.data(), w, h), &s->edt, d2, near);
  if (st != KernelStatus::kOk) return st;

  const float clearance = params.clearance_m;
  const int32_t window = static_cast<int32_t>(std::ceil(clearance / res));
  bool any_blocked = false;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const int32_t x = c % w, y = c / w;
    const double planar = std::sqrt(static_cast<double>(d2(x, y))) * res;
    blocked[i] = 0;
    if (!(planar < clearance)) continue;  // even the horizontal distance alone is too far
    const bool within = params.use_height ? WindowObstacleWithin(obst, x, y, nav_h(x, y), res, window, clearance)
                                          : static_cast<float>(planar) < clearance;
    if (within) {
      blocked[i] = 1;
      any_blocked = true;
    }
  }
  if (any_blocked || nav_cells.empty()) return KernelStatus::kOk;

  // No point within the clearance: the seed's normalisation still zeroes the point(s) at the minimum
  // distance. Upper bound via the 2-D nearest column, then exact 3-D search among the candidates.
  double global_ub = INFINITY;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const int32_t x = c % w, y = c / w;
    const int32_t n = near(x, y);
    const double dh = params.use_height ? std::max(0.0, static_cast<double>(obst(n % w, n / w)) - nav_h(x, y)) : 0.0;
    global_ub = std::min(global_ub, std::sqrt(static_cast<double>(d2(x, y)) * res * res + dh * dh));
  }
  // Lower bound per point: its planar distance and the height gap to the lowest obstacle anywhere.
  float lowest = kInfiniteDistance;
  for (int32_t y = 0; y < h; ++y) {
    for (int32_t x = 0; x < w; ++x) lowest = std::min(lowest, obst(x, y));
  }
  const int32_t radius = static_cast<int32_t>(std::ceil(global_ub / res)) + 1;
  s->d3.assign(nav_cells.size(), kInfiniteDistance);
  float best = kInfiniteDistance;
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const int32_t x = c % w, y = c / w;
    const double planar2 = static_cast<double>(d2(x, y)) * res * res;
    const double gap = params.use_height ? std::max(0.0, static_cast<double>(lowest) - nav_h(x, y)) : 0.0;
    if (std::sqrt(planar2 + gap * gap) > global_ub * (1 + 1e-9)) continue;
    const float d3 = WindowObstacleDistance(obst, x, y, nav_h(x, y), res, radius, params.use_height);
    s->d3[i] = d3;
    best = std::min(best, d3);
  }
  for (std::size_t i = 0; i < nav_cells.size(); ++i) blocked[i] = s->d3[i] == best ? 1 : 0;
  return KernelStatus::kOk;
}

KernelStatus FuseValueMaps(Span<const float> semantic, Span<const float> action, Span<const float> trajectory,
                           Span<const float> intuition, Span<const uint8_t> blocked, const FusionParams& p,
                           Span<float> out) {
  const std::size_t n = out.size();
  auto ok = [n](auto s) { return s.empty() || s.size() == n; };
  if (!ok(semantic) || !ok(action) || !ok(trajectory) || !ok(intuition) ||
      (p.apply_obstacle_mask && blocked.size() != n)) {
    return KernelStatus::kInvalidArgument;
  }
  for (std::size_t i = 0; i < n; ++i) {
    // The seed's summation order: S + A (+ I) + H.
    float v = semantic.empty() ? 0.0f : semantic[i];
    v = v + (action.empty() ? 0.0f : action[i]);
    if (!intuition.empty()) v = v + intuition[i];
    v = v + (trajectory.empty() ? 0.0f : trajectory[i]);
    v = v / p.divisor;
    if (p.clip) v = std::min(std::max(v, p.clip_min), p.clip_max);
    if (p.apply_obstacle_mask && blocked[i]) v = 0.0f;
    out[i] = v;
  }
  return KernelStatus::kOk;
}

ValueArgmax ArgmaxFirst(Span<const float> values) {
  ValueArgmax r;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (r.index < 0 || values[i] > r.value) {
      r.index = static_cast<int32_t>(i);
      r.value = values[i];
    }
  }
  return r;
}

bool AnyNonZero(Span<const float> values) {
  for (float v : values) {
    if (v != 0.0f) return true;  // NaN != 0 is true, as in numpy
  }
  return false;
}

KernelStatus ClusterScoreActionMap(ConstGridView<int32_t> cluster_cells, double res, Span<const int32_t> nav_cells,
                                   Span<const float> scores, float radius_m, Span<float> out) {
  if (out.size() != nav_cells.size() || !(res > 0)) return KernelStatus::kInvalidArgument;
  const int32_t w = cluster_cells.width, h = cluster_cells.height;
  const int32_t R = static_cast<int32_t>(std::ceil(radius_m / res));
  for (std::size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t c = nav_cells[i];
    const int32_t x = c % w, y = c / w;
    int32_t best = -1;
    for (int32_t yy = std::max(0, y - R); yy <= std::min(h - 1, y + R); ++yy) {
      for (int32_t xx = std::max(0, x - R); xx <= std::min(w - 1, x + R); ++xx) {
        const int32_t id = cluster_cells(xx, yy);
        if (id < 0 || id <= best) continue;
        const double dx = (xx - x) * res, dy = (yy - y) * res;
        // float32 distance against the float32 radius, like the seed's torch comparison.
        if (static_cast<float>(std::sqrt(dx * dx + dy * dy)) <= radius_m) best = id;
      }
    }
    if (best >= 0 && static_cast<std::size_t>(best) >= scores.size()) return KernelStatus::kInvalidArgument;
    out[i] = best >= 0 ? scores[best] : 0.0f;
  }
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
