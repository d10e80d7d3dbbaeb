#include "kernels/map_layers.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bn::kernels {

KernelStatus ValidateFineLayers(const FineLayers& l) {
  const GridGeometry& g = l.geometry;
  if (!(g.resolution_m > 0) || g.width <= 0 || g.height <= 0) return KernelStatus::kInvalidArgument;
  auto ok = [&](auto v) { return v.data != nullptr && v.width == g.width && v.height == g.height && v.stride >= v.width; };
  if (!ok(l.obstacle_min_h) || !ok(l.nav_h) || !ok(l.nav_count) || !ok(l.explored)) return KernelStatus::kInvalidArgument;
  return KernelStatus::kOk;
}

void ResetFineLayers(const FineLayers& l) {
  FillGrid(l.obstacle_min_h, std::numeric_limits<float>::infinity());
  FillGrid(l.nav_h, std::numeric_limits<float>::quiet_NaN());
  FillGrid(l.nav_count, 0);
  FillGrid(l.explored, 0);
}

void AccumulateScenePoints(Span<const Point3f> points, const HeightBands& b, const FineLayers& l, SceneUpdateStats* stats) {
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

namespace {

constexpr int64_t kKeyBias = int64_t{1} << 20;
constexpr int64_t kKeyMask = (int64_t{1} << 21) - 1;
constexpr int64_t kEmptyKey = -1;

int64_t PackKey(int64_t ix, int64_t iy, int64_t ih) {
  return ((ix + kKeyBias) & kKeyMask) | (((iy + kKeyBias) & kKeyMask) << 21) | (((ih + kKeyBias) & kKeyMask) << 42);
}

uint64_t HashKey(int64_t k) {
  uint64_t x = static_cast<uint64_t>(k);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

void ClearTable(NavRayScratch* s) {
  for (int32_t slot : s->used) s->keys[slot] = kEmptyKey;
  s->used.clear();
}

void InitTable(NavRayScratch* s, std::size_t capacity) {
  s->keys.assign(capacity, kEmptyKey);
  s->sum_x.assign(capacity, 0);
  s->sum_y.assign(capacity, 0);
  s->sum_h.assign(capacity, 0);
  s->count.assign(capacity, 0);
  s->used.clear();
  s->used.reserve(capacity / 2);
}

int32_t FindOrInsert(NavRayScratch* s, int64_t key) {
  const std::size_t mask = s->keys.size() - 1;
  std::size_t i = HashKey(key) & mask;
  while (true) {
    if (s->keys[i] == key) return static_cast<int32_t>(i);
    if (s->keys[i] == kEmptyKey) {
      s->keys[i] = key;
      s->sum_x[i] = s->sum_y[i] = s->sum_h[i] = 0;
      s->count[i] = 0;
      s->used.push_back(static_cast<int32_t>(i));
      return static_cast<int32_t>(i);
    }
    i = (i + 1) & mask;
  }
}

// Doubles the table, keeping the insertion order of the used slots.
void Grow(NavRayScratch* s) {
  NavRayScratch old;
  std::swap(old, *s);
  InitTable(s, old.keys.size() * 2);
  for (int32_t slot : old.used) {
    const int32_t j = FindOrInsert(s, old.keys[slot]);
    s->sum_x[j] = old.sum_x[slot];
    s->sum_y[j] = old.sum_y[slot];
    s->sum_h[j] = old.sum_h[slot];
    s->count[j] = old.count[slot];
  }
}

}  // namespace

void AccumulateNavigableRays(Span<const Point3f> frame_points, double agent_x_m, double agent_y_m, const HeightBands& b,
                             const NavRayParams& params, NavRayScratch* s, const FineLayers& l, NavRayStats* stats) {
  NavRayStats st;
  if (s->keys.empty() || (s->keys.size() & (s->keys.size() - 1)) != 0) InitTable(s, 4096);
  ClearTable(s);

  // Standing height: mean of the seed heights (numpy mean over float32 -> accumulate in double).
  double sum_h = 0;
  for (const Point3f& p : frame_points) {
    if (p.h < b.nav_seed_max_h) {
      sum_h += p.h;
      ++st.seeds;
    }
  }
  const double standing_h = st.seeds > 0 ? static_cast<double>(static_cast<float>(sum_h / st.seeds)) : b.default_standing_h;
  st.standing_h = static_cast<float>(standing_h);
  const int32_t n = std::max<int32_t>(params.samples_per_ray, 1);
  const float v = params.frame_voxel_m;

  for (const Point3f& seed : frame_points) {
    if (!(seed.h < b.nav_seed_max_h)) continue;
    // np.linspace(a, b, n): a + k * ((b - a) / (n - 1)), the last sample exactly b.
    const double ax = agent_x_m, ay = agent_y_m, ah = standing_h;
    const double dx = (static_cast<double>(seed.x) - ax), dy = (static_cast<double>(seed.y) - ay),
                 dh = (static_cast<double>(seed.h) - ah);
    const double div = n > 1 ? static_cast<double>(n - 1) : 1.0;
    const double sx = dx / div, sy = dy / div, sh = dh / div;
    for (int32_t k = 0; k < n; ++k) {
      double px, py, ph;
      if (k == n - 1 && n > 1) {
        px = seed.x;
        py = seed.y;
        ph = seed.h;
      } else {
        px = k * sx + ax;
        py = k * sy + ay;
        ph = k * sh + ah;
      }
      if (!(ph > b.nav_band_min_h && ph < b.nav_band_max_h)) continue;
      ++st.samples_kept;
      // Open3D voxelises float32 positions: floor(p / v) in float32.
      const float fx = static_cast<float>(px), fy = static_cast<float>(py), fh = static_cast<float>(ph);
      const int64_t kx = static_cast<int64_t>(std::floor(fx / v));
      const int64_t ky = static_cast<int64_t>(std::floor(fy / v));
      const int64_t kh = static_cast<int64_t>(std::floor(fh / v));
      if (s->used.size() * 2 >= s->keys.size()) Grow(s);
      const int32_t slot = FindOrInsert(s, PackKey(kx, ky, kh));
      s->sum_x[slot] += fx;
      s->sum_y[slot] += fy;
      s->sum_h[slot] += fh;
      s->count[slot] += 1;
    }
  }

  const GridGeometry& g = l.geometry;
  for (int32_t slot : s->used) {
    const double c = s->count[slot];
    const float mx = static_cast<float>(s->sum_x[slot] / c);
    const float my = static_cast<float>(s->sum_y[slot] / c);
    const float mh = static_cast<float>(s->sum_h[slot] / c);
    ++st.voxels;
    const double fx = std::floor((mx - g.origin_x_m) / g.resolution_m);
    const double fy = std::floor((my - g.origin_y_m) / g.resolution_m);
    if (fx < 0 || fy < 0 || fx >= g.width || fy >= g.height) {
      ++st.outside_grid;
      continue;
    }
    const int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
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
