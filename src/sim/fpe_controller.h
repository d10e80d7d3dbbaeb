#pragma once
// The non-privileged low-level controller of FPE (policy.controller: map): instead of habitat's greedy
// follower on the ground-truth navmesh, it follows A* on the agent's own planning grid (the last plan's
// pathfinding weights) from its cell to the waypoint's, turns toward the path point two cells ahead and
// moves forward. A collision (the agent's bump signal) marks the cell ahead blocked - in the controller's
// grid and as an obstacle in the fine map, so later plans avoid it too. It answers like the follower:
// an action, STOP within the goal radius of the waypoint, or an error (no path on the own map, or too many
// collisions since the last plan).
#include <cstdint>
#include <vector>

#include "kernels/grid.h"
#include "kernels/grid_astar.h"
#include "kernels/map_layers.h"
#include "src/core/agent.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"

namespace bn {

struct MapControllerParams {
  float goal_radius_m = 0.5f;        // STOP inside this 2-D distance of the waypoint
  double heading_tolerance_deg = 15; // forward when |heading error| <= this
  int max_collisions_per_plan = 8;
  double bump_ahead_m = 0.3;         // the blocked point: this far ahead of the camera
  double bump_radius_m = 0.1;        // fine cells within this of the blocked point become obstacles
  kernels::AStarParams astar;
};

// Per-episode controller state.
struct MapControllerState {
  kernels::GridGeometry grid;             // the last plan's planning grid
  std::vector<int32_t> weights;           // its pathfinding weights, map layout (ix, iy); 0 = blocked
  std::vector<kernels::Point2d> bumps;    // every collision point of the episode (mapper frame)
  int collisions_since_plan = 0;
  size_t Bytes() const { return weights.size() * sizeof(int32_t) + bumps.size() * sizeof(kernels::Point2d); }
};

struct MapControllerScratch {
  std::vector<int32_t> weights;
  kernels::AStarScratch astar;
  std::vector<kernels::Cell> path;
};

struct MapControllerDecision {
  Action action = Action::kStop;
  bool error = false;
};

void ResetMapController(MapControllerState* state);
// Takes over a new plan's grid and re-applies every earlier collision to it.
void MapControllerOnPlan(const FpePlanResult& plan, MapControllerState* state);
// A MOVE_FORWARD was blocked at this camera pose: block the point ahead (controller grid and fine map).
void MapControllerOnCollision(const MapControllerParams& params, const kernels::MapCameraPose& camera,
                              const kernels::HeightBands& bands, MapControllerState* state, FpeEpisodeMap* map);
// The next action toward `waypoint` from `camera` (mapper frame).
MapControllerDecision MapControllerStep(const MapControllerParams& params, const kernels::MapCameraPose& camera,
                                        const kernels::Point2d& waypoint, MapControllerState* state,
                                        MapControllerScratch* scratch);

}  // namespace bn
