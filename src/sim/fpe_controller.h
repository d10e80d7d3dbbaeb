#pragma once
// The non-privileged low-level controller of FPE (policy.controller: map): instead of habitat's greedy
// follower on the ground-truth navmesh, it plans on the agent's own map. At every plan it builds a
// traversability grid (0.1 m cells, 2 x 2 fine cells, over the fine map): cells too close to an observed
// obstacle column are blocked, cells near one cost more (keep clear of walls), known-navigable cells are cheap
// and unknown cells dearer but passable. Each step it runs A* from its cell to the waypoint's, turns toward
// the path point a few cells ahead and moves forward. A collision (the agent's bump signal) marks the point
// ahead as an obstacle - in the controller grid at once and in the fine map, so later plans avoid it too. It
// answers like the follower: an action, STOP within the goal radius of the waypoint, or an error (no path
// on the own map even with only obstacle-holding cells blocked, or too many collisions since the last plan).
// Cells the agent has stood on are never blocked by clearance (they are known to be passable).
#include <cstdint>
#include <vector>

#include "kernels/distance_transform.h"
#include "kernels/grid.h"
#include "kernels/grid_astar.h"
#include "kernels/map_layers.h"
#include "src/core/agent.h"
#include "src/sim/fpe_map.h"

namespace bn {

struct MapControllerParams {
  float goal_radius_m = 0.5f;         // STOP inside this 2-D distance of the waypoint
  double heading_tolerance_deg = 15;  // forward when |heading error| <= this
  int max_collisions_per_plan = 8;
  double bump_ahead_m = 0.3;       // the blocked point: this far ahead of the camera
  double bump_radius_m = 0.1;      // fine cells within this of the blocked point become obstacles
  int cell_factor = 2;             // controller cell = this many fine cells a side (0.1 m)
  double blocked_radius_m = 0.15;  // a cell closer than this to an obstacle column is blocked
  double clearance_m = 0.4;        // cells closer than this to an obstacle cost more
  int lookahead_cells = 4;         // steer at this path cell
  kernels::AStarParams astar;
};

// Per-episode controller state.
struct MapControllerState {
  kernels::GridGeometry grid;      // controller cells over the fine map
  std::vector<float> clearance_m;  // per cell: planar distance from its fine cells to the nearest obstacle column
  std::vector<uint8_t> flags;      // per cell: kKnown (navigable mapped), kVisited (on the trajectory), kBumped
  int collisions_since_plan = 0;
  int64_t collisions = 0;
  enum : uint8_t { kKnown = 1, kVisited = 2, kBumped = 4 };
  size_t Bytes() const { return clearance_m.size() * sizeof(float) + flags.size(); }
};

struct MapControllerScratch {
  std::vector<uint8_t> seeds;
  std::vector<float> dist2;
  kernels::EdtScratch edt;
  std::vector<int32_t> weights;
  kernels::AStarScratch astar;
  std::vector<kernels::Cell> path;
};

struct MapControllerDecision {
  Action action = Action::kStop;
  bool error = false;
};

void ResetMapController(MapControllerState* state);
// Rebuilds the traversability grid from the map (called after every plan).
void MapControllerOnPlan(const MapControllerParams& params, const FpeEpisodeMap& map, MapControllerState* state,
                         MapControllerScratch* scratch);
// A MOVE_FORWARD was blocked at this camera pose: the point ahead becomes an obstacle (controller grid and fine map).
void MapControllerOnCollision(const MapControllerParams& params, const kernels::MapCameraPose& camera,
                              const kernels::HeightBands& bands, MapControllerState* state, FpeEpisodeMap* map);
// The next action toward `waypoint` from `camera` (mapper frame).
MapControllerDecision MapControllerStep(const MapControllerParams& params, const kernels::MapCameraPose& camera,
                                        const kernels::Point2d& waypoint, MapControllerState* state,
                                        MapControllerScratch* scratch);

}  // namespace bn
