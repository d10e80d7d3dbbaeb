#pragma once
// The FPE plan (the seed's make_plan + mapper.get_objnav_affordance_map for the 'Explore' action), on one
// episode's map: frontiers, the value maps, their fusion, the target p*, the costmap and A* in the seed's
// "bounding-box" grids (seed-code-facts §3.1, §5, §5.1, §6.1-6.3; kernels-readme.md "Plan stage").
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/distance_transform.h"
#include "kernels/frontier.h"
#include "kernels/grid.h"
#include "kernels/grid_astar.h"
#include "kernels/value_maps.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_profile.h"

namespace bn {

enum class FpeFusion {
  kCodeMean3,  // (S + A + H) / 3, clip [0.1, 1], obstacles masked (the seed, default)
  kPaperSum,   // A + H (+ S), no clip, obstacles masked (paper §4.1)
};

struct FpePlanParams {
  double grid_resolution_m = 0.2;        // frontier and planning grids
  kernels::FrontierRule frontier = kernels::FrontierRule::kCodeOuterContour;
  kernels::Normalization normalization = kernels::Normalization::kCodeMinMax;
  FpeFusion fusion = FpeFusion::kCodeMean3;
  float r_fpe_m = 0.2f;                  // the 'Explore' action map radius
  float semantic_radius_m = 1.5f;        // S in a normal plan with a landmark (the seed's fallback after an approach)
  float approach_radius_m = 0.1f;        // S of the approach (complete_flag) plan
  kernels::ObstacleMaskParams obstacle;  // clearance 0.25 m, 3-D
  kernels::AStarParams astar;
};

// Which branch of get_objnav_affordance_map a plan took.
enum class FpePlanKind { kNormal, kApproach, kFailure, kNoNavigable };

struct FpePlanRequest {
  bool found_goal = false;  // Flag: a goal-class object is in the memory (complete_flag)
  bool failed_mode = false; // the last controller call failed
  double camera_x_m = 0, camera_y_m = 0;  // mapper frame
};

struct FpePlanResult {
  FpePlanKind kind = FpePlanKind::kNormal;
  bool fell_back = false;          // max V == 0: recomputed with complete_flag = false
  bool found_goal = false;         // after the fallback (the seed resets it when it falls back)
  bool non_empty_action_map = false;  // what the seed appends to its action-affordance trajectory (§8)
  bool has_target = false;         // false only without navigable cells
  kernels::Point2d target;         // p*: centre of the best navigable fine cell (mapper frame)
  float target_value = 0;
  std::vector<kernels::Point2d> path;  // A* path points (cell corners, the seed's), start first
  kernels::Point2d waypoint;       // path[4] / path[-1] / p*
  size_t frontier_points = 0;
  size_t navigable_cells = 0;
  int64_t astar_expansions = 0;
  // The planning grid and its pathfinding weights in map layout (weights(ix, iy)), for the map controller.
  kernels::GridGeometry plan_grid;
  std::vector<int32_t> plan_weights;
};

// Per-thread scratch of the plan stage.
struct FpePlanScratch {
  std::vector<int32_t> nav_cells;
  std::vector<uint8_t> labels;
  std::vector<kernels::Cell> frontier_cells;
  std::vector<kernels::Point2d> frontier_points;
  kernels::FrontierScratch frontier;
  std::vector<uint8_t> seeds;
  std::vector<float> dist2;
  std::vector<int32_t> nearest;
  kernels::EdtScratch edt;
  std::vector<float> d_frontier, d_traj, d_target;
  std::vector<float> action, trajectory, semantic, values;
  std::vector<uint8_t> blocked;
  kernels::ObstacleMaskScratch obstacle;
  std::vector<float> cost;
  std::vector<int32_t> weights;  // seed layout (transposed)
  kernels::AStarScratch astar;
  std::vector<kernels::Cell> path_nodes;
};

// One plan. Deterministic: the result depends on the map and the request only.
void MakeFpePlan(const FpePlanParams& params, const FpeEpisodeMap& map, const FpePlanRequest& request,
                 FpePlanScratch* scratch, FpeProfile* profile, FpePlanResult* result);

}  // namespace bn
