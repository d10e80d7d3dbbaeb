#include "src/sim/fpe_controller.h"

#include <algorithm>
#include <cmath>

#include "src/sim/kernel_check.h"

namespace bn {

namespace k = bn::kernels;

namespace {

// Habitat yaw convention: forward = (-sin yaw, -cos yaw) in the mapper's (x, y).
double YawTowards(double dx, double dy) { return std::atan2(-dx, -dy); }

double WrapAngle(double a) {
  while (a >= M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

// Marks every controller cell whose centre lies within radius_m of p as bumped (blocked).
void BumpDisc(const k::Point2d& p, double radius_m, MapControllerState* s) {
  const k::GridGeometry& g = s->grid;
  if (s->flags.empty()) return;
  const int32_t r = static_cast<int32_t>(std::ceil(radius_m / g.resolution_m)) + 1;
  const int32_t cx = g.CellX(p.x), cy = g.CellY(p.y);
  for (int32_t y = cy - r; y <= cy + r; ++y) {
    for (int32_t x = cx - r; x <= cx + r; ++x) {
      if (!g.Contains(x, y)) continue;
      const double dx = g.CenterX(x) - p.x, dy = g.CenterY(y) - p.y;
      if (dx * dx + dy * dy <= radius_m * radius_m)
        s->flags[static_cast<size_t>(y) * g.width + x] |= MapControllerState::kBumped;
    }
  }
}

// A* weights for one blocking radius: blocked (0) when bumped or (not visited and) closer than blocked_m to an
// obstacle; known free space is cheap, unknown space passable but dearer; both cost more near obstacles.
void BuildWeights(const MapControllerParams& p, const MapControllerState& s, double blocked_m,
                  std::vector<int32_t>* out) {
  out->resize(s.flags.size());
  const double span = std::max(1e-6, p.clearance_m - p.blocked_radius_m);
  for (size_t i = 0; i < s.flags.size(); ++i) {
    const uint8_t f = s.flags[i];
    const double d = s.clearance_m[i];
    if ((f & MapControllerState::kBumped) || (!(f & MapControllerState::kVisited) && d < blocked_m)) {
      (*out)[i] = 0;
      continue;
    }
    const double near = std::max(0.0, p.clearance_m - d) / span;
    (*out)[i] = ((f & (MapControllerState::kKnown | MapControllerState::kVisited)) ? 2 : 8) +
                static_cast<int32_t>(std::lround(20.0 * std::min(near, 1.0)));
  }
}

}  // namespace

void ResetMapController(MapControllerState* s) {
  s->grid = {};
  s->clearance_m.clear();
  s->flags.clear();
  s->collisions_since_plan = 0;
  s->collisions = 0;
}

void MapControllerOnPlan(const MapControllerParams& p, const FpeEpisodeMap& map, MapControllerState* s,
                         MapControllerScratch* scratch) {
  const k::GridGeometry& fine = map.fine;
  const int32_t f = std::max(1, p.cell_factor);
  k::GridGeometry& g = s->grid;
  g.origin_x_m = fine.origin_x_m;
  g.origin_y_m = fine.origin_y_m;
  g.resolution_m = fine.resolution_m * f;
  g.width = (fine.width + f - 1) / f;
  g.height = (fine.height + f - 1) / f;
  s->collisions_since_plan = 0;

  // Planar distance of every fine cell to the nearest observed obstacle column (collisions included: they
  // were written into the fine map as obstacles).
  const size_t cells = fine.cell_count();
  scratch->seeds.resize(cells);
  for (size_t i = 0; i < cells; ++i) scratch->seeds[i] = std::isfinite(map.obstacle_min_h[i]) ? 1 : 0;
  scratch->dist2.resize(cells);
  BN_KERNEL_CHECK(k::EuclideanDistanceTransform(
      k::ConstGridView<uint8_t>(scratch->seeds.data(), fine.width, fine.height), &scratch->edt,
      k::GridView<float>(scratch->dist2.data(), fine.width, fine.height), {}));

  s->clearance_m.assign(g.cell_count(), 0.f);
  s->flags.assign(g.cell_count(), 0);
  for (int32_t cy = 0; cy < g.height; ++cy) {
    for (int32_t cx = 0; cx < g.width; ++cx) {
      float d2 = k::kInfiniteDistance;
      uint8_t flags = 0;
      for (int32_t y = cy * f; y < std::min(fine.height, (cy + 1) * f); ++y) {
        for (int32_t x = cx * f; x < std::min(fine.width, (cx + 1) * f); ++x) {
          const size_t i = static_cast<size_t>(y) * fine.width + x;
          d2 = std::min(d2, scratch->dist2[i]);
          if (!std::isnan(map.nav_h[i])) flags |= MapControllerState::kKnown;
          if (!std::isnan(map.traj_h[i])) flags |= MapControllerState::kVisited;
        }
      }
      const size_t c = static_cast<size_t>(cy) * g.width + cx;
      s->clearance_m[c] = static_cast<float>(std::sqrt(static_cast<double>(d2)) * fine.resolution_m);
      s->flags[c] = flags;
    }
  }
}

void MapControllerOnCollision(const MapControllerParams& p, const k::MapCameraPose& cam, const k::HeightBands& bands,
                              MapControllerState* s, FpeEpisodeMap* map) {
  ++s->collisions_since_plan;
  ++s->collisions;
  const k::Point2d bump{cam.x_m - std::sin(cam.yaw_rad) * p.bump_ahead_m,
                        cam.y_m - std::cos(cam.yaw_rad) * p.bump_ahead_m};
  BumpDisc(bump, p.bump_radius_m, s);
  // The fine map gets an obstacle column at the obstacle band's floor, so the obstacle mask and the frontier
  // labels of later plans (and the next controller grid) see it like a low obstacle point.
  const k::GridGeometry& g = map->fine;
  const int32_t r = static_cast<int32_t>(std::ceil(p.bump_radius_m / g.resolution_m));
  const int32_t cx = g.CellX(bump.x), cy = g.CellY(bump.y);
  for (int32_t y = cy - r; y <= cy + r; ++y) {
    for (int32_t x = cx - r; x <= cx + r; ++x) {
      if (!g.Contains(x, y)) continue;
      const double dx = g.CenterX(x) - bump.x, dy = g.CenterY(y) - bump.y;
      if (dx * dx + dy * dy > p.bump_radius_m * p.bump_radius_m) continue;
      float& o = map->obstacle_min_h[static_cast<size_t>(y) * g.width + x];
      o = std::min(o, bands.obstacle_min_h);
    }
  }
}

MapControllerDecision MapControllerStep(const MapControllerParams& p, const k::MapCameraPose& cam, const k::Point2d& wp,
                                        MapControllerState* s, MapControllerScratch* scratch) {
  MapControllerDecision d;
  const double dx = wp.x - cam.x_m, dy = wp.y - cam.y_m;
  if (std::sqrt(dx * dx + dy * dy) < p.goal_radius_m) return d;  // STOP: the waypoint is reached
  if (s->collisions_since_plan > p.max_collisions_per_plan || s->flags.empty()) {
    d.error = true;
    return d;
  }
  const k::GridGeometry& g = s->grid;
  const k::Cell start{g.ClampedCellX(cam.x_m), g.ClampedCellY(cam.y_m)};
  size_t len = 0;
  // First with the clearance radius; when that walls the agent in, only cells holding obstacles block.
  for (const double blocked_m : {p.blocked_radius_m, 0.5 * g.resolution_m}) {
    BuildWeights(p, *s, blocked_m, &scratch->weights);
    auto& ws = scratch->weights;
    // Waypoints often hug obstacles (an approach target lies within 0.1 m of the object): aim at the passable
    // cell nearest to it inside the STOP radius instead, when there is one.
    k::Cell goal{g.ClampedCellX(wp.x), g.ClampedCellY(wp.y)};
    if (ws[static_cast<size_t>(goal.y) * g.width + goal.x] == 0) {
      const double reach = p.goal_radius_m - 0.5 * g.resolution_m;
      const int32_t r = static_cast<int32_t>(std::ceil(reach / g.resolution_m));
      double best = reach * reach;
      for (int32_t y = goal.y - r; y <= goal.y + r; ++y) {
        for (int32_t x = goal.x - r; x <= goal.x + r; ++x) {
          if (!g.Contains(x, y) || ws[static_cast<size_t>(y) * g.width + x] == 0) continue;
          const double ex = g.CenterX(x) - wp.x, ey = g.CenterY(y) - wp.y;
          if (ex * ex + ey * ey < best) {
            best = ex * ex + ey * ey;
            goal = {x, y};
          }
        }
      }
    }
    // The own cell and the goal cell are always enterable.
    int32_t& w_start = ws[static_cast<size_t>(start.y) * g.width + start.x];
    w_start = std::max(w_start, 1);
    int32_t& w_goal = ws[static_cast<size_t>(goal.y) * g.width + goal.x];
    w_goal = std::max(w_goal, 1);
    scratch->path.resize(g.cell_count());
    k::AStarStats stats;
    BN_KERNEL_CHECK(k::AStarPathfinding(k::ConstGridView<int32_t>(ws.data(), g.width, g.height), start, goal, p.astar,
                                        &scratch->astar, scratch->path, &len, &stats));
    if (len > 0) break;
  }
  if (len == 0) {
    d.error = true;
    return d;
  }
  // Steer at a path cell a few ahead (its centre), or at the waypoint itself near the end of the path.
  k::Point2d aim = wp;
  if (len > static_cast<size_t>(p.lookahead_cells)) {
    const k::Cell c = scratch->path[static_cast<size_t>(p.lookahead_cells)];
    aim = {g.CenterX(c.x), g.CenterY(c.y)};
  }
  const double err = WrapAngle(YawTowards(aim.x - cam.x_m, aim.y - cam.y_m) - cam.yaw_rad);
  const double tol = p.heading_tolerance_deg * M_PI / 180.0;
  if (err > tol) {
    d.action = Action::kTurnLeft;  // positive yaw turns left
  } else if (err < -tol) {
    d.action = Action::kTurnRight;
  } else {
    d.action = Action::kMoveForward;
  }
  return d;
}

}  // namespace bn
