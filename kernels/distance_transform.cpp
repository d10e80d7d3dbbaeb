#include "kernels/distance_transform.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

KernelStatus EuclideanDistanceTransform(ConstGridView<uint8_t> seeds, EdtScratch* s, GridView<float> dist2,
                                        GridView<int32_t> nearest) {
  const int32_t w = seeds.width, h = seeds.height;
  const bool want_nearest = !nearest.empty();
  if (!SameShape(seeds, dist2) || (want_nearest && !SameShape(seeds, nearest))) return KernelStatus::kInvalidArgument;
  if (w <= 0 || h <= 0) return KernelStatus::kOk;
  const std::size_t cells = static_cast<std::size_t>(w) * h;
  s->column_d2.resize(cells);
  s->column_arg.resize(cells);
  s->last.assign(w, -1);

  // Column pass, done row by row for locality: nearest seed above (forward) and below (backward).
  for (int32_t y = 0; y < h; ++y) {
    const uint8_t* r = seeds.row(y);
    int32_t* arg = s->column_arg.data() + static_cast<std::size_t>(y) * w;
    for (int32_t x = 0; x < w; ++x) {
      if (r[x]) s->last[x] = y;
      arg[x] = s->last[x];
    }
  }
  s->last.assign(w, -1);
  for (int32_t y = h - 1; y >= 0; --y) {
    const uint8_t* r = seeds.row(y);
    int32_t* arg = s->column_arg.data() + static_cast<std::size_t>(y) * w;
    float* d2 = s->column_d2.data() + static_cast<std::size_t>(y) * w;
    for (int32_t x = 0; x < w; ++x) {
      if (r[x]) s->last[x] = y;
      const int32_t up = arg[x], down = s->last[x];
      int32_t best = up;
      if (down >= 0 && (up < 0 || down - y < y - up)) best = down;
      arg[x] = best;
      d2[x] = best < 0 ? kInfiniteDistance : static_cast<float>((y - best) * (y - best));
    }
  }

  // Row pass: lower envelope of the parabolas (x - q)^2 + f(q) over the columns q with a finite f(q).
  s->v.resize(w);
  s->z.resize(static_cast<std::size_t>(w) + 1);
  for (int32_t y = 0; y < h; ++y) {
    const float* f = s->column_d2.data() + static_cast<std::size_t>(y) * w;
    float* out = dist2.row(y);
    int32_t* near = want_nearest ? nearest.row(y) : nullptr;
    int32_t k = -1;
    for (int32_t q = 0; q < w; ++q) {
      if (!std::isfinite(f[q])) continue;
      const double fq = static_cast<double>(f[q]) + static_cast<double>(q) * q;
      if (k < 0) {
        k = 0;
        s->v[0] = q;
        s->z[0] = -INFINITY;
        s->z[1] = INFINITY;
        continue;
      }
      // Pop parabolas hidden by the new one; z[0] = -inf stops the loop.
      double sx;
      while (true) {
        const int32_t p = s->v[k];
        sx = (fq - (static_cast<double>(f[p]) + static_cast<double>(p) * p)) / (2.0 * q - 2.0 * p);
        if (sx > s->z[k]) break;
        --k;
      }
      ++k;
      s->v[k] = q;
      s->z[k] = sx;
      s->z[k + 1] = INFINITY;
    }
    if (k < 0) {
      for (int32_t x = 0; x < w; ++x) out[x] = kInfiniteDistance;
      if (near)
        for (int32_t x = 0; x < w; ++x) near[x] = -1;
      continue;
    }
    int32_t j = 0;
    for (int32_t x = 0; x < w; ++x) {
      while (s->z[j + 1] < x) ++j;
      const int32_t p = s->v[j];
      const float dx = static_cast<float>(x - p);
      out[x] = dx * dx + f[p];
      if (near) near[x] = s->column_arg[static_cast<std::size_t>(y) * w + p] * w + p;
    }
  }
  return KernelStatus::kOk;
}

KernelStatus NearestPointDistance2d(Span<const Point2d> queries, Span<const Point2d> sources, double max_distance_m,
                                    PointSetScratch* s, Span<float> out) {
  if (out.size() != queries.size()) return KernelStatus::kInvalidArgument;
  if (sources.empty()) {
    for (float& d : out) d = kInfiniteDistance;
    return KernelStatus::kOk;
  }
  // Bucket grid over the sources' bounding box with about two sources per bucket.
  double minx = sources[0].x, maxx = minx, miny = sources[0].y, maxy = miny;
  for (const Point2d& p : sources) {
    minx = std::min(minx, p.x);
    maxx = std::max(maxx, p.x);
    miny = std::min(miny, p.y);
    maxy = std::max(maxy, p.y);
  }
  const double ex = maxx - minx, ey = maxy - miny;
  const double n = static_cast<double>(sources.size());
  double cell = std::sqrt(std::max(ex * ey, 1e-12) / std::max(n / 2.0, 1.0));
  cell = std::max({cell, std::max(ex, ey) / 1024.0, 1e-6});
  const int32_t gw = static_cast<int32_t>(std::floor(ex / cell)) + 1;
  const int32_t gh = static_cast<int32_t>(std::floor(ey / cell)) + 1;
  s->cell_start.assign(static_cast<std::size_t>(gw) * gh + 1, 0);
  s->bucket.resize(sources.size());
  s->order.resize(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const int32_t bx = std::min(gw - 1, static_cast<int32_t>((sources[i].x - minx) / cell));
    const int32_t by = std::min(gh - 1, static_cast<int32_t>((sources[i].y - miny) / cell));
    s->bucket[i] = by * gw + bx;
    ++s->cell_start[s->bucket[i] + 1];
  }
  for (std::size_t b = 1; b < s->cell_start.size(); ++b) s->cell_start[b] += s->cell_start[b - 1];
  // Counting sort of the sources by bucket (stable).
  s->cursor.assign(s->cell_start.begin(), s->cell_start.end() - 1);
  for (std::size_t i = 0; i < sources.size(); ++i) s->order[s->cursor[s->bucket[i]]++] = static_cast<int32_t>(i);
  const double cutoff2 = std::isfinite(max_distance_m) ? max_distance_m * max_distance_m : INFINITY;

  for (std::size_t qi = 0; qi < queries.size(); ++qi) {
    const Point2d q = queries[qi];
    const double fx = (q.x - minx) / cell, fy = (q.y - miny) / cell;
    const int64_t qx = static_cast<int64_t>(std::floor(fx)), qy = static_cast<int64_t>(std::floor(fy));
    // Rings needed to cover the whole bucket grid from the query's cell.
    const int64_t max_ring = std::max({std::abs(qx), std::abs(qy), std::abs(qx - (gw - 1)), std::abs(qy - (gh - 1))});
    double best2 = INFINITY;
    for (int64_t r = 0; r <= max_ring; ++r) {
      // Every point in ring r is at least (r - 1) * cell away (the query lies inside its own cell).
      const double lb = (r - 1) * cell;
      if (r > 0 && lb > 0 && lb * lb > std::min(best2, cutoff2)) break;
      const int64_t x0 = std::max<int64_t>(qx - r, 0), x1 = std::min<int64_t>(qx + r, gw - 1);
      const int64_t y0 = std::max<int64_t>(qy - r, 0), y1 = std::min<int64_t>(qy + r, gh - 1);
      auto scan = [&](int64_t bx, int64_t by) {
        const int32_t bucket = static_cast<int32_t>(by * gw + bx);
        for (int32_t t = s->cell_start[bucket]; t < s->cell_start[bucket + 1]; ++t) {
          const Point2d& p = sources[s->order[t]];
          const double dx = q.x - p.x, dy = q.y - p.y;
          const double d2 = dx * dx + dy * dy;
          if (d2 < best2) best2 = d2;
        }
      };
      for (int64_t by = y0; by <= y1; ++by) {
        if (by == qy - r || by == qy + r) {
          for (int64_t bx = x0; bx <= x1; ++bx) scan(bx, by);
        } else {
          if (qx - r >= 0 && qx - r < gw) scan(qx - r, by);
          if (r > 0 && qx + r >= 0 && qx + r < gw) scan(qx + r, by);
        }
      }
    }
    out[qi] = best2 <= cutoff2 ? static_cast<float>(std::sqrt(best2)) : kInfiniteDistance;
  }
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
