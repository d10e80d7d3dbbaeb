#include "src/sim/fpe_controller.h"

#include <algorithm>
#include <cmath>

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

void BlockPoint(const k::Point2d& p, MapControllerState* s) {
  if (s->weights.empty()) return;
  const int32_t ix = s->grid.CellX(p.x), iy = s->grid.CellY(p.y);
  if (!s->grid.Contains(ix, iy)) return;
  s->weights[static_cast<size_t>(iy) * s->grid.width + ix] = 0;
}

}  // namespace

void ResetMapController(MapControllerState* s) {
  s->grid = {};
  s->weights.clear();
  s->bumps.clear();
  s->collisions_since_plan = 0;
}

void MapControllerOnPlan(const FpePlanResult& plan, MapControllerState* s) {
  s->grid = plan.plan_grid;
  s->weights.assign(plan.plan_weights.begin(), plan.plan_weights.end());
  for (const k::Point2d& b : s->bumps) BlockPoint(b, s);
  s->collisions_since_plan = 0;
}

void MapControllerOnCollision(const MapControllerParams& p, const k::MapCameraPose& cam, const k::HeightBands& bands,
                              MapControllerState* s, FpeEpisodeMap* map) {
  ++s->collisions_since_plan;
  const k::Point2d bump{cam.x_m - std::sin(cam.yaw_rad) * p.bump_ahead_m, cam.y_m - std::cos(cam.yaw_rad) * p.bump_ahead_m};
  s->bumps.push_back(bump);
  BlockPoint(bump, s);
  // The fine map gets an obstacle column at the obstacle band's floor, so the obstacle mask and the
  // frontier labels of later plans see it like a low obstacle point.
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
  if (s->collisions_since_plan > p.max_collisions_per_plan || s->weights.empty()) {
    d.error = true;
    return d;
  }
  const k::GridGeometry& g = s->grid;
  const k::Cell start{g.ClampedCellX(cam.x_m), g.ClampedCellY(cam.y_m)};
  const k::Cell goal{g.ClampedCellX(wp.x), g.ClampedCellY(wp.y)};
  // The own cell and the waypoint's are always enterable (the seed's target cell can weigh 0 when V > 0.99).
  scratch->weights.assign(s->weights.begin(), s->weights.end());
  auto& ws = scratch->weights;
  ws[static_cast<size_t>(start.y) * g.width + start.x] = std::max(ws[static_cast<size_t>(start.y) * g.width + start.x], 1);
  ws[static_cast<size_t>(goal.y) * g.width + goal.x] = std::max(ws[static_cast<size_t>(goal.y) * g.width + goal.x], 1);
  scratch->path.resize(g.cell_count());
  size_t len = 0;
  k::AStarStats stats;
  k::AStarPathfinding(k::ConstGridView<int32_t>(ws.data(), g.width, g.height), start, goal, p.astar, &scratch->astar,
                      scratch->path, &len, &stats);
  if (len == 0) {
    d.error = true;
    return d;
  }
  // Steer at the path cell two ahead (its centre), or at the waypoint itself inside the last cells.
  k::Point2d aim = wp;
  if (len >= 3) {
    const k::Cell c = scratch->path[2];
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
