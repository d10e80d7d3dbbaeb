#pragma once
// Depth image -> mapper-frame points (seed-code-facts §2; INAV geometry.py:8-18, transform.py:3-27,
// preprocess.py:2-4). Runs in the map stage once per episode per step. Pure, thread-compatible.
#include <cstdint>
#include <vector>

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

// The arithmetic of BackprojectDepth for one pixel, for every kernel that back-projects pixels itself (the
// one-pass voxel means, the seen-object sums): the same expressions, so the same bits as BackprojectDepth's
// points. Build once per frame with MakePixelBackprojector.
struct PixelBackprojector {
  float inv_f, cx, cy, cos_yaw, sin_yaw, tx, ty, th, lo, hi;
  int32_t height;
  // Written so that NaN fails the test.
  bool Valid(float d) const { return (d >= lo && d <= hi) && d > 0.0f; }
  // The camera-frame row coordinate v of image row r (shared by the whole row).
  float RowV(int32_t r) const { return static_cast<float>(height - 1 - r) - cy; }
  // Mapper-frame point of column col at depth d in a row with coordinate v. The out-parameter form keeps
  // loops over whole rows vectorisable (GCC 12 does not vectorise through the Point3f return).
  void Point(int32_t col, float v, float d, float* x, float* y, float* h) const {
    const float xc = (static_cast<float>(col) - cx) * d * inv_f;
    const float yc = v * d * inv_f;
    *x = tx + cos_yaw * xc - sin_yaw * d;
    *y = ty - sin_yaw * xc - cos_yaw * d;
    *h = th + yc;
  }
  Point3f Point(int32_t col, float v, float d) const {
    Point3f p;
    Point(col, v, d, &p.x, &p.y, &p.h);
    return p;
  }
};
PixelBackprojector MakePixelBackprojector(const PinholeIntrinsics& intrinsics, const MapCameraPose& pose,
                                          const DepthValidRange& valid);

// One depth frame and everything its back-projection needs (BackprojectDepth's arguments in one place).
struct DepthFrame {
  ConstGridView<float> depth_m;
  PinholeIntrinsics intrinsics;
  MapCameraPose pose;
  BackprojectParams params;
  int32_t SampledColumns() const { return (intrinsics.width_px + params.pixel_stride - 1) / params.pixel_stride; }
  int32_t SampledRows() const { return (intrinsics.height_px + params.pixel_stride - 1) / params.pixel_stride; }
};

// kInvalidArgument when the depth image's shape differs from the intrinsics, pixel_stride < 1, the focal
// length is not positive or the pose is not finite; else kOk.
KernelStatus CheckDepthFrame(const DepthFrame& frame);

// Row buffers of BackprojectRow, sized by ResizeBackprojectedRow (reused row after row, frame after frame).
struct BackprojectedRow {
  std::vector<float> samples;  // the row's sampled depths when pixel_stride > 1
  std::vector<float> x, y, h;  // 0 where the depth is invalid
  std::vector<uint8_t> valid;  // 1 where the depth is valid
};
void ResizeBackprojectedRow(const DepthFrame& frame, BackprojectedRow* row);

// Back-projects the sampled pixels of image row r (columns 0, s, 2s, ... for pixel_stride s) into row->x/y/h
// and row->valid, element j for column j * s, without compaction (one vectorised loop). Valid entries equal
// BackprojectDepth's points bit for bit. `frame` must pass CheckDepthFrame; `row` sized for it.
void BackprojectRow(const DepthFrame& frame, const PixelBackprojector& backprojector, int32_t r, BackprojectedRow* row);

// Calls fn(pixel_index, x, y, h) for every valid sampled pixel in row-major order (BackprojectDepth's points
// and pixel indices, without the materialised cloud). `frame` must pass CheckDepthFrame.
template <class Fn>
void ForEachBackprojectedPoint(const DepthFrame& frame, BackprojectedRow* row, Fn&& fn) {
  ResizeBackprojectedRow(frame, row);
  const PixelBackprojector b = MakePixelBackprojector(frame.intrinsics, frame.pose, frame.params.valid);
  const int32_t stride = frame.params.pixel_stride, cols = frame.SampledColumns(), width = frame.intrinsics.width_px;
  for (int32_t r = 0; r < frame.intrinsics.height_px; r += stride) {
    BackprojectRow(frame, b, r, row);
    const uint8_t* valid = row->valid.data();
    for (int32_t j = 0; j < cols; ++j) {
      if (valid[j]) fn(r * width + j * stride, row->x[j], row->y[j], row->h[j]);
    }
  }
}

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
