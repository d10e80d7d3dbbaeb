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
#include "kernels/span.h"
#include "kernels/value_maps.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_profile.h"

namespace bn {

enum class FpeFusion {
  kCodeMean3,  // (S + A + H) / 3, clip [0.1, 1], obstacles masked (the seed, default)
  kPaperSum,   // A + H (+ S), no clip, obstacles masked (paper §4.1); A* cost 1 - V / max V, every weight >= 1
};

// policy.value_maps.*: which maps a normal plan fuses (the code: all of them, clipped to [0.1, 1], obstacles
// masked). A map switched off contributes nothing (and is not computed); the code's divisor (3, or 4 with the
// intuition map) stays unless active_divisor, which divides by the number of maps left. Normal plans only
// (and their fallback): approach, failure and LFG's action-only plans are what they are.
struct ValueMapSwitches {
  bool semantic = true, action = true, trajectory = true, intuition = true;
  bool obstacle_mask = true, clip = true;
  bool active_divisor = false;
};

struct FpePlanParams {
  double grid_resolution_m = 0.2;  // frontier and planning grids
  kernels::FrontierRule frontier = kernels::FrontierRule::kCodeOuterContour;
  kernels::Normalization normalization = kernels::Normalization::kCodeMinMax;
  FpeFusion fusion = FpeFusion::kCodeMean3;
  float r_fpe_m = 0.2f;                  // the 'Explore' action map radius
  float semantic_radius_m = 1.5f;        // S in a normal plan with a landmark (the seed's fallback after an approach)
  float approach_radius_m = 0.1f;        // S of the approach (complete_flag) plan
  kernels::ObstacleMaskParams obstacle;  // clearance 0.25 m, 3-D
  kernels::AStarParams astar;
  ValueMapSwitches maps;
};

template <class S>
class KeyTable;
// The plan's policy.* keys; grid_resolution_m follows map.grid_resolution_m.
const KeyTable<FpePlanParams>& FpePlanParamsKeys();

// Which branch of get_objnav_affordance_map a plan took.
enum class FpePlanKind { kNormal, kApproach, kFailure, kNoNavigable };

struct FpePlanRequest {
  bool found_goal = false;                // Flag: a goal-class object is in the memory (complete_flag)
  bool failed_mode = false;               // the last controller call failed
  double camera_x_m = 0, camera_y_m = 0;  // mapper frame
};

struct FpePlanResult {
  FpePlanKind kind = FpePlanKind::kNormal;
  bool fell_back = false;             // max V == 0: recomputed with complete_flag = false
  bool found_goal = false;            // after the fallback (the seed resets it when it falls back)
  bool non_empty_action_map = false;  // what the seed appends to its action-affordance trajectory (§8)
  bool has_target = false;            // false only without navigable cells
  bool false_goal = false;            // an approach whose goal cells near p* are all a detector's false positives
  kernels::Point2d target;            // p*: centre of the best navigable fine cell (mapper frame)
  float target_value = 0;
  std::vector<kernels::Point2d> path;  // A* path points (cell corners, the seed's), start first
  kernels::Point2d waypoint;           // path[4] / path[-1] / p*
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
  std::vector<float> d_frontier, d_traj, d_target, d_landmark;
  std::vector<float> action, trajectory, semantic, values;
  std::vector<uint8_t> blocked;
  kernels::ObstacleMaskScratch obstacle;
  std::vector<float> cost;
  std::vector<float> cost_values;  // policy.fusion = paper: V / max V for the costmap
  std::vector<int32_t> weights;    // seed layout (transposed)
  kernels::AStarScratch astar;
  std::vector<kernels::Cell> path_nodes;
};

// The value maps of one plan over the navigable cells `nav` (the seed's mapper functions), each computed
// at most once per plan and left in the scratch: frontier_points, action (A), trajectory (H), blocked (the
// obstacle mask) and semantic (S). Every map-based policy builds its fusion from these.
class FpePlanMaps {
 public:
  FpePlanMaps(const FpePlanParams& params, const FpeEpisodeMap& map, kernels::Span<const int32_t> nav,
              FpePlanScratch* scratch, FpeProfile* profile)
      : p_(params), map_(map), nav_(nav), s_(scratch), profile_(profile) {}

  // The seed's frontier points (bounding grid over obstacle U navigable, the configured rule) into
  // scratch->frontier_points.
  void Frontiers();
  // Takes frontier points computed earlier on the same map (a plan that waited for an LLM reply).
  void UseFrontiers(kernels::Span<const kernels::Point2d> points);
  // A: 'Explore' within r_FPE of scratch->frontier_points (computes the frontiers first if needed).
  void ExploreAction();
  // H: normalised 3-D distance to the camera positions.
  void Trajectory();
  // The obstacle mask (clearance, 3-D).
  void Blocked();
  // S: proximity within radius_m of the goal-object layer (map.target).
  void Semantic(float radius_m);
  // S of any fine-cell seed layer (e.g. an InstructNav landmark's cells); not cached.
  void SemanticOf(kernels::Span<const uint8_t> seeds, float radius_m);
  // Planar distances from every navigable cell to the fine cells where seeds != 0 (exact EDT).
  void PlanarDistances(kernels::Span<const uint8_t> seeds, std::vector<float>* out);
  bool frontiers_computed() const { return have_frontiers_; }
  bool action_computed() const { return have_action_; }

 private:
  const FpePlanParams& p_;
  const FpeEpisodeMap& map_;
  kernels::Span<const int32_t> nav_;
  FpePlanScratch* s_;
  FpeProfile* profile_;
  bool have_frontiers_ = false, have_action_ = false, have_trajectory_ = false, have_blocked_ = false;
  bool have_target_distance_ = false;
};

// The plan's tail once its values are fused: p* = `best` (a navigable cell index into nav), the costmap
// over the navigable bounding box, the seed's transposed pathfinding weights, A* from the camera cell,
// the path, the first waypoint and the planning grid for the map controller.
void FinishFpePlanPath(const FpePlanParams& params, const FpeEpisodeMap& map, kernels::Span<const int32_t> nav,
                       kernels::Span<const float> values, const kernels::ValueArgmax& best, double camera_x_m,
                       double camera_y_m, FpePlanScratch* scratch, FpeProfile* profile, FpePlanResult* result);

// A normal plan's V = (S + A + H [+ I]) / divisor (policy.fusion: code, clipped; paper: the sum) with the
// obstacle mask, under params.maps, into values. Empty spans are maps the plan does not have (S without a
// landmark; I outside InstructNav, which passes with_intuition for the code's /4). Returns what the plan
// records for the empty-AVM rate: whether A is switched on and has a non-zero value.
bool FuseNormalPlan(const FpePlanParams& params, kernels::Span<const float> semantic, kernels::Span<const float> action,
                    kernels::Span<const float> trajectory, kernels::Span<const float> intuition,
                    kernels::Span<const uint8_t> blocked, bool with_intuition, kernels::Span<float> values);

// Whether the goal an approach plan heads for is a false detection: within radius_m of p* (cell centres) the
// goal cells (target-style layer: bit 1 true instances, bit 2 false positives) are only false ones.
bool GoalIsFalseDetection(const kernels::GridGeometry& fine, kernels::Span<const uint8_t> goal_cells,
                          const kernels::Point2d& target, float radius_m);

// The navigable fine cells of the map (indices iy * width + ix), in scratch->nav_cells.
kernels::Span<const int32_t> CollectNavigable(const FpeEpisodeMap& map, FpePlanScratch* scratch, FpeProfile* profile);

// One plan. Deterministic: the result depends on the map and the request only.
void MakeFpePlan(const FpePlanParams& params, const FpeEpisodeMap& map, const FpePlanRequest& request,
                 FpePlanScratch* scratch, FpeProfile* profile, FpePlanResult* result);

}  // namespace bn
