#include "kernels/waypoint.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

bool AdvanceWaypoint(Span<const Point2d> path, std::size_t* path_begin, double agent_x_m, double agent_y_m,
                     const WaypointAdvanceParams& params, Point2d* waypoint) {
  if (*path_begin >= path.size()) return false;
  const std::size_t len = path.size() - *path_begin;
  const double dx = agent_x_m - waypoint->x, dy = agent_y_m - waypoint->y;
  if (!(std::sqrt(dx * dx + dy * dy) < params.advance_radius_m)) return false;
  *path_begin += std::min(params.skip, len - 1);
  const std::size_t remaining = path.size() - *path_begin;
  *waypoint = remaining > params.lookahead ? path[*path_begin + params.lookahead] : path[path.size() - 1];
  return true;
}

}  // namespace bn::kernels
