#pragma once
// InstructNav's camera-based value maps (seed-code-facts §5 table: the Move_Forward / Turn_Left /
// Turn_Right / Turn_Around action maps and the GPT-4V intuition map; INAV mapper.py get_action_affordance,
// get_gpt4v_affordance, geometry.py project_to_camera). Plan stage. Pure, thread-compatible.
//
// Both are proximity maps over the navigable points (one per navigable fine cell: the cell centre at the
// column's navigable height, CollectNavigableCells order) with a 3-D source cloud:
//   action:    F = the navigable points that project into the (turned) current camera with a depth in
//              (1.5, 2.5) m; A = 1 - norm(d_F), zeroed where d_F > 0.1 m;
//   intuition: the full point cloud of the panorama view the VLM chose (voxel means, all heights);
//              I = 1 - norm(d_view), zeroed where d_view > 0.1 m.
// d is the exact 3-D nearest-neighbour distance (nearest_points.h), norm the min-max over all navigable points
// (computed from the distances within the radius and the largest one, which is all the result depends on).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/nearest_points.h"
#include "kernels/span.h"
#include "kernels/value_maps.h"

namespace bn::kernels {

// The navigable points of the value maps as 3-D points: (centre x, centre y, nav_h) of each cell in
// nav_cells (linear fine-cell indices). Errors: kInvalidArgument when out.size() != nav_cells.size().
KernelStatus NavigablePoints3d(const GridGeometry& fine, ConstGridView<float> nav_h, Span<const int32_t> nav_cells,
                               Span<Point3f> out);

// The DCoN actions with a camera-based action map and the yaw offset of their camera. The code
// post-multiplies the camera rotation by a rotation of +pi/2 (Turn_Left), -pi/2 (Turn_Right) or pi
// (Turn_Around) about the camera's up axis; in Habitat (and MapCameraPose) a positive yaw turns left.
enum class ViewTurn { kForward, kLeft, kRight, kAround };
double ViewTurnYawOffsetRad(ViewTurn turn);

struct ViewFrustumParams {
  double min_depth_m = 1.5;  // depth_values > 1.5 (strict)
  double max_depth_m = 2.5;  // depth_values < 2.5 (strict)
};

// in_view_out[i] = 1 when points[i] passes the code's filter for the camera `camera` (mapper frame; yaw
// already turned): depth = forward distance, u = int(X f / depth + cx), v = int(-Y f / depth + cy - 1)
// (project_to_camera's rows, truncated toward zero like numpy's astype(int32), so u in (-1, 0) counts as 0),
// kept when 0 <= u < 2 cx, 0 <= v < 2 cy and min_depth < depth < max_depth. (2 cx = W - 1: the code drops
// the last column and row.) *count = the number kept. Computed in double like the code's float64 matrices.
// Errors: kInvalidArgument when in_view_out.size() != points.size() or the focal length is not positive.
KernelStatus PointsInView(Span<const Point3f> points, const PinholeIntrinsics& intrinsics, const MapCameraPose& camera,
                          const ViewFrustumParams& params, Span<uint8_t> in_view_out, std::size_t* count);

struct ViewMapScratch {
  std::vector<uint8_t> in_view;
  std::vector<Point3f> sources;
  PointTree tree;
  std::vector<float> distance;
};

// The Move_Forward / Turn_* action map: F = PointsInView(nav_points, camera turned by `turn`), then
// A = ProximityValueMap(d_F, radius_m, normalization); all zeros when F is empty (the code's except branch).
// Errors: kInvalidArgument when out.size() != nav_points.size() or the intrinsics are invalid.
KernelStatus ViewActionValueMap(Span<const Point3f> nav_points, const PinholeIntrinsics& intrinsics,
                                const MapCameraPose& camera, ViewTurn turn, const ViewFrustumParams& params,
                                float radius_m, Normalization normalization, ViewMapScratch* scratch, Span<float> out);

// The intuition map I = ProximityValueMap(d_cloud, radius_m, normalization) with d_cloud the 3-D distance of
// each navigable point to `cloud` (a tree built over the chosen view's points); zeros for an empty cloud.
// Errors: kInvalidArgument when out.size() != nav_points.size().
KernelStatus CloudProximityValueMap(Span<const Point3f> nav_points, const PointTree& cloud, float radius_m,
                                    Normalization normalization, std::vector<float>* distance_scratch, Span<float> out);

}  // namespace bn::kernels
