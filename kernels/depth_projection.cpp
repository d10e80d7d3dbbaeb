#include "kernels/depth_projection.h"

#include <cmath>

namespace bn::kernels {

PinholeIntrinsics HabitatPinhole(int32_t width_px, int32_t height_px, double hfov_deg) {
  PinholeIntrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  const double half = hfov_deg * 0.5 * M_PI / 180.0;
  k.focal_px = static_cast<float>((width_px / 2.0) / std::tan(half));
  k.cx_px = static_cast<float>((width_px - 1.0) / 2.0);
  k.cy_px = static_cast<float>((height_px - 1.0) / 2.0);
  return k;
}

KernelStatus BackprojectDepth(ConstGridView<float> depth_m, const PinholeIntrinsics& k, const MapCameraPose& pose,
                              const BackprojectParams& params, Span<Point3f> points_out, Span<int32_t> pixel_index_out,
                              std::size_t* num_points) {
  *num_points = 0;
  if (depth_m.width != k.width_px || depth_m.height != k.height_px || params.pixel_stride < 1 || k.focal_px <= 0) {
    return KernelStatus::kInvalidArgument;
  }
  const int32_t s = params.pixel_stride;
  const std::size_t sampled = static_cast<std::size_t>((k.height_px + s - 1) / s) * static_cast<std::size_t>((k.width_px + s - 1) / s);
  if (points_out.size() < sampled || (!pixel_index_out.empty() && pixel_index_out.size() < sampled)) {
    return KernelStatus::kBufferTooSmall;
  }
  const bool want_index = !pixel_index_out.empty();
  const float inv_f = 1.0f / k.focal_px;
  const float c = static_cast<float>(std::cos(pose.yaw_rad));
  const float sn = static_cast<float>(std::sin(pose.yaw_rad));
  const float tx = static_cast<float>(pose.x_m), ty = static_cast<float>(pose.y_m), th = static_cast<float>(pose.h_m);
  const float lo = params.valid.min_m, hi = params.valid.max_m;
  std::size_t n = 0;
  for (int32_t r = 0; r < k.height_px; r += s) {
    const float* row = depth_m.row(r);
    const float v = static_cast<float>(k.height_px - 1 - r) - k.cy_px;
    for (int32_t col = 0; col < k.width_px; col += s) {
      const float d = row[col];
      // Written so that NaN fails the test.
      if (!(d >= lo && d <= hi) || !(d > 0.0f)) continue;
      const float xc = (static_cast<float>(col) - k.cx_px) * d * inv_f;
      const float yc = v * d * inv_f;
      Point3f& p = points_out[n];
      p.x = tx + c * xc - sn * d;
      p.y = ty - sn * xc - c * d;
      p.h = th + yc;
      if (want_index) pixel_index_out[n] = r * k.width_px + col;
      ++n;
    }
  }
  *num_points = n;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
