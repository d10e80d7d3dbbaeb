#include "kernels/map_layers.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bn::kernels {

KernelStatus ValidateFineLayers(const FineLayers& l) {
  const GridGeometry& g = l.geometry;
  if (!(g.resolution_m > 0) || g.width <= 0 || g.height <= 0) return KernelStatus::kInvalidArgument;
  auto ok = [&](auto v) {
    return v.data != nullptr && v.width == g.width && v.height == g.height && v.stride >= v.width;
  };
  if (!ok(l.obstacle_min_h) || !ok(l.nav_h) || !ok(l.nav_count) || !ok(l.explored))
    return KernelStatus::kInvalidArgument;
  return KernelStatus::kOk;
}

void ResetFineLayers(const FineLayers& l) {
  FillGrid(l.obstacle_min_h, std::numeric_limits<float>::infinity());
  FillGrid(l.nav_h, std::numeric_limits<float>::quiet_NaN());
  FillGrid(l.nav_count, 0);
  FillGrid(l.explored, 0);
}

void AccumulateScenePoints(Span<const Point3f> points, const HeightBands& b, const FineLayers& l,
                           SceneUpdateStats* stats) {
  SceneUpdateStats st;
  const GridGeometry& g = l.geometry;
  const double inv_res = 1.0 / g.resolution_m;
  for (const Point3f& p : points) {
    if (!(p.h > b.scene_min_h && p.h < b.ceiling_h)) continue;
    const double fx = std::floor((p.x - g.origin_x_m) * inv_res);
    const double fy = std::floor((p.y - g.origin_y_m) * inv_res);
    if (fx < 0 || fy < 0 || fx >= g.width || fy >= g.height) {
      ++st.outside_grid;
      continue;
    }
    const int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
    l.explored(ix, iy) = 1;
    ++st.explored_points;
    if (p.h > b.obstacle_min_h) {
      float& z = l.obstacle_min_h(ix, iy);
      if (p.h < z) z = p.h;
      ++st.obstacle_points;
    }
  }
  if (stats) *stats = st;
}

void AccumulateNavigableRays(Span<const Point3f> frame_points, double agent_x_m, double agent_y_m, const HeightBands& b,
                             const NavRayParams& params, NavRayScratch* s, const FineLayers& l, NavRayStats* stats) {
  NavRayStats st;
  // Standing height: mean of the seed heights (numpy mean over float32 -> accumulate in double).
  double sum_h = 0;
  float min_x = static_cast<float>(agent_x_m), max_x = min_x, min_y = static_cast<float>(agent_y_m), max_y = min_y;
  for (const Point3f& p : frame_points) {
    if (p.h < b.nav_seed_max_h) {
      sum_h += p.h;
      ++st.seeds;
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
  }
  const double standing_h =
      st.seeds > 0 ? static_cast<double>(static_cast<float>(sum_h / st.seeds)) : b.default_standing_h;
  st.standing_h = static_cast<float>(standing_h);
  const int32_t n = std::max<int32_t>(params.samples_per_ray, 1);
  const float v = params.frame_voxel_m;

  // Every sample lies in the convex hull of the agent and the seeds, so the voxel indices lie in a box known
  // in advance (one voxel of margin for float rounding): a dense box of ordinals when it is small enough,
  // else the hash (VoxelIndex). Voxel sums are kept by ordinal, i.e. in first-touch order.
  const int64_t bx0 = static_cast<int64_t>(std::floor(min_x / v)) - 1,
                bx1 = static_cast<int64_t>(std::floor(max_x / v)) + 1;
  const int64_t by0 = static_cast<int64_t>(std::floor(min_y / v)) - 1,
                by1 = static_cast<int64_t>(std::floor(max_y / v)) + 1;
  const int64_t bh0 = static_cast<int64_t>(std::floor(static_cast<float>(b.nav_band_min_h) / v)) - 1;
  const int64_t bh1 = static_cast<int64_t>(std::floor(static_cast<float>(b.nav_band_max_h) / v)) + 1;
  const int64_t bw = bx1 - bx0 + 1, bhgt = by1 - by0 + 1, bl = bh1 - bh0 + 1;
  const bool dense = st.seeds > 0 && bw > 0 && bhgt > 0 && bl > 0 && bw * bhgt * bl <= (int64_t{1} << 22);
  if (dense && s->dense_ordinal.size() < static_cast<std::size_t>(bw * bhgt * bl)) {
    s->dense_ordinal.assign(static_cast<std::size_t>(bw * bhgt * bl), -1);
  }
  s->dense_cells.clear();
  ClearVoxelIndex(&s->index);
  std::vector<NavRayScratch::Sum>& sums = s->sums;
  int32_t voxels = 0;
  // Order-free sums need exact partial sums (fewer than 2^28 samples per voxel).
  const ExactRange exact_range = ExactRangeOf(v);
  const bool exact_allowed = static_cast<double>(st.seeds) * n < std::ldexp(1.0, 27);

  // Per seed: the samples are computed in small arrays the compiler can vectorise. Voxels away from the
  // mapper frame's zero planes add each sample as it comes; the others sum consecutive samples in the same
  // voxel first and add the run, exactly as the seed's grouping does (a run never spans two batches).
  constexpr int32_t kMaxBatch = 64;
  double px[kMaxBatch], py[kMaxBatch], ph[kMaxBatch];
  int64_t kx[kMaxBatch], ky[kMaxBatch], kh[kMaxBatch];
  float fx[kMaxBatch], fy[kMaxBatch], fh[kMaxBatch];
  const double div = n > 1 ? static_cast<double>(n - 1) : 1.0;
  const double band_min = b.nav_band_min_h, band_max = b.nav_band_max_h;
  for (const Point3f& seed : frame_points) {
    if (!(seed.h < b.nav_seed_max_h)) continue;
    // np.linspace(a, b, n): k * ((b - a) / (n - 1)) + a, the last sample exactly b.
    const double ax = agent_x_m, ay = agent_y_m, ah = standing_h;
    const double sx = (static_cast<double>(seed.x) - ax) / div, sy = (static_cast<double>(seed.y) - ay) / div,
                 sh = (static_cast<double>(seed.h) - ah) / div;
    for (int32_t k0 = 0; k0 < n; k0 += kMaxBatch) {
      const int32_t m = std::min(kMaxBatch, n - k0);
      for (int32_t j = 0; j < m; ++j) {
        const double k = static_cast<double>(k0 + j);
        px[j] = k * sx + ax;
        py[j] = k * sy + ay;
        ph[j] = k * sh + ah;
      }
      if (k0 + m == n && n > 1) {
        px[m - 1] = seed.x;
        py[m - 1] = seed.y;
        ph[m - 1] = seed.h;
      }
      // Open3D voxelises float32 positions: floor(p / v) in float32.
      for (int32_t j = 0; j < m; ++j) {
        fx[j] = static_cast<float>(px[j]);
        fy[j] = static_cast<float>(py[j]);
        fh[j] = static_cast<float>(ph[j]);
        kx[j] = static_cast<int64_t>(std::floor(fx[j] / v));
        ky[j] = static_cast<int64_t>(std::floor(fy[j] / v));
        kh[j] = static_cast<int64_t>(std::floor(fh[j] / v));
      }
      int32_t run = -1;  // ordinal of the pending run of a grouped voxel
      double rx = 0, ry = 0, rh = 0;
      auto flush = [&] {
        if (run < 0) return;
        NavRayScratch::Sum& a = sums[static_cast<std::size_t>(run)];
        a.x += rx;
        a.y += ry;
        a.h += rh;
        rx = ry = rh = 0;
        run = -1;
      };
      for (int32_t j = 0; j < m; ++j) {
        if (!(ph[j] > band_min && ph[j] < band_max)) continue;
        ++st.samples_kept;
        int32_t o;
        if (dense) {
          const int64_t cell = ((kx[j] - bx0) * bhgt + (ky[j] - by0)) * bl + (kh[j] - bh0);
          int32_t& slot = s->dense_ordinal[static_cast<std::size_t>(cell)];
          if (slot < 0) {
            slot = voxels;
            s->dense_cells.push_back(static_cast<int32_t>(cell));
          }
          o = slot;
        } else {
          o = FindOrAddVoxel(&s->index, PackVoxelKey(kx[j], ky[j], kh[j]));
        }
        if (o == voxels) {
          ++voxels;
          if (sums.size() < static_cast<std::size_t>(voxels)) {
            sums.resize(static_cast<std::size_t>(voxels));
            s->partials.resize(4 * static_cast<std::size_t>(voxels));
          }
          for (int q = 0; q < 4; ++q)
            s->partials[static_cast<std::size_t>(4 * o + q)] = NavRayScratch::Partial{0, 0, 0, 0};
          const bool exact = exact_allowed && exact_range.Exact(static_cast<float>(kx[j])) &&
                             exact_range.Exact(static_cast<float>(ky[j])) &&
                             exact_range.Exact(static_cast<float>(kh[j]));
          sums[static_cast<std::size_t>(o)] = NavRayScratch::Sum{0, 0, 0, 0, exact ? 1 : 0};
        }
        NavRayScratch::Sum& a = sums[static_cast<std::size_t>(o)];
        if (a.exact) {
          flush();
          // Consecutive samples mostly share a voxel: spreading them over four partial sums (merged at
          // the end; exact sums in any order) keeps the additions from waiting on each other's stores.
          NavRayScratch::Partial& q = s->partials[static_cast<std::size_t>(4 * o + (j & 3))];
          q.x += fx[j];
          q.y += fy[j];
          q.h += fh[j];
          q.count += 1;
        } else {
          a.count += 1;
          if (o != run) {
            flush();
            run = o;
          }
          rx += fx[j];
          ry += fy[j];
          rh += fh[j];
        }
      }
      flush();
    }
  }

  const GridGeometry& g = l.geometry;
  for (int32_t o = 0; o < voxels; ++o) {
    NavRayScratch::Sum& a = sums[static_cast<std::size_t>(o)];
    if (a.exact) {
      for (int q = 0; q < 4; ++q) {
        const NavRayScratch::Partial& p = s->partials[static_cast<std::size_t>(4 * o + q)];
        a.x += p.x;
        a.y += p.y;
        a.h += p.h;
        a.count += p.count;
      }
    }
    const double c = a.count;
    const float mx = static_cast<float>(a.x / c);
    const float my = static_cast<float>(a.y / c);
    const float mh = static_cast<float>(a.h / c);
    ++st.voxels;
    const double cfx = std::floor((mx - g.origin_x_m) / g.resolution_m);
    const double cfy = std::floor((my - g.origin_y_m) / g.resolution_m);
    if (cfx < 0 || cfy < 0 || cfx >= g.width || cfy >= g.height) {
      ++st.outside_grid;
      continue;
    }
    const int32_t ix = static_cast<int32_t>(cfx), iy = static_cast<int32_t>(cfy);
    uint16_t& cnt = l.nav_count(ix, iy);
    float& h = l.nav_h(ix, iy);
    if (cnt == 0 || std::isnan(h)) {
      h = mh;
      cnt = 1;
    } else if (cnt < 65535) {
      ++cnt;
      h += (mh - h) / static_cast<float>(cnt);
    }
  }
  for (int32_t cell : s->dense_cells) s->dense_ordinal[static_cast<std::size_t>(cell)] = -1;
  if (stats) *stats = st;
}

bool MarkTrajectory(const MapCameraPose& camera, const GridGeometry& g, GridView<float> traj_h) {
  Cell c;
  if (!PointToCell(g, camera.x_m, camera.y_m, 0.0, &c) || !traj_h.contains(c.x, c.y)) return false;
  traj_h(c.x, c.y) = static_cast<float>(camera.h_m);
  return true;
}

KernelStatus CollectNavigableCells(ConstGridView<float> nav_h, Span<int32_t> cells_out, std::size_t* count) {
  std::size_t n = 0;
  for (int32_t y = 0; y < nav_h.height; ++y) {
    const float* r = nav_h.row(y);
    for (int32_t x = 0; x < nav_h.width; ++x) {
      if (std::isnan(r[x])) continue;
      if (n >= cells_out.size()) {
        *count = 0;
        return KernelStatus::kBufferTooSmall;
      }
      cells_out[n++] = y * nav_h.width + x;
    }
  }
  *count = n;
  return KernelStatus::kOk;
}

CellBounds NavigableBounds(ConstGridView<float> nav_h, ConstGridView<float> obstacle_min_h, bool include_obstacles) {
  CellBounds b;
  for (int32_t y = 0; y < nav_h.height; ++y) {
    for (int32_t x = 0; x < nav_h.width; ++x) {
      const bool nav = !std::isnan(nav_h(x, y));
      const bool obst = include_obstacles && !obstacle_min_h.empty() && std::isfinite(obstacle_min_h(x, y));
      if (nav || obst) b.Extend(x, y);
    }
  }
  return b;
}

}  // namespace bn::kernels
