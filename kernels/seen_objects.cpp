#include "kernels/seen_objects.h"

#include <algorithm>
#include <cmath>

namespace bn::kernels {

namespace {

// The id under pixel index p = r * W + c. Contiguous images (every renderer buffer) index directly, which
// keeps the per-point division out of the two point passes.
inline int32_t IdAt(const ConstGridView<int32_t>& ids, int32_t p) {
  return ids.stride == ids.width ? ids.data[p] : ids(p % ids.width, p / ids.width);
}

}  // namespace

KernelStatus AccumulateSeenObjects(ConstGridView<int32_t> ids, Span<const Point3f> points, Span<const int32_t> pixel_index,
                                   Span<const uint8_t> flags, const SeenObjectRule& rule, const GridGeometry& fine,
                                   GridView<uint8_t> target_cells, Span<SeenObject> objects, SeenObjectScratch* s,
                                   Span<int32_t> accepted_out, std::size_t* num_accepted) {
  if (num_accepted) *num_accepted = 0;
  if (points.size() != pixel_index.size() || flags.size() != objects.size()) return KernelStatus::kInvalidArgument;
  const int64_t n_obj = static_cast<int64_t>(objects.size());
  const int64_t n_pix = static_cast<int64_t>(ids.width) * ids.height;
  s->pixels.resize(objects.size(), 0);
  s->valid_points.resize(objects.size(), 0);
  s->touched.clear();

  // Pass 1: mask areas (every pixel, valid depth or not).
  for (int32_t y = 0; y < ids.height; ++y) {
    const int32_t* r = ids.row(y);
    for (int32_t x = 0; x < ids.width; ++x) {
      const int32_t id = r[x];
      if (id < 0 || id >= n_obj || !(flags[id] & kObjectEligible)) continue;
      if (s->pixels[id]++ == 0) s->touched.push_back(id);
    }
  }
  // No instance covers enough of the image: nothing can be accepted, so the point passes are skipped (the
  // common frame when only goal classes are eligible).
  const double min_pixels = rule.min_area_fraction * static_cast<double>(n_pix);
  bool any_large = false;
  for (int32_t id : s->touched) any_large = any_large || static_cast<double>(s->pixels[id]) > min_pixels;
  if (!any_large) {
    for (int32_t id : s->touched) s->pixels[id] = 0;
    return KernelStatus::kOk;
  }
  // Pass 2: valid-depth points per instance.
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int32_t p = pixel_index[i];
    if (p < 0 || p >= n_pix) {
      for (int32_t id : s->touched) s->pixels[id] = s->valid_points[id] = 0;
      return KernelStatus::kInvalidArgument;
    }
    const int32_t id = IdAt(ids, p);
    if (id < 0 || id >= n_obj || !(flags[id] & kObjectEligible)) continue;
    ++s->valid_points[id];
  }
  std::sort(s->touched.begin(), s->touched.end());

  // Accept: area strictly above the fraction, enough valid points.
  std::size_t n_acc = 0;
  bool too_small = false;
  for (int32_t id : s->touched) {
    const bool ok = static_cast<double>(s->pixels[id]) > min_pixels && s->valid_points[id] >= rule.min_valid_points;
    if (!ok) {
      s->valid_points[id] = -1;  // marks "rejected" for pass 3
      continue;
    }
    SeenObject& o = objects[id];
    o.frames_accepted += 1;
    o.last_pixels = s->pixels[id];
    if (!accepted_out.empty() || num_accepted) {
      if (n_acc < accepted_out.size()) accepted_out[n_acc] = id;
      else if (!accepted_out.empty()) too_small = true;
      ++n_acc;
    }
  }
  // Pass 3: points of accepted instances -> sums and target cells.
  const bool paint = !target_cells.empty();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int32_t p = pixel_index[i];
    const int32_t id = IdAt(ids, p);
    if (id < 0 || id >= n_obj || !(flags[id] & kObjectEligible) || s->valid_points[id] < 0) continue;
    SeenObject& o = objects[id];
    const Point3f& q = points[i];
    o.points += 1;
    o.sum_x += q.x;
    o.sum_y += q.y;
    o.sum_h += q.h;
    if (paint && (flags[id] & kObjectPaintTarget)) {
      Cell c;
      if (PointToCell(fine, q.x, q.y, 0.0, &c) && target_cells.contains(c.x, c.y)) target_cells(c.x, c.y) = 1;
    }
  }
  for (int32_t id : s->touched) s->pixels[id] = s->valid_points[id] = 0;
  if (num_accepted) *num_accepted = accepted_out.empty() ? n_acc : std::min(n_acc, accepted_out.size());
  return too_small ? KernelStatus::kBufferTooSmall : KernelStatus::kOk;
}

}  // namespace bn::kernels
