#include "kernels/view_maps.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

KernelStatus NavigablePoints3d(const GridGeometry& fine, ConstGridView<float> nav_h, Span<const int32_t> nav_cells,
                               Span<Point3f> out) {
  if (out.size() != nav_cells.size() || fine.width <= 0) return KernelStatus::kInvalidArgument;
  for (size_t i = 0; i < nav_cells.size(); ++i) {
    const int32_t cell = nav_cells[i];
    const int32_t ix = cell % fine.width, iy = cell / fine.width;
    out[i] = {static_cast<float>(fine.CenterX(ix)), static_cast<float>(fine.CenterY(iy)), nav_h(ix, iy)};
  }
  return KernelStatus::kOk;
}

double ViewTurnYawOffsetRad(ViewTurn turn) {
  switch (turn) {
    case ViewTurn::kForward: return 0.0;
    case ViewTurn::kLeft: return M_PI / 2;
    case ViewTurn::kRight: return -M_PI / 2;
    case ViewTurn::kAround: return M_PI;
  }
  return 0.0;
}

KernelStatus PointsInView(Span<const Point3f> points, const PinholeIntrinsics& k, const MapCameraPose& camera,
                          const ViewFrustumParams& params, Span<uint8_t> in_view_out, std::size_t* count) {
  *count = 0;
  if (in_view_out.size() != points.size() || !(k.focal_px > 0)) return KernelStatus::kInvalidArgument;
  const double c = std::cos(camera.yaw_rad), s = std::sin(camera.yaw_rad);
  const double f = k.focal_px, cx = k.cx_px, cy = k.cy_px;
  const double u_max = cx * 2, v_max = cy * 2;
  std::size_t n = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double dx = static_cast<double>(points[i].x) - camera.x_m;
    const double dy = static_cast<double>(points[i].y) - camera.y_m;
    const double up = static_cast<double>(points[i].h) - camera.h_m;
    // The inverse of BackprojectDepth's rotation: camera right and forward (depth = -z_cam).
    const double x_cam = c * dx - s * dy;
    const double depth = -s * dx - c * dy;
    uint8_t keep = 0;
    if (depth > params.min_depth_m && depth < params.max_depth_m) {
      const int32_t u = static_cast<int32_t>(x_cam * f / depth + cx);
      const int32_t v = static_cast<int32_t>(-up * f / depth - cy + v_max - 1);
      keep = (u >= 0 && u < u_max && v >= 0 && v < v_max) ? 1 : 0;
    }
    in_view_out[i] = keep;
    n += keep;
  }
  *count = n;
  return KernelStatus::kOk;
}

KernelStatus ViewActionValueMap(Span<const Point3f> nav_points, const PinholeIntrinsics& intrinsics,
                                const MapCameraPose& camera, ViewTurn turn, const ViewFrustumParams& params,
                                float radius_m, Normalization normalization, ViewMapScratch* s, Span<float> out) {
  if (out.size() != nav_points.size()) return KernelStatus::kInvalidArgument;
  MapCameraPose turned = camera;
  turned.yaw_rad += ViewTurnYawOffsetRad(turn);
  s->in_view.resize(nav_points.size());
  std::size_t n = 0;
  const KernelStatus st = PointsInView(nav_points, intrinsics, turned, params, s->in_view, &n);
  if (st != KernelStatus::kOk) return st;
  s->sources.clear();
  for (size_t i = 0; i < nav_points.size(); ++i) {
    if (s->in_view[i]) s->sources.push_back(nav_points[i]);
  }
  BuildPointTree(s->sources, &s->tree);
  return CloudProximityValueMap(nav_points, s->tree, radius_m, normalization, &s->distance, out);
}

KernelStatus CloudProximityValueMap(Span<const Point3f> nav_points, const PointTree& cloud, float radius_m,
                                    Normalization normalization, std::vector<float>* d, Span<float> out) {
  if (out.size() != nav_points.size()) return KernelStatus::kInvalidArgument;
  d->resize(nav_points.size());
  // Only distances within the radius survive, but the normalisation spans all navigable points: exact
  // distances a little past the radius (so float rounding at the boundary matches a full computation), the
  // rest replaced by the largest nearest distance, which leaves min, max and the zeroed entries unchanged.
  const double reach = static_cast<double>(radius_m) * (1 + 1e-6) + 1e-9;
  if (const KernelStatus st = NearestPointDistance3d(cloud, nav_points, reach, *d); st != KernelStatus::kOk) return st;
  bool any_within = false;
  for (float v : *d) any_within = any_within || v != kInfiniteDistance;
  if (any_within) {
    const float farthest = FarthestNearestPointDistance3d(cloud, nav_points);
    for (float& v : *d) {
      if (v == kInfiniteDistance) v = farthest;
    }
  }
  ProximityValueMap(*d, radius_m, normalization, out);
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
