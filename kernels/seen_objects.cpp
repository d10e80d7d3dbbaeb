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

// Pixels of one row compared a chunk at a time: a chunk wholly inside the current run costs one branch.
constexpr int32_t kChunk = 16;

inline bool ChunkIsAll(const int32_t* ids, int32_t id) {
  int32_t diff = 0;
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) diff |= ids[i] ^ id;
  return diff == 0;
}

// The kernel over any source of the frame's valid points: for_each_point(fn, wanted, gap) calls
// fn(pixel_index, x, y, h) for the valid-depth pixels in pixel order, returning false to stop (then it returns
// false too). A source may leave out a point whose id fails wanted(id) if it calls gap() in its place (once
// for any number of such points in a row): the passes only need to know that a point of another id came
// between two they see, since their runs of one id end there.
template <class ForEachPoint>
KernelStatus Accumulate(ConstGridView<int32_t> ids, ForEachPoint&& for_each_point, Span<const uint8_t> flags,
                        const SeenObjectRule& rule, const GridGeometry& fine, GridView<uint8_t> target_cells,
                        Span<SeenObject> objects, SeenObjectScratch* s, Span<int32_t> accepted_out,
                        std::size_t* num_accepted, std::vector<uint64_t>* accepted_cells) {
  if (accepted_cells) accepted_cells->clear();
  const uint32_t n_obj = static_cast<uint32_t>(objects.size());
  const int64_t n_pix = static_cast<int64_t>(ids.width) * ids.height;
  s->pixels.resize(objects.size(), 0);
  s->valid_points.resize(objects.size(), 0);
  s->sums.resize(objects.size());
  s->touched.clear();

  // Pass 1: mask areas (every pixel, valid depth or not). Neighbouring pixels mostly share an id, so runs
  // are counted in a register and flushed when the id changes.
  auto flush_area = [&](int32_t id, int32_t run) {
    if (static_cast<uint32_t>(id) >= n_obj || !(flags[id] & kObjectEligible)) return;
    if (s->pixels[id] == 0) s->touched.push_back(id);
    s->pixels[id] += run;
  };
  for (int32_t y = 0; y < ids.height; ++y) {
    const int32_t* r = ids.row(y);
    int32_t run_id = -1, run = 0;  // -1 is never counted, so its empty run needs no special case
    auto extend = [&](int32_t id) {
      if (id == run_id) {
        ++run;
        return;
      }
      flush_area(run_id, run);
      run_id = id;
      run = 1;
    };
    int32_t x = 0;
    for (; x + kChunk <= ids.width; x += kChunk) {
      if (ChunkIsAll(r + x, run_id)) {
        run += kChunk;
        continue;
      }
      for (int32_t i = x; i < x + kChunk; ++i) extend(r[i]);
    }
    for (; x < ids.width; ++x) extend(r[x]);
    flush_area(run_id, run);
  }
  // Only instances above the area threshold can be accepted; they are the candidates of the point pass,
  // marked by valid_points = 1 (the count is kept off by one so that 0 means "not a candidate", which is
  // also what every untouched or ineligible id holds). No candidate: the point pass is skipped (the common
  // frame when only goal classes are eligible).
  const double min_pixels = rule.min_area_fraction * static_cast<double>(n_pix);
  bool any_candidate = false;
  for (int32_t id : s->touched) {
    if (static_cast<double>(s->pixels[id]) > min_pixels) {
      s->valid_points[id] = 1;
      s->sums[id] = {0, 0, 0};
      any_candidate = true;
    }
  }
  auto clear = [&] {
    for (int32_t id : s->touched) s->pixels[id] = s->valid_points[id] = 0;
  };
  if (!any_candidate) {
    clear();
    return KernelStatus::kOk;
  }
  // Pass 2: valid-depth points and coordinate sums of the candidates. The sums are per frame and added to
  // the memory once per accepted instance, so a rejected instance's points never reach it. Points come in
  // pixel order, so runs of one id are again summed in registers. The cells of collecting candidates are
  // keyed here too (the same points), and the keys of the rejected ones dropped after the accept step.
  const bool collect = accepted_cells != nullptr;
  uint64_t call = 0;
  if (collect) {
    s->cell_keys.clear();
    if (s->cell_stamp.size() < fine.cell_count()) s->cell_stamp.resize(fine.cell_count(), 0);
    call = ++s->calls << 32;
  }
  int32_t run_id = -1, run = 0;
  bool run_candidate = false, run_collect = false;
  double rx = 0, ry = 0, rh = 0;
  auto flush_points = [&] {
    if (!run_candidate) return;
    s->valid_points[run_id] += run;
    SeenObjectScratch::Sum& sum = s->sums[run_id];
    sum.x += rx;
    sum.y += ry;
    sum.h += rh;
  };
  auto is_candidate = [&](int32_t id) { return static_cast<uint32_t>(id) < n_obj && s->valid_points[id] != 0; };
  // A left-out point of a non-candidate: what seeing it would do (end the run; -1 is never a candidate).
  auto end_run = [&] {
    if (run_id == -1) return;
    flush_points();
    run_id = -1;
    run_candidate = run_collect = false;
  };
  const bool in_image = for_each_point(
      [&](int32_t p, float x, float y, float h) {
        if (p < 0 || p >= n_pix) return false;
        const int32_t id = IdAt(ids, p);
        if (id != run_id) {
          flush_points();
          run_id = id;
          run = 0;
          rx = ry = rh = 0;
          run_candidate = is_candidate(id);
          run_collect = collect && run_candidate && (flags[id] & kObjectCollectCells);
        }
        if (run_candidate) {
          ++run;
          rx += x;
          ry += y;
          rh += h;
        }
        Cell c;
        if (run_collect && PointToCell(fine, x, y, 0.0, &c)) {
          const size_t cell = static_cast<size_t>(c.y) * static_cast<size_t>(fine.width) + static_cast<size_t>(c.x);
          const uint64_t stamp = call | static_cast<uint64_t>(id + 1);
          if (s->cell_stamp[cell] != stamp) {  // else another point of this instance in this cell, this frame
            s->cell_stamp[cell] = stamp;
            s->cell_keys.push_back(static_cast<uint64_t>(id) << 32 | cell);
          }
        }
        return true;
      },
      is_candidate, end_run);
  if (!in_image) {
    clear();
    return KernelStatus::kInvalidArgument;
  }
  flush_points();
  std::sort(s->touched.begin(), s->touched.end());

  // Accept: area strictly above the fraction, enough valid points. Accepted instances are re-marked -1 for
  // pass 3 and the cell keys.
  const bool paint = !target_cells.empty();
  bool any_paint = false;
  std::size_t n_acc = 0;
  bool too_small = false;
  for (int32_t id : s->touched) {
    const int32_t valid = s->valid_points[id] - 1;
    if (valid < rule.min_valid_points) continue;  // also every non-candidate (valid = -1)
    SeenObject& o = objects[id];
    o.frames_accepted += 1;
    o.last_pixels = s->pixels[id];
    o.points += valid;
    o.sum_x += s->sums[id].x;
    o.sum_y += s->sums[id].y;
    o.sum_h += s->sums[id].h;
    s->valid_points[id] = -1;
    any_paint = any_paint || (paint && (flags[id] & kObjectPaintTarget));
    if (!accepted_out.empty() || num_accepted) {
      if (n_acc < accepted_out.size())
        accepted_out[n_acc] = id;
      else if (!accepted_out.empty())
        too_small = true;
      ++n_acc;
    }
  }
  // Pass 3 (only when an accepted instance paints, i.e. a goal is in view): its points' fine cells.
  if (any_paint) {
    auto paints = [&](int32_t id) {
      return static_cast<uint32_t>(id) < n_obj && s->valid_points[id] == -1 && (flags[id] & kObjectPaintTarget);
    };
    for_each_point(
        [&](int32_t p, float x, float y, float) {
          const int32_t id = IdAt(ids, p);
          if (!paints(id)) return true;
          Cell c;
          if (PointToCell(fine, x, y, 0.0, &c) && target_cells.contains(c.x, c.y)) {
            target_cells(c.x, c.y) |= (flags[id] & kObjectFalseDetection) ? 2 : 1;
          }
          return true;
        },
        paints, [] {});
  }
  if (collect) {
    for (uint64_t key : s->cell_keys) {
      if (s->valid_points[key >> 32] == -1) accepted_cells->push_back(key);
    }
  }
  clear();
  if (num_accepted) *num_accepted = accepted_out.empty() ? n_acc : std::min(n_acc, accepted_out.size());
  return too_small ? KernelStatus::kBufferTooSmall : KernelStatus::kOk;
}

}  // namespace

KernelStatus AccumulateSeenObjects(ConstGridView<int32_t> ids, Span<const Point3f> points,
                                   Span<const int32_t> pixel_index, Span<const uint8_t> flags,
                                   const SeenObjectRule& rule, const GridGeometry& fine, GridView<uint8_t> target_cells,
                                   Span<SeenObject> objects, SeenObjectScratch* s, Span<int32_t> accepted_out,
                                   std::size_t* num_accepted, std::vector<uint64_t>* accepted_cells) {
  if (num_accepted) *num_accepted = 0;
  if (accepted_cells) accepted_cells->clear();
  if (points.size() != pixel_index.size() || flags.size() != objects.size()) return KernelStatus::kInvalidArgument;
  auto for_each_point = [&](auto&& fn, auto&&, auto&&) {  // every point: fn itself skips the unwanted ones
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!fn(pixel_index[i], points[i].x, points[i].y, points[i].h)) return false;
    }
    return true;
  };
  return Accumulate(ids, for_each_point, flags, rule, fine, target_cells, objects, s, accepted_out, num_accepted,
                    accepted_cells);
}

KernelStatus AccumulateSeenObjects(ConstGridView<int32_t> ids, const DepthFrame& frame, Span<const uint8_t> flags,
                                   const SeenObjectRule& rule, const GridGeometry& fine, GridView<uint8_t> target_cells,
                                   Span<SeenObject> objects, SeenObjectScratch* s, Span<int32_t> accepted_out,
                                   std::size_t* num_accepted, std::vector<uint64_t>* accepted_cells) {
  if (num_accepted) *num_accepted = 0;
  if (accepted_cells) accepted_cells->clear();
  if (flags.size() != objects.size() || CheckDepthFrame(frame) != KernelStatus::kOk ||
      ids.width != frame.intrinsics.width_px || ids.height != frame.intrinsics.height_px) {
    return KernelStatus::kInvalidArgument;
  }
  // Every pixel index of the frame is inside the image. Rows without a wanted pixel are not back-projected
  // (most of a frame is wall, floor and other ineligible or small instances); their valid points are one gap.
  ResizeBackprojectedRow(frame, &s->row);
  const PixelBackprojector b = MakePixelBackprojector(frame.intrinsics, frame.pose, frame.params.valid);
  const int32_t stride = frame.params.pixel_stride, cols = frame.SampledColumns(), width = frame.intrinsics.width_px;
  auto for_each_point = [&](auto&& fn, auto&& wanted, auto&& gap) {
    for (int32_t r = 0; r < frame.intrinsics.height_px; r += stride) {
      const int32_t* id_row = ids.row(r);
      bool any_wanted = false;
      int32_t unwanted = -1;  // the last id found unwanted: neighbouring pixels mostly repeat it
      auto test = [&](int32_t id) {
        if (id == unwanted) return;
        if (wanted(id)) any_wanted = true;
        unwanted = id;
      };
      int32_t j = 0;
      if (stride == 1) {  // whole chunks of the last unwanted id cost one test
        for (; j + kChunk <= cols && !any_wanted; j += kChunk) {
          if (ChunkIsAll(id_row + j, unwanted)) continue;
          for (int32_t i = j; i < j + kChunk && !any_wanted; ++i) test(id_row[i]);
        }
      }
      for (; j < cols && !any_wanted; ++j) test(id_row[j * stride]);
      if (!any_wanted) {
        const float* depth = frame.depth_m.row(r);
        for (int32_t j = 0; j < cols; ++j) {
          if (b.Valid(depth[j * stride])) {
            gap();
            break;
          }
        }
        continue;
      }
      BackprojectRow(frame, b, r, &s->row);
      const uint8_t* valid = s->row.valid.data();
      for (int32_t j = 0; j < cols; ++j) {
        if (!valid[j]) continue;
        const int32_t id = id_row[j * stride];
        if (wanted(id)) {
          fn(r * width + j * stride, s->row.x[j], s->row.y[j], s->row.h[j]);
        } else {
          gap();
        }
      }
    }
    return true;
  };
  return Accumulate(ids, for_each_point, flags, rule, fine, target_cells, objects, s, accepted_out, num_accepted,
                    accepted_cells);
}

int64_t SumMaskOverIds(Span<const int32_t> ids, Span<const uint8_t> mask) {
  const uint32_t size = static_cast<uint32_t>(mask.size());
  auto value = [&](int32_t id) -> int64_t {
    const uint32_t u = static_cast<uint32_t>(id);  // negative ids wrap past size
    return u < size ? mask[u] : 0;
  };
  const int64_t n = static_cast<int64_t>(ids.size());
  int64_t sum = 0, p = 0;
  for (; p + kChunk <= n; p += kChunk) {
    const int32_t first = ids[p];
    if (ChunkIsAll(&ids[p], first)) {
      sum += kChunk * value(first);
      continue;
    }
    for (int64_t q = p; q < p + kChunk; ++q) sum += value(ids[q]);
  }
  for (; p < n; ++p) sum += value(ids[p]);
  return sum;
}

}  // namespace bn::kernels
