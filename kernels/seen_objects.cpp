#include "kernels/seen_objects.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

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
#if defined(__AVX512F__)
  // One compare into a mask register; GCC's reduction of the portable loop below takes a dozen instructions.
  return _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(ids), _mm512_set1_epi32(id)) == 0;
#else
  int32_t diff = 0;
#pragma GCC unroll 1
  for (int32_t i = 0; i < kChunk; ++i) diff |= ids[i] ^ id;
  return diff == 0;
#endif
}

// Bit i set where ids[i] differs from the id before it (ids[i - 1], or previous for i = 0), for 16 ids.
inline uint32_t ChunkChanges(const int32_t* ids, int32_t previous) {
#if defined(__AVX512F__)
  const __m512i v = _mm512_loadu_si512(ids);
  // The masked form: GCC 12's unmasked alignr passes an undefined vector it then warns about.
  const __m512i before = _mm512_mask_alignr_epi32(v, 0xFFFF, v, _mm512_set1_epi32(previous), 15);
  return _mm512_cmpneq_epi32_mask(v, before);
#else
  uint32_t changes = 0;
  for (int32_t i = 0; i < kChunk; ++i) changes |= static_cast<uint32_t>(ids[i] != (i ? ids[i - 1] : previous)) << i;
  return changes;
#endif
}

// Pass 2 on a source of the frame's valid points: for_each_point(fn, wanted, gap) calls fn(pixel_index, x, y, h)
// for the valid-depth pixels in pixel order, returning false to stop (then it returns false too). A source may
// leave out a point whose id fails wanted(id) if it calls gap() in its place (once for any number of such points
// in a row): a run of one id ends at a point of another id, seen or not. For the points of wanted ids this adds
// their count to valid_points[id] and their coordinate sums to sums[id], per run in point order (the seed's
// order of additions), and calls key_cell(id, y * width + x) for the fine cells (PointToCell) of those of ids
// with collects(id). False: a pixel index outside the image.
template <class ForEachPoint, class Wanted, class Collects, class KeyCell>
bool SumPointRuns(ConstGridView<int32_t> ids, const GridGeometry& fine, ForEachPoint&& for_each_point, Wanted&& wanted,
                  Collects&& collects, KeyCell&& key_cell, SeenObjectScratch* s) {
  const int64_t n_pix = static_cast<int64_t>(ids.width) * ids.height;
  int32_t run_id = -1, run = 0;
  bool run_wanted = false, run_collect = false;
  double rx = 0, ry = 0, rh = 0;
  auto flush = [&] {
    if (!run_wanted) return;
    s->valid_points[run_id] += run;
    SeenObjectScratch::Sum& sum = s->sums[run_id];
    sum.x += rx;
    sum.y += ry;
    sum.h += rh;
  };
  // A left-out point of an unwanted id: what seeing it would do (end the run; -1 is never wanted).
  auto end_run = [&] {
    if (run_id == -1) return;
    flush();
    run_id = -1;
    run_wanted = run_collect = false;
  };
  const bool in_image = for_each_point(
      [&](int32_t p, float x, float y, float h) {
        if (p < 0 || p >= n_pix) return false;
        const int32_t id = IdAt(ids, p);
        if (id != run_id) {
          flush();
          run_id = id;
          run = 0;
          rx = ry = rh = 0;
          run_wanted = wanted(id);
          run_collect = run_wanted && collects(id);
        }
        if (run_wanted) {
          ++run;
          rx += x;
          ry += y;
          rh += h;
        }
        Cell c;
        if (run_collect && PointToCell(fine, x, y, 0.0, &c)) key_cell(id, int64_t{c.y} * fine.width + c.x);
        return true;
      },
      wanted, end_run);
  flush();
  return in_image;
}

// The kernel around a pass 2: sum_candidates(is_candidate, collects, key_cell) fills valid_points and sums of the
// candidates as SumPointRuns does and returns false for a pixel index outside the image; for_each_point is a
// source as SumPointRuns takes (pass 3 paints from it). record_runs: pass 1 keeps its runs of eligible ids in
// s->runs for the pass 2 of the depth frame.
template <class ForEachPoint, class SumCandidates>
KernelStatus Accumulate(ConstGridView<int32_t> ids, ForEachPoint&& for_each_point, SumCandidates&& sum_candidates,
                        bool record_runs, Span<const uint8_t> flags, const SeenObjectRule& rule,
                        const GridGeometry& fine, GridView<uint8_t> target_cells, Span<SeenObject> objects,
                        SeenObjectScratch* s, Span<int32_t> accepted_out, std::size_t* num_accepted,
                        std::vector<uint64_t>* accepted_cells) {
  if (accepted_cells) accepted_cells->clear();
  const uint32_t n_obj = static_cast<uint32_t>(objects.size());
  const int64_t n_pix = static_cast<int64_t>(ids.width) * ids.height;
  s->pixels.resize(objects.size(), 0);
  s->valid_points.resize(objects.size(), 0);
  s->sums.resize(objects.size());
  s->touched.clear();
  s->runs.clear();

  // Pass 1: mask areas (every pixel, valid depth or not). Neighbouring pixels mostly share an id, so a row is
  // cut into runs of one id, each flushed once: a chunk of 16 pixels wholly inside the current run costs one
  // compare, another chunk only a step per id change in it.
  int32_t y = 0;
  auto flush_area = [&](int32_t id, int32_t begin, int32_t end) {
    if (static_cast<uint32_t>(id) >= n_obj || !(flags[id] & kObjectEligible)) return;
    if (s->pixels[id] == 0) s->touched.push_back(id);
    s->pixels[id] += end - begin;
    if (record_runs) s->runs.push_back({y, begin, end, id});
  };
  for (; y < ids.height; ++y) {
    const int32_t* r = ids.row(y);
    int32_t run_id = -1, begin = 0;  // -1 is never counted, so its empty run needs no special case
    auto cut = [&](int32_t x) {      // a new run starts at column x
      flush_area(run_id, begin, x);
      run_id = r[x];
      begin = x;
    };
    int32_t x = 0;
    for (; x + kChunk <= ids.width; x += kChunk) {
      if (ChunkIsAll(r + x, run_id)) continue;
      for (uint32_t changes = ChunkChanges(r + x, run_id); changes != 0; changes &= changes - 1) {
        cut(x + __builtin_ctz(changes));
      }
    }
    for (; x < ids.width; ++x) {
      if (r[x] != run_id) cut(x);
    }
    flush_area(run_id, begin, ids.width);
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
  // the memory once per accepted instance, so a rejected instance's points never reach it. The cells of
  // collecting candidates are keyed here too (the same points), and the keys of the rejected ones dropped
  // after the accept step.
  const bool collect = accepted_cells != nullptr;
  uint64_t call = 0;
  if (collect) {
    s->cell_keys.clear();
    if (s->cell_stamp.size() < fine.cell_count()) s->cell_stamp.resize(fine.cell_count(), 0);
    call = ++s->calls << 32;
  }
  auto is_candidate = [&](int32_t id) { return static_cast<uint32_t>(id) < n_obj && s->valid_points[id] != 0; };
  auto collects = [&](int32_t id) { return collect && (flags[id] & kObjectCollectCells); };
  auto key_cell = [&](int32_t id, int64_t fine_cell) {
    const size_t cell = static_cast<size_t>(fine_cell);
    const uint64_t stamp = call | static_cast<uint64_t>(id + 1);
    if (s->cell_stamp[cell] == stamp) return;  // another point of this instance in this cell, this frame
    s->cell_stamp[cell] = stamp;
    s->cell_keys.push_back(static_cast<uint64_t>(id) << 32 | cell);
  };
  if (!sum_candidates(is_candidate, collects, key_cell)) {
    clear();
    return KernelStatus::kInvalidArgument;
  }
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

// Pass 2 of the depth frame at pixel stride 1, from pass 1's runs instead of the pixels. Each run of a candidate
// adds its valid points' coordinates into 8 lanes per axis, with their |v| and the least non-zero |v|. Those
// sums equal the seed's point-order sums when every partial sum of the frame's points of the instance is exact
// in double, in any order: the points are multiples of 2^(e - 23) for e the exponent of the least |v|, so that
// holds while the sum of |v| stays below 2^53 of those units (2^52 here, for the rounding of the |v| sum).
// Instances without that certificate (tiny and large coordinates together) are summed again point by point.
typedef float Lane8f __attribute__((vector_size(32)));
typedef int32_t Lane8i __attribute__((vector_size(32)));
typedef double Lane8d __attribute__((vector_size(64)));

// *x = v[0, min(n, 8)) in lanes, zeros beyond n (which add nothing to the sums and are no least |v|). An out
// parameter: a vector return value would change the ABI of builds without AVX.
inline void LoadLanes(const float* v, int32_t n, Lane8f* x) {
  if (n >= 8) {
    std::memcpy(x, v, sizeof(*x));
    return;
  }
#if defined(__AVX512VL__)
  const __m256 m = _mm256_maskz_loadu_ps(static_cast<__mmask8>((1u << n) - 1), v);
  std::memcpy(x, &m, sizeof(*x));
#else
  float lanes[8] = {};
  for (int32_t i = 0; i < n; ++i) lanes[i] = v[i];
  std::memcpy(x, lanes, sizeof(*x));
#endif
}

void AddRunAxis(const float* __restrict v, int32_t j0, int32_t j1, double* __restrict sum, double* __restrict abs_sum,
                float* __restrict min_abs) {
  Lane8d total, magnitude;
  Lane8f least;
  std::memcpy(&total, sum, sizeof(total));
  std::memcpy(&magnitude, abs_sum, sizeof(magnitude));
  std::memcpy(&least, min_abs, sizeof(least));
  for (int32_t c = j0; c < j1; c += 8) {
    Lane8f x;
    LoadLanes(v + c, j1 - c, &x);
    Lane8i bits;
    std::memcpy(&bits, &x, sizeof(bits));
    bits &= 0x7fffffff;
    Lane8f a;
    std::memcpy(&a, &bits, sizeof(a));
    total += __builtin_convertvector(x, Lane8d);
    magnitude += __builtin_convertvector(a, Lane8d);
    least = ((a != 0) & (a < least)) ? a : least;
  }
  std::memcpy(sum, &total, sizeof(total));
  std::memcpy(abs_sum, &magnitude, sizeof(magnitude));
  std::memcpy(min_abs, &least, sizeof(least));
}

// The fine cells of points [j0, j1) of a row, y * width + x or -1 outside the grid: PointToCell's arithmetic
// (without its zero slack) in a loop GCC vectorises, division included.
void CellsOf(const GridGeometry& g, const float* __restrict xs, const float* __restrict ys, int32_t j0, int32_t j1,
             int64_t* __restrict cells) {
  const double ox = g.origin_x_m, oy = g.origin_y_m, res = g.resolution_m;
  const double w = g.width, h = g.height;
  for (int32_t j = j0; j < j1; ++j) {
    const double ix = std::floor((xs[j] - ox) / res), iy = std::floor((ys[j] - oy) / res);
    const bool inside = ix >= 0 && iy >= 0 && ix < w && iy < h;
    cells[j] = inside ? static_cast<int64_t>(iy * w + ix) : -1;
  }
}

void ResetLaneSums(SeenObjectScratch::LaneSums* l) {
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 8; ++i) {
      l->sum[a][i] = l->abs_sum[a][i] = 0;
      l->min_abs[a][i] = std::numeric_limits<float>::infinity();
    }
  }
}

// The lanes' sum of one axis into *out; false when it is not certified exact.
bool CertifiedSum(const SeenObjectScratch::LaneSums& l, int axis, double* out) {
  double total = 0, magnitude = 0;
  float least = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 8; ++i) {
    total += l.sum[axis][i];
    magnitude += l.abs_sum[axis][i];
    least = std::min(least, l.min_abs[axis][i]);
  }
  *out = total;
  return least == std::numeric_limits<float>::infinity() || magnitude < std::ldexp(1.0, 52 - 23 + std::ilogb(least));
}

// Pass 2 of the depth frame at pixel stride 1 (see the lane sums above): pass 1's runs of candidates, then
// the instances whose lane sums are not certified again point by point from for_each_point. Returns true.
template <class ForEachPoint, class IsCandidate, class Collects, class KeyCell>
bool SumCandidateRuns(const DepthFrame& frame, const PixelBackprojector& b, ConstGridView<int32_t> ids,
                      const GridGeometry& fine, ForEachPoint&& for_each_point, IsCandidate&& is_candidate,
                      Collects&& collects, KeyCell&& key_cell, SeenObjectScratch* s) {
  const std::size_t n_obj = s->valid_points.size();
  if (s->lane_sums.size() < n_obj) s->lane_sums.resize(n_obj);
  for (int32_t id : s->touched) {
    if (is_candidate(id)) ResetLaneSums(&s->lane_sums[static_cast<std::size_t>(id)]);
  }
  const float* axes[3] = {s->row.x.data(), s->row.y.data(), s->row.h.data()};
  const uint8_t* valid = s->row.valid.data();
  s->cells.resize(s->row.x.size());
  int32_t projected = -1;
  for (const SeenObjectScratch::Run& run : s->runs) {
    if (!is_candidate(run.id)) continue;
    if (run.row != projected) {
      BackprojectRow(frame, b, run.row, &s->row);
      projected = run.row;
    }
    int32_t count = 0;
    for (int32_t j = run.begin; j < run.end; ++j) count += valid[j];
    s->valid_points[run.id] += count;
    SeenObjectScratch::LaneSums& lanes = s->lane_sums[static_cast<std::size_t>(run.id)];
    for (int a = 0; a < 3; ++a) {
      AddRunAxis(axes[a], run.begin, run.end, lanes.sum[a], lanes.abs_sum[a], lanes.min_abs[a]);
    }
    if (collects(run.id)) {
      int64_t* cells = s->cells.data();
      CellsOf(fine, axes[0], axes[1], run.begin, run.end, cells);
      for (int32_t j = run.begin; j < run.end; ++j) {
        if (valid[j] && cells[j] >= 0) key_cell(run.id, cells[j]);
      }
    }
  }
  s->resum.assign(n_obj, 0);
  bool any_resum = false;
  for (int32_t id : s->touched) {
    if (!is_candidate(id)) continue;
    const SeenObjectScratch::LaneSums& lanes = s->lane_sums[static_cast<std::size_t>(id)];
    SeenObjectScratch::Sum& sum = s->sums[id];
    if (CertifiedSum(lanes, 0, &sum.x) & CertifiedSum(lanes, 1, &sum.y) & CertifiedSum(lanes, 2, &sum.h)) continue;
    s->resum[id] = 1;
    s->valid_points[id] = 1;
    sum = {0, 0, 0};
    any_resum = true;
  }
  if (any_resum) {
    auto resums = [&](int32_t id) { return static_cast<uint32_t>(id) < n_obj && s->resum[id]; };
    SumPointRuns(
        ids, fine, for_each_point, resums, [](int32_t) { return false; }, [](int32_t, int64_t) {}, s);
  }
  return true;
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
  auto sum_candidates = [&](auto&& is_candidate, auto&& collects, auto&& key_cell) {
    return SumPointRuns(ids, fine, for_each_point, is_candidate, collects, key_cell, s);
  };
  return Accumulate(ids, for_each_point, sum_candidates, false, flags, rule, fine, target_cells, objects, s,
                    accepted_out, num_accepted, accepted_cells);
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
  // At pixel stride 1 pass 1's runs are the sampled pixels' runs, so pass 2 can work on them.
  const bool by_runs = stride == 1;
  auto sum_candidates = [&](auto&& is_candidate, auto&& collects, auto&& key_cell) {
    return by_runs ? SumCandidateRuns(frame, b, ids, fine, for_each_point, is_candidate, collects, key_cell, s)
                   : SumPointRuns(ids, fine, for_each_point, is_candidate, collects, key_cell, s);
  };
  return Accumulate(ids, for_each_point, sum_candidates, by_runs, flags, rule, fine, target_cells, objects, s,
                    accepted_out, num_accepted, accepted_cells);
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
