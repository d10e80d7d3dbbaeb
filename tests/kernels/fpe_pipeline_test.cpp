// The FPE plan assembled from the kernels, on depth frames ray-cast analytically in a small scene: a
// 4 x 6 m room with a doorway into a long corridor. Checks that the pieces fit together the way the FPE
// stage wires them (see kernels-readme.md), not any single kernel's numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "kernels/dbscan.h"
#include "kernels/depth_projection.h"
#include "kernels/distance_transform.h"
#include "kernels/frontier.h"
#include "kernels/grid_astar.h"
#include "kernels/map_layers.h"
#include "kernels/value_maps.h"
#include "kernels/voxel_downsample.h"
#include "kernels/waypoint.h"

namespace bn::kernels {
namespace {

constexpr double kFloorH = -0.88, kCeilH = 1.62;

// A vertical wall: the plane x = c (axis 0) or y = c (axis 1), spanning [lo, hi] on the other axis.
struct Wall {
  int axis;
  double c, lo, hi;
};

const std::vector<Wall>& Scene() {
  static const std::vector<Wall> walls = {
      {0, -2.0, -3.0, 3.0}, {0, 2.0, -3.0, 3.0}, {1, -3.0, -2.0, 2.0},  // room
      {1, 3.0, -2.0, -0.5}, {1, 3.0, 0.5, 2.0},                         // wall with a 1 m doorway
      {0, -0.5, 3.0, 12.0}, {0, 0.5, 3.0, 12.0},                        // corridor
  };
  return walls;
}

// Planar depth (along the optical axis) of the first hit, Habitat-clipped to [0.5, 5.0].
std::vector<float> RenderDepth(const PinholeIntrinsics& k, const MapCameraPose& pose) {
  std::vector<float> depth(static_cast<std::size_t>(k.width_px) * k.height_px);
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  for (int r = 0; r < k.height_px; ++r) {
    for (int col = 0; col < k.width_px; ++col) {
      const double xc = (col - k.cx_px) / k.focal_px, yc = ((k.height_px - 1 - r) - k.cy_px) / k.focal_px;
      // Direction for unit depth (camera z = -1), in the mapper frame.
      const double dx = c * xc - s, dy = -s * xc - c, dh = yc;
      double t = std::numeric_limits<double>::infinity();
      if (dh < 0) t = std::min(t, (kFloorH - pose.h_m) / dh);
      if (dh > 0) t = std::min(t, (kCeilH - pose.h_m) / dh);
      for (const Wall& w : Scene()) {
        const double o = w.axis == 0 ? pose.x_m : pose.y_m, d = w.axis == 0 ? dx : dy;
        if (std::abs(d) < 1e-12) continue;
        const double tw = (w.c - o) / d;
        if (tw <= 0 || tw >= t) continue;
        const double other = w.axis == 0 ? pose.y_m + tw * dy : pose.x_m + tw * dx;
        const double h = pose.h_m + tw * dh;
        if (other >= w.lo && other <= w.hi && h >= kFloorH && h <= kCeilH) t = tw;
      }
      depth[r * k.width_px + col] = static_cast<float>(std::min(5.0, std::max(0.5, t)));
    }
  }
  return depth;
}

struct Episode {
  GridGeometry fine{-6.0, -6.0, 0.05, 240, 400};  // origin a multiple of 0.05 m: voxel-aligned
  std::vector<float> obst, nav, traj;
  std::vector<uint16_t> count;
  std::vector<uint8_t> expl;
  FineLayers layers;
  Episode() {
    const std::size_t n = fine.cell_count();
    obst.resize(n);
    nav.resize(n);
    count.resize(n);
    expl.resize(n);
    traj.assign(n, NAN);
    layers = FineLayers{fine, GridView<float>(obst.data(), fine.width, fine.height),
                        GridView<float>(nav.data(), fine.width, fine.height),
                        GridView<uint16_t>(count.data(), fine.width, fine.height),
                        GridView<uint8_t>(expl.data(), fine.width, fine.height)};
    ResetFineLayers(layers);
  }
};

TEST(FpePipeline, RotationThenPlanTargetsTheCorridorFrontier) {
  Episode ep;
  const PinholeIntrinsics k = HabitatPinhole(160, 120, 79.0);
  std::vector<Point3f> points(160 * 120);
  std::vector<int32_t> pixel(160 * 120);
  NavRayScratch nav_scratch;
  VoxelScratch vox_scratch;
  std::vector<Point3f> voxels(160 * 120);
  // The seed's initial 12 right turns of 30 degrees (plus the first frame), camera at the start.
  for (int i = 0; i <= 12; ++i) {
    const MapCameraPose pose{0.0, 0.0, 0.0, -i * M_PI / 6};
    const std::vector<float> depth = RenderDepth(k, pose);
    std::size_t n = 0;
    ASSERT_EQ(BackprojectDepth(ConstGridView<float>(depth.data(), 160, 120), k, pose, {}, points, pixel, &n),
              KernelStatus::kOk);
    // The seed voxelises the frame at 0.05 m before using it.
    std::size_t nv = 0;
    ASSERT_EQ(VoxelDownsample(Span<const Point3f>(points.data(), n), 0.05f, &vox_scratch, voxels, &nv),
              KernelStatus::kOk);
    const Span<const Point3f> frame(voxels.data(), nv);
    SceneUpdateStats ss;
    AccumulateScenePoints(frame, HeightBands{}, ep.layers, &ss);
    ASSERT_EQ(ss.outside_grid, 0u);
    NavRayStats ns;
    AccumulateNavigableRays(frame, pose.x_m, pose.y_m, HeightBands{}, NavRayParams{}, &nav_scratch, ep.layers, &ns);
    // Mean height of all frame points below -0.4: the floor plus the foot of the walls.
    EXPECT_GE(ns.standing_h, kFloorH - 1e-4);
    EXPECT_LT(ns.standing_h, -0.4f);
    ASSERT_TRUE(MarkTrajectory(pose, ep.fine, GridView<float>(ep.traj.data(), ep.fine.width, ep.fine.height)));
  }

  // Navigable points.
  std::vector<int32_t> nav_cells(ep.fine.cell_count());
  std::size_t n_nav = 0;
  ASSERT_EQ(CollectNavigableCells(ep.layers.nav_h, nav_cells, &n_nav), KernelStatus::kOk);
  nav_cells.resize(n_nav);
  ASSERT_GT(n_nav, 2000u);

  // Frontiers on the seed's bounding grid (obstacle U navigable), 0.2 m.
  const GridGeometry fgrid =
      BoundingBoxGeometryOfCells(ep.fine, NavigableBounds(ep.layers.nav_h, ep.layers.obstacle_min_h, true), 0.2);
  std::vector<uint8_t> labels(fgrid.cell_count());
  ASSERT_EQ(RasterizeCoarseLabels(ep.layers, fgrid, GridView<uint8_t>(labels.data(), fgrid.width, fgrid.height)),
            KernelStatus::kOk);
  std::vector<Cell> fcells(fgrid.cell_count());
  std::size_t n_front = 0;
  FrontierScratch fs;
  ASSERT_EQ(ExtractFrontiers(ConstGridView<uint8_t>(labels.data(), fgrid.width, fgrid.height),
                             FrontierRule::kCodeOuterContour, &fs, fcells, &n_front, {}),
            KernelStatus::kOk);
  ASSERT_GT(n_front, 0u);
  fcells.resize(n_front);
  std::vector<Point2d> fpts(n_front);
  CellsToPoints(fcells, fgrid, CellPointMode::kCorner, fpts);
  bool corridor = false;
  for (const Point2d& p : fpts) corridor |= p.y > 3.0 && std::abs(p.x) < 0.5;
  EXPECT_TRUE(corridor);

  // Frontier clusters (SHF needs them; FPE only counts them here).
  std::vector<int32_t> cl(n_front);
  DbscanScratch ds;
  int32_t n_clusters = 0;
  ASSERT_EQ(Dbscan2d(fpts, 1.0, 1, &ds, cl, &n_clusters), KernelStatus::kOk);
  EXPECT_GE(n_clusters, 1);

  // A: frontier corners of the bounding grid are fine-cell centres, so the EDT is the seed's cdist.
  std::vector<uint8_t> fseeds(ep.fine.cell_count(), 0);
  ASSERT_EQ(RasterizePoints(fpts, ep.fine, 1e-6, 1, GridView<uint8_t>(fseeds.data(), ep.fine.width, ep.fine.height)),
            n_front);
  std::vector<float> d2(ep.fine.cell_count());
  EdtScratch es;
  ASSERT_EQ(EuclideanDistanceTransform(ConstGridView<uint8_t>(fseeds.data(), ep.fine.width, ep.fine.height), &es,
                                       GridView<float>(d2.data(), ep.fine.width, ep.fine.height), {}),
            KernelStatus::kOk);
  std::vector<float> d_front(n_nav);
  GatherPlanarDistances(ConstGridView<float>(d2.data(), ep.fine.width, ep.fine.height), ep.fine.resolution_m, nav_cells,
                        d_front);
  {
    std::vector<Point2d> q(n_nav);
    for (std::size_t i = 0; i < n_nav; ++i)
      q[i] = {ep.fine.CenterX(nav_cells[i] % ep.fine.width), ep.fine.CenterY(nav_cells[i] / ep.fine.width)};
    std::vector<float> exact(n_nav);
    PointSetScratch ps;
    ASSERT_EQ(NearestPointDistance2d(q, fpts, INFINITY, &ps, exact), KernelStatus::kOk);
    for (std::size_t i = 0; i < n_nav; ++i) ASSERT_NEAR(d_front[i], exact[i], 1e-5);
  }
  std::vector<float> A(n_nav);
  ProximityValueMap(d_front, 0.2f, Normalization::kCodeMinMax, A);
  EXPECT_TRUE(PlanRecordsNonEmptyActionMap(false, A));

  // H: 3-D distance to the camera positions (one cell here).
  std::vector<uint8_t> tseeds(ep.fine.cell_count(), 0);
  for (std::size_t i = 0; i < ep.traj.size(); ++i) tseeds[i] = !std::isnan(ep.traj[i]);
  std::vector<int32_t> tnear(ep.fine.cell_count());
  ASSERT_EQ(EuclideanDistanceTransform(ConstGridView<uint8_t>(tseeds.data(), ep.fine.width, ep.fine.height), &es,
                                       GridView<float>(d2.data(), ep.fine.width, ep.fine.height),
                                       GridView<int32_t>(tnear.data(), ep.fine.width, ep.fine.height)),
            KernelStatus::kOk);
  std::vector<float> d_traj(n_nav), H(n_nav);
  GatherDistancesWithHeight(ConstGridView<float>(d2.data(), ep.fine.width, ep.fine.height),
                            ConstGridView<int32_t>(tnear.data(), ep.fine.width, ep.fine.height),
                            ConstGridView<float>(ep.traj.data(), ep.fine.width, ep.fine.height), ep.layers.nav_h,
                            ep.fine.resolution_m, nav_cells, d_traj);
  for (float d : d_traj) ASSERT_GE(d, 0.5f);  // navigable points sit below -0.5, the camera at 0
  TrajectoryValueMap(d_traj, Normalization::kCodeMinMax, H);

  // Obstacle mask and fusion.
  std::vector<uint8_t> blocked(n_nav);
  ObstacleMaskScratch os;
  ASSERT_EQ(ObstacleMask(ep.layers.obstacle_min_h, ep.layers.nav_h, ep.fine.resolution_m, nav_cells, {}, &os, blocked),
            KernelStatus::kOk);
  std::vector<float> V(n_nav);
  ASSERT_EQ(FuseValueMaps({}, A, H, {}, blocked, FusionParams::CodeMean3(), V), KernelStatus::kOk);
  const ValueArgmax best = ArgmaxFirst(V);
  ASSERT_GT(best.value, 0.0f);
  EXPECT_LE(best.value, 2.0f / 3.0f + 1e-6f);  // FPE's max is at most 2/3
  EXPECT_FALSE(blocked[best.index]);
  EXPECT_LE(d_front[best.index], 0.2f);
  const double tx = ep.fine.CenterX(nav_cells[best.index] % ep.fine.width),
               ty = ep.fine.CenterY(nav_cells[best.index] / ep.fine.width);
  EXPECT_GT(ty, 3.0);  // the corridor frontier is the far one

  // Costmap on the navigable bounding grid, pathfinding weights in the seed layout, A*.
  const GridGeometry pgrid = BoundingBoxGeometryOfCells(ep.fine, NavigableBounds(ep.layers.nav_h, {}, false), 0.2);
  std::vector<float> cost(pgrid.cell_count());
  ASSERT_EQ(BuildCostmap(ep.fine, nav_cells, V, pgrid, GridView<float>(cost.data(), pgrid.width, pgrid.height)),
            KernelStatus::kOk);
  std::vector<int32_t> weights(pgrid.cell_count());
  ASSERT_EQ(CostmapToPathfindingWeights(ConstGridView<float>(cost.data(), pgrid.width, pgrid.height), true,
                                        GridView<int32_t>(weights.data(), pgrid.height, pgrid.width)),
            KernelStatus::kOk);
  const Cell start = SeedLayoutNode(pgrid.ClampedCellX(0.0), pgrid.ClampedCellY(0.0));
  const Cell goal = SeedLayoutNode(pgrid.ClampedCellX(tx), pgrid.ClampedCellY(ty));
  std::vector<Cell> path(pgrid.cell_count());
  std::size_t plen = 0;
  AStarScratch as;
  AStarStats st;
  ASSERT_EQ(AStarPathfinding(ConstGridView<int32_t>(weights.data(), pgrid.height, pgrid.width), start, goal, {}, &as,
                             path, &plen, &st),
            KernelStatus::kOk);
  ASSERT_GT(plen, 5u);
  EXPECT_EQ(path[0], start);
  EXPECT_EQ(path[plen - 1], goal);
  std::vector<Point2d> waypoints(plen);
  for (std::size_t i = 0; i < plen; ++i) {
    const Cell c = MapCellOfSeedNode(path[i]);
    waypoints[i] = {pgrid.CornerX(c.x), pgrid.CornerY(c.y)};
    // The path passes the doorway, not through the wall.
    if (waypoints[i].y > 2.9 && waypoints[i].y < 3.1) {
      EXPECT_LT(std::abs(waypoints[i].x + 0.1), 0.6);
    }
  }
  const int32_t w0 = InitialWaypointIndex(plen);
  ASSERT_EQ(w0, 4);
  Point2d wp = waypoints[w0];
  std::size_t begin = 0;
  EXPECT_TRUE(AdvanceWaypoint(waypoints, &begin, wp.x, wp.y, {}, &wp));
  EXPECT_EQ(begin, 5u);
}

}  // namespace
}  // namespace bn::kernels
