#include "src/gen/walkable_areas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "src/core/parallel.h"
#include "src/nav/navmesh.h"
#include "src/render/renderer.h"

namespace bn {

namespace {

constexpr float kBinM = 0.1f;

struct LevelAcc {
  double area = 0, area_y = 0;
};

// Bins of (area, area * height) -> merged levels of at least min_area.
std::vector<std::pair<float, double>> Levels(const std::map<int, LevelAcc>& bins, double min_area, float merge_m) {
  std::vector<std::pair<float, double>> levels;  // (height, area)
  double area = 0, area_y = 0;
  float last_y = -INFINITY;
  auto flush = [&] {
    if (area > 0) levels.emplace_back(static_cast<float>(area_y / area), area);
    area = area_y = 0;
  };
  for (const auto& [bin, acc] : bins) {
    if (acc.area < min_area) continue;
    const float y = static_cast<float>(acc.area_y / acc.area);
    if (y - last_y > merge_m) flush();
    area += acc.area;
    area_y += acc.area_y;
    last_y = y;
  }
  flush();
  return levels;
}

std::string Fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace

bool IsIndoor(const RenderScene& render, const Vec3f& p, float max_ceiling_m) {
  const float s = 0.5f, c = 0.8660254f;  // sin and cos of 30 degrees
  const Vec3f dirs[5] = {{0, 1, 0}, {s, c, 0}, {-s, c, 0}, {0, c, s}, {0, c, -s}};
  const Vec3f origin{p.x, p.y + 0.05f, p.z};
  int hits = 0;
  for (int i = 0; i < 5; ++i) {
    if (render.CastRay(origin, dirs[i], max_ceiling_m).hit) ++hits;
    if (hits >= 3) return true;
    if (hits + (4 - i) < 3) return false;
  }
  return false;
}

WalkableAreas AnalyzeWalkableAreas(const NavMesh& nav, const RenderScene& render, const WalkableAreaOptions& options) {
  WalkableAreas out;
  out.level_merge_m = options.level_merge_m;
  const NavMeshTriangles tris = nav.Triangles();
  const size_t n = tris.triangle_island.size();
  std::vector<float> area(n);
  std::vector<Vec3f> centre(n);
  std::vector<uint8_t> indoor(n, 0);
  ParallelFor(n, [&](size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t) {
      const Vec3f& a = tris.vertices[3 * t];
      const Vec3f& b = tris.vertices[3 * t + 1];
      const Vec3f& c = tris.vertices[3 * t + 2];
      area[t] = 0.5f * (b - a).Cross(c - a).Norm();
      centre[t] = (a + b + c) * (1.f / 3.f);
      indoor[t] = IsIndoor(render, centre[t], options.max_ceiling_m);
    }
  });
  double total_indoor = 0;
  for (size_t t = 0; t < n; ++t) total_indoor += indoor[t] ? area[t] : 0.0;
  out.roofed = total_indoor >= options.island_min_area_m2;

  out.islands.resize(static_cast<size_t>(nav.NumIslands()));
  std::vector<std::map<int, LevelAcc>> bins(out.islands.size());
  for (size_t i = 0; i < out.islands.size(); ++i) {
    out.islands[i].id = static_cast<int>(i);
    out.islands[i].min_y = INFINITY;
    out.islands[i].max_y = -INFINITY;
    out.islands[i].radius_m = nav.IslandRadius(static_cast<int>(i));
  }
  for (size_t t = 0; t < n; ++t) {
    const int id = tris.triangle_island[t];
    if (id < 0 || static_cast<size_t>(id) >= out.islands.size()) continue;
    WalkableIsland& island = out.islands[static_cast<size_t>(id)];
    island.area_m2 += area[t];
    for (int k = 0; k < 3; ++k) {
      island.min_y = std::min(island.min_y, tris.vertices[3 * t + k].y);
      island.max_y = std::max(island.max_y, tris.vertices[3 * t + k].y);
    }
    if (out.roofed && !indoor[t]) continue;
    island.indoor_area_m2 += area[t];
    LevelAcc& acc = bins[static_cast<size_t>(id)][static_cast<int>(std::floor(centre[t].y / kBinM))];
    acc.area += area[t];
    acc.area_y += static_cast<double>(area[t]) * centre[t].y;
  }

  struct Level {
    float y;
    double area;
    int island;
  };
  std::vector<Level> all;
  for (size_t i = 0; i < out.islands.size(); ++i) {
    WalkableIsland& island = out.islands[i];
    if (!(island.min_y <= island.max_y)) island.min_y = island.max_y = 0;
    for (const auto& [y, a] : Levels(bins[i], options.island_min_area_m2, options.level_merge_m)) {
      island.levels.push_back(y);
      all.push_back({y, a, static_cast<int>(i)});
    }
    island.eligible = !island.levels.empty() && island.indoor_area_m2 >= options.island_min_area_m2;
  }
  std::sort(all.begin(), all.end(), [](const Level& a, const Level& b) { return a.y < b.y; });
  double area_y = 0;
  float last_y = -INFINITY;
  for (const Level& l : all) {
    if (out.storeys.empty() || l.y - last_y > options.level_merge_m) {
      if (!out.storeys.empty()) out.storeys.back().floor_y = static_cast<float>(area_y / out.storeys.back().area_m2);
      out.storeys.emplace_back();
      area_y = 0;
    }
    Storey& s = out.storeys.back();
    s.area_m2 += l.area;
    area_y += l.area * l.y;
    if (std::find(s.islands.begin(), s.islands.end(), l.island) == s.islands.end()) s.islands.push_back(l.island);
    last_y = l.y;
  }
  if (!out.storeys.empty()) out.storeys.back().floor_y = static_cast<float>(area_y / out.storeys.back().area_m2);
  for (size_t s = 0; s + 1 < out.storeys.size(); ++s) {
    bool shared = false;
    for (int i : out.storeys[s].islands) {
      const auto& next = out.storeys[s + 1].islands;
      shared = shared || std::find(next.begin(), next.end(), i) != next.end();
    }
    out.connected.push_back(shared);
  }
  return out;
}

int WalkableAreas::StoreyOf(float y) const {
  int best = -1;
  for (size_t s = 0; s < storeys.size(); ++s) {
    if (storeys[s].floor_y <= y + level_merge_m) best = static_cast<int>(s);
  }
  return best;
}

bool WalkableAreas::OnIslandLevel(int island, float y) const {
  if (island < 0 || static_cast<size_t>(island) >= islands.size()) return false;
  for (float level : islands[static_cast<size_t>(island)].levels) {
    if (std::fabs(y - level) <= level_merge_m) return true;
  }
  return false;
}

std::vector<int> WalkableAreas::EligibleIslands() const {
  std::vector<int> ids;
  for (const WalkableIsland& i : islands) {
    if (i.eligible) ids.push_back(i.id);
  }
  return ids;
}

std::string DescribeStoreys(const WalkableAreas& areas) {
  std::string s = std::to_string(areas.storeys.size()) + (areas.storeys.size() == 1 ? " storey" : " storeys");
  if (!areas.roofed) s += " (no ceiling or roof above any walkable area: every area counts as indoor)";
  for (size_t i = 0; i < areas.storeys.size(); ++i) {
    const Storey& st = areas.storeys[i];
    s += std::string(i ? "; " : ": ") + "floor y " + Fixed(st.floor_y, 2) + " (" + Fixed(st.area_m2, 1) + " m2, island";
    s += st.islands.size() == 1 ? " " : "s ";
    for (size_t k = 0; k < st.islands.size(); ++k) s += (k ? "," : "") + std::to_string(st.islands[k]);
    s += ")";
  }
  for (size_t i = 0; i < areas.connected.size(); ++i) {
    s += "; storeys " + std::to_string(i) + "-" + std::to_string(i + 1) +
         (areas.connected[i]
              ? " connected by the navmesh (stairs or a ramp)"
              : " not connected by the navmesh (no stairs the agent can climb): geodesics stay on a storey");
  }
  return s;
}

std::string DescribeIslands(const WalkableAreas& areas) {
  std::string s;
  for (const WalkableIsland& i : areas.islands) {
    s += "  island " + std::to_string(i.id) + ": " + Fixed(i.area_m2, 1) + " m2 (" + Fixed(i.indoor_area_m2, 1) +
         " m2 indoor), height " + Fixed(i.min_y, 2) + ".." + Fixed(i.max_y, 2) + " m, radius " + Fixed(i.radius_m, 2) +
         " m, ";
    if (i.levels.empty()) {
      s += "no storey floor";
    } else {
      s += "floor";
      for (size_t k = 0; k < i.levels.size(); ++k) s += (k ? ", y " : " y ") + Fixed(i.levels[k], 2);
    }
    s += i.eligible ? " -> starts and view points\n" : " -> not used\n";
  }
  return s;
}

}  // namespace bn
