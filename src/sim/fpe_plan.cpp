#include "src/sim/fpe_plan.h"

#include <algorithm>
#include <cmath>

#include "kernels/map_layers.h"
#include "kernels/waypoint.h"

namespace bn {

namespace k = bn::kernels;

namespace {

// Distances from every navigable cell to the fine cells where seeds != 0 (planar), via the exact EDT.
void PlanarDistances(const k::GridGeometry& fine, k::Span<const int32_t> nav, FpePlanScratch* s, std::vector<float>* out) {
  const int32_t w = fine.width, h = fine.height;
  s->dist2.resize(fine.cell_count());
  k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(s->seeds.data(), w, h), &s->edt,
                                k::GridView<float>(s->dist2.data(), w, h), {});
  out->resize(nav.size());
  k::GatherPlanarDistances(k::ConstGridView<float>(s->dist2.data(), w, h), fine.resolution_m, nav, *out);
}

k::FusionParams NormalFusion(FpeFusion fusion) {
  return fusion == FpeFusion::kPaperSum ? k::FusionParams::PaperSum() : k::FusionParams::CodeMean3();
}

// The lazily computed inputs of one plan (a fallback reuses what the first branch computed).
struct PlanMaps {
  const FpePlanParams& p;
  const FpeEpisodeMap& map;
  k::Span<const int32_t> nav;
  FpePlanScratch* s;
  FpeProfile* profile;
  FpePlanResult* r;
  bool have_action = false, have_trajectory = false, have_blocked = false, have_target_distance = false;

  // A: 'Explore' action map from the frontier points (the seed's bounding grid over obstacle U navigable).
  void Action() {
    if (have_action) return;
    have_action = true;
    const k::GridGeometry& fine = map.fine;
    size_t nf = 0;
    {
      FpeTimer t(profile, FpeKernel::kFrontiers);
      const k::GridGeometry fgrid = k::BoundingBoxGeometryOfCells(
          fine, k::NavigableBounds(map.NavView(), map.ObstacleView(), true), p.grid_resolution_m);
      s->labels.resize(fgrid.cell_count());
      const k::GridView<uint8_t> labels(s->labels.data(), fgrid.width, fgrid.height);
      k::RasterizeCoarseLabels(map.Layers(), fgrid, labels);
      s->frontier_cells.resize(fgrid.cell_count());
      k::ExtractFrontiers(labels, p.frontier, &s->frontier, s->frontier_cells, &nf, {});
      s->frontier_points.resize(nf);
      k::CellsToPoints(k::Span<const k::Cell>(s->frontier_cells.data(), nf), fgrid, k::CellPointMode::kCorner,
                       s->frontier_points);
    }
    r->frontier_points = nf;
    FpeTimer t(profile, FpeKernel::kFrontierDistance);
    if (nf == 0) {
      s->d_frontier.assign(nav.size(), k::kInfiniteDistance);
    } else {
      // The bounding grid's origin is a fine cell centre, so every frontier corner is a fine cell centre and
      // the EDT gives the seed's exact 2-D cdist.
      s->seeds.assign(fine.cell_count(), 0);
      k::RasterizePoints(s->frontier_points, fine, 1e-6, 1, k::GridView<uint8_t>(s->seeds.data(), fine.width, fine.height));
      PlanarDistances(fine, nav, s, &s->d_frontier);
    }
    s->action.resize(nav.size());
    k::ProximityValueMap(s->d_frontier, p.r_fpe_m, p.normalization, s->action);
  }

  // H: normalised 3-D distance to the camera positions.
  void Trajectory() {
    if (have_trajectory) return;
    have_trajectory = true;
    FpeTimer t(profile, FpeKernel::kTrajectoryMap);
    const k::GridGeometry& fine = map.fine;
    const int32_t w = fine.width, h = fine.height;
    s->seeds.resize(fine.cell_count());
    for (size_t i = 0; i < s->seeds.size(); ++i) s->seeds[i] = std::isnan(map.traj_h[i]) ? 0 : 1;
    s->dist2.resize(fine.cell_count());
    s->nearest.resize(fine.cell_count());
    k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(s->seeds.data(), w, h), &s->edt,
                                  k::GridView<float>(s->dist2.data(), w, h), k::GridView<int32_t>(s->nearest.data(), w, h));
    s->d_traj.resize(nav.size());
    k::GatherDistancesWithHeight(k::ConstGridView<float>(s->dist2.data(), w, h),
                                 k::ConstGridView<int32_t>(s->nearest.data(), w, h), map.TrajectoryView(), map.NavView(),
                                 fine.resolution_m, nav, s->d_traj);
    s->trajectory.resize(nav.size());
    k::TrajectoryValueMap(s->d_traj, p.normalization, s->trajectory);
  }

  // 2-D distance to the goal-class object points (the semantic map's source set).
  void TargetDistance() {
    if (have_target_distance) return;
    have_target_distance = true;
    FpeTimer t(profile, FpeKernel::kSemanticMap);
    s->seeds.assign(map.target.begin(), map.target.end());
    PlanarDistances(map.fine, nav, s, &s->d_target);
  }

  void Semantic(float radius_m) {
    TargetDistance();
    FpeTimer t(profile, FpeKernel::kSemanticMap);
    s->semantic.resize(nav.size());
    k::ProximityValueMap(s->d_target, radius_m, p.normalization, s->semantic);
  }

  void Blocked() {
    if (have_blocked) return;
    have_blocked = true;
    FpeTimer t(profile, FpeKernel::kObstacleMask);
    s->blocked.resize(nav.size());
    k::ObstacleMask(map.ObstacleView(), map.NavView(), map.fine.resolution_m, nav, p.obstacle, &s->obstacle, s->blocked);
  }

  // V for one branch of get_objnav_affordance_map into s->values; returns what the plan records (§8).
  bool Values(FpePlanKind kind, bool landmark) {
    s->values.resize(nav.size());
    switch (kind) {
      case FpePlanKind::kFailure: {
        Action();
        Blocked();
        FpeTimer t(profile, FpeKernel::kFusion);
        k::FuseValueMaps({}, s->action, {}, {}, s->blocked, k::FusionParams::FailureMode(), s->values);
        return k::PlanRecordsNonEmptyActionMap(false, s->action);
      }
      case FpePlanKind::kApproach: {
        Semantic(p.approach_radius_m);
        FpeTimer t(profile, FpeKernel::kFusion);
        std::copy(s->semantic.begin(), s->semantic.end(), s->values.begin());
        return k::PlanRecordsNonEmptyActionMap(true, {});
      }
      case FpePlanKind::kNormal:
      case FpePlanKind::kNoNavigable: {
        Action();
        Trajectory();
        Blocked();
        // FPE's Landmark is None until a goal is seen, so S is zero except in the fallback after an approach.
        if (landmark) Semantic(p.semantic_radius_m);
        FpeTimer t(profile, FpeKernel::kFusion);
        k::FuseValueMaps(landmark ? k::Span<const float>(s->semantic) : k::Span<const float>(), s->action, s->trajectory, {},
                         s->blocked, NormalFusion(p.fusion), s->values);
        return k::PlanRecordsNonEmptyActionMap(false, s->action);
      }
    }
    return false;
  }
};

}  // namespace

void MakeFpePlan(const FpePlanParams& p, const FpeEpisodeMap& map, const FpePlanRequest& req, FpePlanScratch* s,
                 FpeProfile* profile, FpePlanResult* r) {
  r->fell_back = false;
  r->has_target = false;
  r->path.clear();
  r->plan_weights.clear();
  r->plan_grid = {};
  r->frontier_points = 0;
  r->astar_expansions = 0;
  r->waypoint = {req.camera_x_m, req.camera_y_m};
  const k::GridGeometry& fine = map.fine;

  size_t n = 0;
  {
    FpeTimer t(profile, FpeKernel::kCollectNavigable);
    s->nav_cells.resize(fine.cell_count());
    k::CollectNavigableCells(map.NavView(), s->nav_cells, &n);
  }
  r->navigable_cells = n;
  if (n == 0) {
    // Nothing navigable is known yet (the seed would fail on an empty argmax): no target, an empty action map.
    r->kind = FpePlanKind::kNoNavigable;
    r->found_goal = false;
    r->non_empty_action_map = false;
    return;
  }
  const k::Span<const int32_t> nav(s->nav_cells.data(), n);
  PlanMaps maps{p, map, nav, s, profile, r};

  r->kind = req.failed_mode ? FpePlanKind::kFailure : (req.found_goal ? FpePlanKind::kApproach : FpePlanKind::kNormal);
  r->found_goal = req.found_goal;
  r->non_empty_action_map = maps.Values(r->kind, false);
  k::ValueArgmax best = k::ArgmaxFirst(s->values);
  if (best.value == 0) {
    // objnav_agent :281-287: recompute with complete_flag = False (same failure flag, the Landmark kept) and
    // forget the goal; the recorded any() is the fallback's.
    r->fell_back = true;
    r->found_goal = false;
    const FpePlanKind kind = req.failed_mode ? FpePlanKind::kFailure : FpePlanKind::kNormal;
    r->non_empty_action_map = maps.Values(kind, req.found_goal);
    best = k::ArgmaxFirst(s->values);
  }
  const int32_t cell = s->nav_cells[static_cast<size_t>(best.index)];
  r->has_target = true;
  r->target = {fine.CenterX(cell % fine.width), fine.CenterY(cell / fine.width)};
  r->target_value = best.value;

  // Costmap over the navigable bounding box, the seed's transposed pathfinding matrix, A*.
  const k::GridGeometry pgrid =
      k::BoundingBoxGeometryOfCells(fine, k::NavigableBounds(map.NavView(), {}, false), p.grid_resolution_m);
  {
    FpeTimer t(profile, FpeKernel::kCostmap);
    s->cost.resize(pgrid.cell_count());
    const k::GridView<float> cost(s->cost.data(), pgrid.width, pgrid.height);
    k::BuildCostmap(fine, nav, s->values, pgrid, cost);
    s->weights.resize(pgrid.cell_count());
    k::CostmapToPathfindingWeights(cost, true, k::GridView<int32_t>(s->weights.data(), pgrid.height, pgrid.width));
  }
  const k::ConstGridView<int32_t> weights(s->weights.data(), pgrid.height, pgrid.width);
  const k::Cell start = k::SeedLayoutNode(pgrid.ClampedCellX(req.camera_x_m), pgrid.ClampedCellY(req.camera_y_m));
  const k::Cell goal = k::SeedLayoutNode(pgrid.ClampedCellX(r->target.x), pgrid.ClampedCellY(r->target.y));
  size_t len = 0;
  {
    FpeTimer t(profile, FpeKernel::kAStar);
    s->path_nodes.resize(pgrid.cell_count());
    k::AStarStats stats;
    k::AStarPathfinding(weights, start, goal, p.astar, &s->astar, s->path_nodes, &len, &stats);
    r->astar_expansions = stats.expansions;
  }
  r->path.resize(len);
  for (size_t i = 0; i < len; ++i) {
    const k::Cell c = k::MapCellOfSeedNode(s->path_nodes[i]);
    r->path[i] = {pgrid.CornerX(c.x), pgrid.CornerY(c.y)};
  }
  const int32_t w0 = k::InitialWaypointIndex(len);
  r->waypoint = w0 < 0 ? r->target : r->path[static_cast<size_t>(w0)];

  r->plan_grid = pgrid;
  r->plan_weights.resize(pgrid.cell_count());
  for (int32_t iy = 0; iy < pgrid.height; ++iy) {
    for (int32_t ix = 0; ix < pgrid.width; ++ix) {
      r->plan_weights[static_cast<size_t>(iy) * pgrid.width + ix] = weights(iy, ix);
    }
  }
}

}  // namespace bn
