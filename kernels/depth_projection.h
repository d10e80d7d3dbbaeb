#pragma once
// Depth image -> mapper-frame points (seed-code-facts §2; INAV geometry.py:8-18, transform.py:3-27,
// preprocess.py:2-4). Runs in the map stage once per episode per step. Pure, thread-compatible.
#include <cstdint>

#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

// Pinhole model with square pixels. The seed code uses f = (W/2)/tan(hfov/2) for both axes and the
// principal point at the pixel-grid centre ((W-1)/2, (H-1)/2).
struct PinholeIntrinsics {
  int32_t width_px = 0;
  int32_t height_px = 0;
  float focal_px = 0;
  float cx_px = 0;
  float cy_px = 0;
};

// The seed intrinsics for a W x H sensor with horizontal field of view hfov_deg (640x480, 79 deg ->
// f = 388.19, c = (319.5, 239.5)). Float32 like the code's intrinsic matrix.
PinholeIntrinsics HabitatPinhole(int32_t width_px, int32_t height_px, double hfov_deg);

// Depth pre-processing (INAV preprocess.py): a depth d is valid iff min_m <= d <= max_m (the code zeroes
// d < 0.1 and d > 4.9). Zero and non-finite depths are always invalid.
struct DepthValidRange {
  float min_m = 0.1f;
  float max_m = 4.9f;
};

// Camera pose in the mapper frame: position (x, y, h) = RGB-sensor position minus the initial sensor
// position (height included), heading yaw in Habitat's convention (yaw 0 looks along -Z, positive yaw turns
// left). The sensor has no tilt.
struct MapCameraPose {
  double x_m = 0;
  double y_m = 0;
  double h_m = 0;
  double yaw_rad = 0;
};

// Habitat world position (X, Y, Z) of a camera, minus the initial camera position, in the mapper frame.
inline MapCameraPose MapPoseFromHabitat(double X, double Y, double Z, double yaw_rad, double X0, double Y0, double Z0) {
  return MapCameraPose{X - X0, Z - Z0, Y - Y0, yaw_rad};
}

struct BackprojectParams {
  DepthValidRange valid;
  // Use every pixel_stride-th row and column (1 = every pixel, as the code). Larger strides are a speed
  // knob of ours; they change the point density, not the geometry.
  int32_t pixel_stride = 1;
};

// Back-projects every valid pixel (row r, column c, depth d) to the camera point
//   (x, y_up, z) = ((c - cx) d / f, ((H-1-r) - cy) d / f, -d)
// and then to the mapper frame with the camera pose:
//   x_map = x_m + cos(yaw) x - sin(yaw) d,  y_map = y_m - sin(yaw) x - cos(yaw) d,  h = h_m + y_up.
// depth_m: H x W float32 metres (row 0 = top of the image). points_out receives the points in row-major
// pixel order; pixel_index_out [opt, may be empty] receives r * W + c for each point.
// Errors: kInvalidArgument when depth_m's shape differs from the intrinsics or pixel_stride < 1;
// kBufferTooSmall when points_out (or a non-empty pixel_index_out) is shorter than the number of
// sampled pixels, ceil(H/stride) * ceil(W/stride).
KernelStatus BackprojectDepth(ConstGridView<float> depth_m, const PinholeIntrinsics& intrinsics,
                              const MapCameraPose& pose, const BackprojectParams& params, Span<Point3f> points_out,
                              Span<int32_t> pixel_index_out, std::size_t* num_points);

}  // namespace bn::kernels
