#pragma once
// Waypoint selection after a plan and waypoint advance while navigating (seed-code-facts §6.3; SCR
// objnav_agent.py@24575366 make_plan / act). Pure helpers over a planned path in the mapper frame.
#include <cstddef>
#include <cstdint>

#include "kernels/grid.h"
#include "kernels/span.h"

namespace bn::kernels {

// Index of the first waypoint after planning: path[4] if len >= 5, path[len-1] if 1 <= len < 5, and -1 for
// an empty path (the seed then uses p*, the target navigable point, itself).
inline int32_t InitialWaypointIndex(std::size_t path_len) {
  if (path_len == 0) return -1;
  return path_len >= 5 ? 4 : static_cast<int32_t>(path_len - 1);
}

struct WaypointAdvanceParams {
  double advance_radius_m = 0.6;  // to_waypoint_distance < 0.6
  std::size_t skip = 5;           // path = path[min(5, len - 1):]
  std::size_t lookahead = 2;      // waypoint = path[2] if len >= 3 else path[-1]
};

// One navigation step of the seed's waypoint tracking. path: the remaining path is path[*path_begin, end).
// waypoint: the current waypoint (may be p*, off the path). If the path is non-empty and the distance from
// the agent to the waypoint is < advance_radius_m, drops min(skip, len - 1) points from the front and sets the
// waypoint to the lookahead point (or the last one). Returns true when the waypoint changed.
// Distances are 2-D: the seed compares 3-D positions, but it sets the waypoint height to the current
// camera height whenever it sets a waypoint, so the difference is only the camera height drift since then.
bool AdvanceWaypoint(Span<const Point2d> path, std::size_t* path_begin, double agent_x_m, double agent_y_m,
                     const WaypointAdvanceParams& params, Point2d* waypoint);

}  // namespace bn::kernels
