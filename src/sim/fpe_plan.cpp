#include "src/sim/fpe_plan.h"

#include <algorithm>
#include <cmath>

#include "kernels/map_layers.h"
#include "kernels/waypoint.h"
#include "src/sim/kernel_check.h"

namespace bn {

namespace k = bn::kernels;

void FpePlanMaps::PlanarDistances(k::Span<const uint8_t> seeds, std::vector<float>* out) {
  const k::GridGeometry& fine = map_.fine;
  const int32_t w = fine.width, h = fine.height;
  s_->dist2.resize(fine.cell_count());
  BN_KERNEL_CHECK(k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(seeds.data(), w, h), &s_->edt,
                                                k::GridView<float>(s_->dist2.data(), w, h), {}));
  out->resize(nav_.size());
  k::GatherPlanarDistances(k::ConstGridView<float>(s_->dist2.data(), w, h), fine.resolution_m, nav_, *out);
}

void FpePlanMaps::Frontiers() {
  if (have_frontiers_) return;
  have_frontiers_ = true;
  FpeTimer t(profile_, FpeKernel::kFrontiers);
  const k::GridGeometry fgrid = k::BoundingBoxGeometryOfCells(
      map_.fine, k::NavigableBounds(map_.NavView(), map_.ObstacleView(), true), p_.grid_resolution_m);
  s_->labels.resize(fgrid.cell_count());
  const k::GridView<uint8_t> labels(s_->labels.data(), fgrid.width, fgrid.height);
  BN_KERNEL_CHECK(k::RasterizeCoarseLabels(map_.Layers(), fgrid, labels));
  s_->frontier_cells.resize(fgrid.cell_count());
  size_t nf = 0;
  BN_KERNEL_CHECK(k::ExtractFrontiers(labels, p_.frontier, &s_->frontier, s_->frontier_cells, &nf, {}));
  s_->frontier_points.resize(nf);
  k::CellsToPoints(k::Span<const k::Cell>(s_->frontier_cells.data(), nf), fgrid, k::CellPointMode::kCorner,
                   s_->frontier_points);
}

void FpePlanMaps::UseFrontiers(k::Span<const k::Point2d> points) {
  have_frontiers_ = true;
  s_->frontier_points.assign(points.begin(), points.end());
}

void FpePlanMaps::ExploreAction() {
  if (have_action_) return;
  have_action_ = true;
  Frontiers();
  const k::GridGeometry& fine = map_.fine;
  FpeTimer t(profile_, FpeKernel::kFrontierDistance);
  if (s_->frontier_points.empty()) {
    s_->d_frontier.assign(nav_.size(), k::kInfiniteDistance);
  } else {
    // The bounding grid's origin is a fine cell centre, so every frontier corner is a fine cell centre and
    // the EDT gives the seed's exact 2-D cdist.
    s_->seeds.assign(fine.cell_count(), 0);
    k::RasterizePoints(s_->frontier_points, fine, 1e-6, 1,
                       k::GridView<uint8_t>(s_->seeds.data(), fine.width, fine.height));
    PlanarDistances(s_->seeds, &s_->d_frontier);
  }
  s_->action.resize(nav_.size());
  k::ProximityValueMap(s_->d_frontier, p_.r_fpe_m, p_.normalization, s_->action);
}

void FpePlanMaps::Trajectory() {
  if (have_trajectory_) return;
  have_trajectory_ = true;
  FpeTimer t(profile_, FpeKernel::kTrajectoryMap);
  const k::GridGeometry& fine = map_.fine;
  const int32_t w = fine.width, h = fine.height;
  s_->seeds.resize(fine.cell_count());
  for (size_t i = 0; i < s_->seeds.size(); ++i) s_->seeds[i] = std::isnan(map_.traj_h[i]) ? 0 : 1;
  s_->dist2.resize(fine.cell_count());
  s_->nearest.resize(fine.cell_count());
  BN_KERNEL_CHECK(k::EuclideanDistanceTransform(k::ConstGridView<uint8_t>(s_->seeds.data(), w, h), &s_->edt,
                                                k::GridView<float>(s_->dist2.data(), w, h),
                                                k::GridView<int32_t>(s_->nearest.data(), w, h)));
  s_->d_traj.resize(nav_.size());
  k::GatherDistancesWithHeight(k::ConstGridView<float>(s_->dist2.data(), w, h),
                               k::ConstGridView<int32_t>(s_->nearest.data(), w, h), map_.TrajectoryView(),
                               map_.NavView(), fine.resolution_m, nav_, s_->d_traj);
  s_->trajectory.resize(nav_.size());
  k::TrajectoryValueMap(s_->d_traj, p_.normalization, s_->trajectory);
}

void FpePlanMaps::Blocked() {
  if (have_blocked_) return;
  have_blocked_ = true;
  FpeTimer t(profile_, FpeKernel::kObstacleMask);
  s_->blocked.resize(nav_.size());
  BN_KERNEL_CHECK(k::ObstacleMask(map_.ObstacleView(), map_.NavView(), map_.fine.resolution_m, nav_, p_.obstacle,
                                  &s_->obstacle, s_->blocked));
}

void FpePlanMaps::Semantic(float radius_m) {
  FpeTimer t(profile_, FpeKernel::kSemanticMap);
  if (!have_target_distance_) {
    have_target_distance_ = true;
    PlanarDistances(map_.target, &s_->d_target);
  }
  s_->semantic.resize(nav_.size());
  k::ProximityValueMap(s_->d_target, radius_m, p_.normalization, s_->semantic);
}

void FpePlanMaps::SemanticOf(k::Span<const uint8_t> seeds, float radius_m) {
  FpeTimer t(profile_, FpeKernel::kSemanticMap);
  // d_target caches the goal layer's distances; another layer must not overwrite them.
  std::vector<float>& d = s_->d_landmark;
  PlanarDistances(seeds, &d);
  s_->semantic.resize(nav_.size());
  k::ProximityValueMap(d, radius_m, p_.normalization, s_->semantic);
}

void FinishFpePlanPath(const FpePlanParams& p, const FpeEpisodeMap& map, k::Span<const int32_t> nav,
                       k::Span<const float> values, const k::ValueArgmax& best, double camera_x_m, double camera_y_m,
                       FpePlanScratch* s, FpeProfile* profile, FpePlanResult* r) {
  const k::GridGeometry& fine = map.fine;
  const int32_t cell = nav[static_cast<size_t>(best.index)];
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
    // The paper's fusion sums maps in [0, 1] without the code's clip, so V reaches 2 or more; the code's
    // weight int(100 (1 - V)) would then be <= 0 (unwalkable) on every cell with V > 0.99, p* included, and
    // A* would route around the best region or find nothing. Under policy.fusion = paper the cost is
    // 1 - V / max V (same p*) and every cell keeps a weight of at least 1.
    const bool paper = p.fusion == FpeFusion::kPaperSum;
    k::Span<const float> cost_values = values;
    if (paper && best.value > 0) {
      s->cost_values.resize(values.size());
      for (size_t i = 0; i < values.size(); ++i) s->cost_values[i] = values[i] / best.value;
      cost_values = s->cost_values;
    }
    BN_KERNEL_CHECK(k::BuildCostmap(fine, nav, cost_values, pgrid, cost));
    s->weights.resize(pgrid.cell_count());
    BN_KERNEL_CHECK(
        k::CostmapToPathfindingWeights(cost, true, k::GridView<int32_t>(s->weights.data(), pgrid.height, pgrid.width)));
    if (paper) {
      for (int32_t& w : s->weights) w = std::max(w, 1);
    }
  }
  const k::ConstGridView<int32_t> weights(s->weights.data(), pgrid.height, pgrid.width);
  const k::Cell start = k::SeedLayoutNode(pgrid.ClampedCellX(camera_x_m), pgrid.ClampedCellY(camera_y_m));
  const k::Cell goal = k::SeedLayoutNode(pgrid.ClampedCellX(r->target.x), pgrid.ClampedCellY(r->target.y));
  size_t len = 0;
  {
    FpeTimer t(profile, FpeKernel::kAStar);
    s->path_nodes.resize(pgrid.cell_count());
    k::AStarStats stats;
    BN_KERNEL_CHECK(k::AStarPathfinding(weights, start, goal, p.astar, &s->astar, s->path_nodes, &len, &stats));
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

bool FuseNormalPlan(const FpePlanParams& p, k::Span<const float> semantic, k::Span<const float> action,
                    k::Span<const float> trajectory, k::Span<const float> intuition, k::Span<const uint8_t> blocked,
                    bool with_intuition, k::Span<float> values) {
  const ValueMapSwitches& m = p.maps;
  k::FusionParams f = p.fusion == FpeFusion::kPaperSum ? k::FusionParams::PaperSum()
                      : with_intuition                 ? k::FusionParams::CodeMean4()
                                                       : k::FusionParams::CodeMean3();
  if (p.fusion != FpeFusion::kPaperSum && m.active_divisor) {
    const int active = m.semantic + m.action + m.trajectory + (with_intuition && m.intuition);
    f.divisor = static_cast<float>(std::max(active, 1));
  }
  f.clip = f.clip && m.clip;
  f.apply_obstacle_mask = m.obstacle_mask;
  BN_KERNEL_CHECK(k::FuseValueMaps(
      m.semantic ? semantic : k::Span<const float>(), m.action ? action : k::Span<const float>(),
      m.trajectory ? trajectory : k::Span<const float>(), m.intuition ? intuition : k::Span<const float>(),
      m.obstacle_mask ? blocked : k::Span<const uint8_t>(), f, values));
  return m.action && k::AnyNonZero(action);
}

namespace {

// V for one branch of get_objnav_affordance_map into s->values; returns what the plan records (§8).
bool FpeValues(const FpePlanParams& p, FpePlanKind kind, bool landmark, size_t n, FpePlanMaps* maps, FpePlanScratch* s,
               FpeProfile* profile) {
  s->values.resize(n);
  switch (kind) {
    case FpePlanKind::kFailure: {
      maps->ExploreAction();
      maps->Blocked();
      FpeTimer t(profile, FpeKernel::kFusion);
      BN_KERNEL_CHECK(k::FuseValueMaps({}, s->action, {}, {}, s->blocked, k::FusionParams::FailureMode(), s->values));
      return k::PlanRecordsNonEmptyActionMap(false, s->action);
    }
    case FpePlanKind::kApproach: {
      maps->Semantic(p.approach_radius_m);
      FpeTimer t(profile, FpeKernel::kFusion);
      std::copy(s->semantic.begin(), s->semantic.end(), s->values.begin());
      return k::PlanRecordsNonEmptyActionMap(true, {});
    }
    case FpePlanKind::kNormal:
    case FpePlanKind::kNoNavigable: {
      maps->ExploreAction();
      if (p.maps.trajectory) maps->Trajectory();
      if (p.maps.obstacle_mask) maps->Blocked();
      // FPE's Landmark is None until a goal is seen, so S is zero except in the fallback after an approach.
      const bool with_s = landmark && p.maps.semantic;
      if (with_s) maps->Semantic(p.semantic_radius_m);
      FpeTimer t(profile, FpeKernel::kFusion);
      return FuseNormalPlan(p, with_s ? k::Span<const float>(s->semantic) : k::Span<const float>(), s->action,
                            s->trajectory, {}, s->blocked, false, s->values);
    }
  }
  return false;
}

}  // namespace

bool GoalIsFalseDetection(const k::GridGeometry& fine, k::Span<const uint8_t> goal_cells, const k::Point2d& target,
                          float radius_m) {
  const int32_t cx = fine.CellX(target.x), cy = fine.CellY(target.y);
  const int32_t reach = static_cast<int32_t>(std::ceil(radius_m / fine.resolution_m)) + 1;
  bool any_false = false;
  for (int32_t y = std::max(0, cy - reach); y <= std::min(fine.height - 1, cy + reach); ++y) {
    for (int32_t x = std::max(0, cx - reach); x <= std::min(fine.width - 1, cx + reach); ++x) {
      const uint8_t v = goal_cells[static_cast<size_t>(y) * fine.width + x];
      if (v == 0 || std::hypot(fine.CenterX(x) - target.x, fine.CenterY(y) - target.y) > radius_m + 1e-6) continue;
      if (v & 1) return false;
      any_false = true;
    }
  }
  return any_false;
}

k::Span<const int32_t> CollectNavigable(const FpeEpisodeMap& map, FpePlanScratch* s, FpeProfile* profile) {
  FpeTimer t(profile, FpeKernel::kCollectNavigable);
  size_t n = 0;
  s->nav_cells.resize(map.fine.cell_count());
  BN_KERNEL_CHECK(k::CollectNavigableCells(map.NavView(), s->nav_cells, &n));
  return k::Span<const int32_t>(s->nav_cells.data(), n);
}

void MakeFpePlan(const FpePlanParams& p, const FpeEpisodeMap& map, const FpePlanRequest& req, FpePlanScratch* s,
                 FpeProfile* profile, FpePlanResult* r) {
  r->fell_back = false;
  r->has_target = false;
  r->false_goal = false;
  r->path.clear();
  r->plan_weights.clear();
  r->plan_grid = {};
  r->frontier_points = 0;
  r->astar_expansions = 0;
  r->waypoint = {req.camera_x_m, req.camera_y_m};

  const k::Span<const int32_t> nav = CollectNavigable(map, s, profile);
  const size_t n = nav.size();
  r->navigable_cells = n;
  if (n == 0) {
    // Nothing navigable is known yet (the seed would fail on an empty argmax): no target, an empty action map.
    r->kind = FpePlanKind::kNoNavigable;
    r->found_goal = false;
    r->non_empty_action_map = false;
    return;
  }
  FpePlanMaps maps(p, map, nav, s, profile);

  r->kind = req.failed_mode ? FpePlanKind::kFailure : (req.found_goal ? FpePlanKind::kApproach : FpePlanKind::kNormal);
  r->found_goal = req.found_goal;
  r->non_empty_action_map = FpeValues(p, r->kind, false, n, &maps, s, profile);
  k::ValueArgmax best = k::ArgmaxFirst(s->values);
  if (best.value == 0) {
    // objnav_agent :281-287: recompute with complete_flag = False (same failure flag, the Landmark kept) and
    // forget the goal; the recorded any() is the fallback's.
    r->fell_back = true;
    r->found_goal = false;
    const FpePlanKind kind = req.failed_mode ? FpePlanKind::kFailure : FpePlanKind::kNormal;
    r->non_empty_action_map = FpeValues(p, kind, req.found_goal, n, &maps, s, profile);
    best = k::ArgmaxFirst(s->values);
  }
  r->frontier_points = maps.frontiers_computed() ? s->frontier_points.size() : 0;
  FinishFpePlanPath(p, map, nav, s->values, best, req.camera_x_m, req.camera_y_m, s, profile, r);
  if (r->kind == FpePlanKind::kApproach && r->found_goal) {
    r->false_goal = GoalIsFalseDetection(map.fine, map.target, r->target, p.approach_radius_m);
  }
}

}  // namespace bn
