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

PixelBackprojector MakePixelBackprojector(const PinholeIntrinsics& k, const MapCameraPose& pose,
                                          const DepthValidRange& valid) {
  PixelBackprojector b;
  b.inv_f = 1.0f / k.focal_px;
  b.cx = k.cx_px;
  b.cy = k.cy_px;
  b.cos_yaw = static_cast<float>(std::cos(pose.yaw_rad));
  b.sin_yaw = static_cast<float>(std::sin(pose.yaw_rad));
  b.tx = static_cast<float>(pose.x_m);
  b.ty = static_cast<float>(pose.y_m);
  b.th = static_cast<float>(pose.h_m);
  b.lo = valid.min_m;
  b.hi = valid.max_m;
  b.height = k.height_px;
  return b;
}

KernelStatus CheckDepthFrame(const DepthFrame& f) {
  const PinholeIntrinsics& k = f.intrinsics;
  const MapCameraPose& p = f.pose;
  if (f.depth_m.width != k.width_px || f.depth_m.height != k.height_px || f.params.pixel_stride < 1 ||
      !(k.focal_px > 0) || !std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.h_m) ||
      !std::isfinite(p.yaw_rad)) {
    return KernelStatus::kInvalidArgument;
  }
  return KernelStatus::kOk;
}

void ResizeBackprojectedRow(const DepthFrame& f, BackprojectedRow* row) {
  const std::size_t cols = static_cast<std::size_t>(f.SampledColumns());
  if (f.params.pixel_stride > 1) row->samples.resize(cols);
  row->x.resize(cols);
  row->y.resize(cols);
  row->h.resize(cols);
  row->valid.resize(cols);
}

namespace {

// The restrict-qualified pointers spare GCC runtime aliasing checks it would give up on (no vectorisation).
template <class ColumnOf>
void BackprojectSamples(const PixelBackprojector& backprojector, const float* __restrict depth, float v, int32_t cols,
                        ColumnOf column_of, float* __restrict xs, float* __restrict ys, float* __restrict hs,
                        uint8_t* __restrict valid) {
  const PixelBackprojector b = backprojector;
  for (int32_t j = 0; j < cols; ++j) {
    const float d = depth[j];
    const bool ok = b.Valid(d);
    float x, y, h;
    b.Point(column_of(j), v, d, &x, &y, &h);
    xs[j] = ok ? x : 0.0f;
    ys[j] = ok ? y : 0.0f;
    hs[j] = ok ? h : 0.0f;
    valid[j] = ok;
  }
}

}  // namespace

void BackprojectRow(const DepthFrame& f, const PixelBackprojector& b, int32_t r, BackprojectedRow* row) {
  const int32_t stride = f.params.pixel_stride, cols = f.SampledColumns();
  const float* depth = f.depth_m.row(r);
  const float v = b.RowV(r);
  if (stride == 1) {
    BackprojectSamples(
        b, depth, v, cols, [](int32_t j) { return j; }, row->x.data(), row->y.data(), row->h.data(), row->valid.data());
    return;
  }
  for (int32_t j = 0; j < cols; ++j) row->samples[static_cast<std::size_t>(j)] = depth[j * stride];
  BackprojectSamples(
      b, row->samples.data(), v, cols, [stride](int32_t j) { return j * stride; }, row->x.data(), row->y.data(),
      row->h.data(), row->valid.data());
}

KernelStatus BackprojectDepth(ConstGridView<float> depth_m, const PinholeIntrinsics& k, const MapCameraPose& pose,
                              const BackprojectParams& params, Span<Point3f> points_out, Span<int32_t> pixel_index_out,
                              std::size_t* num_points) {
  *num_points = 0;
  if (depth_m.width != k.width_px || depth_m.height != k.height_px || params.pixel_stride < 1 || k.focal_px <= 0) {
    return KernelStatus::kInvalidArgument;
  }
  const int32_t s = params.pixel_stride;
  const std::size_t sampled =
      static_cast<std::size_t>((k.height_px + s - 1) / s) * static_cast<std::size_t>((k.width_px + s - 1) / s);
  if (points_out.size() < sampled || (!pixel_index_out.empty() && pixel_index_out.size() < sampled)) {
    return KernelStatus::kBufferTooSmall;
  }
  const bool want_index = !pixel_index_out.empty();
  const PixelBackprojector b = MakePixelBackprojector(k, pose, params.valid);
  std::size_t n = 0;
  for (int32_t r = 0; r < k.height_px; r += s) {
    const float* row = depth_m.row(r);
    const float v = b.RowV(r);
    for (int32_t col = 0; col < k.width_px; col += s) {
      const float d = row[col];
      if (!b.Valid(d)) continue;
      points_out[n] = b.Point(col, v, d);
      if (want_index) pixel_index_out[n] = r * k.width_px + col;
      ++n;
    }
  }
  *num_points = n;
  return KernelStatus::kOk;
}

}  // namespace bn::kernels
