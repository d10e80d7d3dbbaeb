#include "kernels/seen_objects.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace bn::kernels {
namespace {

// A 40 x 25 = 1000-pixel image: 0.1 % of it is 1 pixel, so an instance needs >= 2 pixels.
struct Scene {
  static constexpr int W = 40, H = 25;
  std::vector<int32_t> ids = std::vector<int32_t>(W * H, 0);
  std::vector<Point3f> points;
  std::vector<int32_t> pixel;
  void Paint(int id, int first_pixel, int n_pixels, int n_valid, float x, float y) {
    for (int i = 0; i < n_pixels; ++i) {
      ids[first_pixel + i] = id;
      if (i < n_valid) {
        points.push_back({x, y, 0.0f});
        pixel.push_back(first_pixel + i);
      }
    }
  }
  ConstGridView<int32_t> view() const { return ConstGridView<int32_t>(ids.data(), W, H); }
};

TEST(AccumulateSeenObjects, AppliesTheAreaAndValidPointRule) {
  Scene s;
  s.Paint(1, 0, 1, 1, 0.0f, 0.0f);      // 1 px: not more than 0.1 % of 1000
  s.Paint(2, 100, 30, 9, 0.1f, 0.1f);   // 9 valid points: rejected
  s.Paint(3, 200, 30, 10, 0.2f, 0.2f);  // accepted
  s.Paint(4, 300, 30, 30, 0.3f, 0.3f);  // ineligible class
  std::vector<uint8_t> flags = {0, kObjectEligible, kObjectEligible, kObjectEligible, 0};
  std::vector<SeenObject> objects(5);
  std::vector<int32_t> accepted(5);
  std::size_t n_acc = 0;
  SeenObjectScratch scratch;
  ASSERT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{},
                                  GridGeometry{0, 0, 0.05, 10, 10}, {}, objects, &scratch, accepted, &n_acc),
            KernelStatus::kOk);
  ASSERT_EQ(n_acc, 1u);
  EXPECT_EQ(accepted[0], 3);
  EXPECT_FALSE(objects[1].seen());
  EXPECT_FALSE(objects[2].seen());
  EXPECT_TRUE(objects[3].seen());
  EXPECT_FALSE(objects[4].seen());
  EXPECT_EQ(objects[3].points, 10);
  EXPECT_EQ(objects[3].last_pixels, 30);
  EXPECT_NEAR(objects[3].sum_x / objects[3].points, 0.2, 1e-6);
}

TEST(AccumulateSeenObjects, SeedThresholdAt640x480Is308Pixels) {
  constexpr int W = 640, H = 480;
  std::vector<int32_t> ids(W * H, 0);
  std::vector<Point3f> pts;
  std::vector<int32_t> pix;
  for (int i = 0; i < 307; ++i) ids[i] = 1;      // 307 <= 307.2: rejected
  for (int i = 1000; i < 1308; ++i) ids[i] = 2;  // 308 > 307.2: accepted
  for (int i = 0; i < 20; ++i) {
    pts.push_back({1.0f, 1.0f, 0.0f});
    pix.push_back(i);
    pts.push_back({1.0f, 1.0f, 0.0f});
    pix.push_back(1000 + i);
  }
  std::vector<uint8_t> flags = {0, kObjectEligible, kObjectEligible};
  std::vector<SeenObject> objects(3);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  ASSERT_EQ(AccumulateSeenObjects(ConstGridView<int32_t>(ids.data(), W, H), pts, pix, flags, SeenObjectRule{},
                                  GridGeometry{0, 0, 0.05, 10, 10}, {}, objects, &scratch, {}, &n),
            KernelStatus::kOk);
  EXPECT_EQ(n, 1u);
  EXPECT_FALSE(objects[1].seen());
  EXPECT_TRUE(objects[2].seen());
}

TEST(AccumulateSeenObjects, PaintsTargetCellsAndAccumulatesOverFrames) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.12f, 0.07f);  // fine cell (2, 1)
  std::vector<uint8_t> flags = {0, kObjectEligible | kObjectPaintTarget};
  std::vector<SeenObject> objects(2);
  std::vector<uint8_t> target(100, 0);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  const GridGeometry fine{0, 0, 0.05, 10, 10};
  for (int frame = 0; frame < 2; ++frame) {
    ASSERT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, fine,
                                    GridView<uint8_t>(target.data(), 10, 10), objects, &scratch, {}, &n),
              KernelStatus::kOk);
  }
  EXPECT_EQ(objects[1].frames_accepted, 2);
  EXPECT_EQ(objects[1].points, 40);
  EXPECT_EQ(target[1 * 10 + 2], 1);
  int painted = 0;
  for (uint8_t t : target) painted += t;
  EXPECT_EQ(painted, 1);
}

// A detector's false positive marks its cells with bit 2, a true instance with bit 1; a cell under both
// holds 3.
TEST(AccumulateSeenObjects, FalseDetectionsPaintTheirOwnBit) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.12f, 0.07f);    // true: fine cell (2, 1)
  s.Paint(2, 100, 20, 20, 0.32f, 0.07f);  // false: fine cell (6, 1)
  s.Paint(3, 200, 20, 20, 0.12f, 0.07f);  // false, on the true instance's cell
  std::vector<uint8_t> flags = {0, kObjectEligible | kObjectPaintTarget,
                                kObjectEligible | kObjectPaintTarget | kObjectFalseDetection,
                                kObjectEligible | kObjectPaintTarget | kObjectFalseDetection};
  std::vector<SeenObject> objects(4);
  std::vector<uint8_t> target(100, 0);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  const GridGeometry fine{0, 0, 0.05, 10, 10};
  ASSERT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, fine,
                                  GridView<uint8_t>(target.data(), 10, 10), objects, &scratch, {}, &n),
            KernelStatus::kOk);
  EXPECT_EQ(target[1 * 10 + 2], 3);
  EXPECT_EQ(target[1 * 10 + 6], 2);
  int painted = 0;
  for (uint8_t t : target) painted += t != 0;
  EXPECT_EQ(painted, 2);
}

// The kernel on `s` over a 4 x 4 grid of 5 cm cells without a paint target, with room for `num_objects` instances
// and `accepted` as the accepted list; `n` (when given) receives the count it reports.
KernelStatus AccumulateOnSmallGrid(const Scene& s, const std::vector<uint8_t>& flags, std::size_t num_objects,
                                   Span<int32_t> accepted = {}, std::size_t* n = nullptr) {
  std::vector<SeenObject> objects(num_objects);
  SeenObjectScratch scratch;
  std::size_t count = 0;
  const KernelStatus status =
      AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 4, 4}, {},
                            objects, &scratch, accepted, &count);
  if (n != nullptr) *n = count;
  return status;
}

TEST(AccumulateSeenObjects, IgnoresIdsOutsideTheObjectTable) {
  Scene s;
  s.Paint(7, 0, 50, 50, 0.0f, 0.0f);
  s.ids[60] = -3;
  std::size_t n = 0;
  ASSERT_EQ(AccumulateOnSmallGrid(s, {kObjectEligible, kObjectEligible}, 2, {}, &n), KernelStatus::kOk);
  EXPECT_EQ(n, 0u);
}

TEST(AccumulateSeenObjects, RejectsMismatchedSpans) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  EXPECT_EQ(AccumulateOnSmallGrid(s, {0, kObjectEligible, 0}, 2), KernelStatus::kInvalidArgument);
}

TEST(AccumulateSeenObjects, RejectsAPixelIndexOutsideTheImage) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  s.pixel[3] = Scene::W * Scene::H;
  EXPECT_EQ(AccumulateOnSmallGrid(s, {0, kObjectEligible}, 2), KernelStatus::kInvalidArgument);
}

TEST(AccumulateSeenObjects, ReportsATooSmallAcceptedList) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  s.Paint(2, 100, 20, 20, 0.0f, 0.0f);
  std::vector<int32_t> accepted(1);
  EXPECT_EQ(AccumulateOnSmallGrid(s, {0, kObjectEligible, kObjectEligible}, 3, accepted),
            KernelStatus::kBufferTooSmall);
  EXPECT_EQ(accepted[0], 1);
}

// The plain per-pixel rule, written without runs or candidate passes, as the reference for the kernel.
struct Reference {
  std::vector<SeenObject> objects;
  std::vector<uint8_t> target;
  std::vector<int32_t> accepted;
  std::vector<uint64_t> cells;  // sorted (id << 32 | cell) of the accepted collecting instances' points
  void Frame(const std::vector<int32_t>& ids, int w, int h, int stride, const std::vector<Point3f>& points,
             const std::vector<int32_t>& pixel, const std::vector<uint8_t>& flags, const GridGeometry& fine) {
    const int n_obj = static_cast<int>(objects.size());
    std::vector<int64_t> area(objects.size(), 0), valid(objects.size(), 0);
    auto id_at = [&](int p) { return ids[(p / w) * stride + p % w]; };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int id = ids[y * stride + x];
        if (id >= 0 && id < n_obj && (flags[id] & kObjectEligible)) ++area[id];
      }
    }
    for (int32_t p : pixel) {
      const int id = id_at(p);
      if (id >= 0 && id < n_obj && (flags[id] & kObjectEligible)) ++valid[id];
    }
    accepted.clear();
    cells.clear();
    for (int id = 0; id < n_obj; ++id) {
      if (!(area[id] > 0.001 * w * h && valid[id] >= 10)) continue;
      accepted.push_back(id);
      objects[id].frames_accepted += 1;
      objects[id].last_pixels = static_cast<int32_t>(area[id]);
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const int id = id_at(pixel[i]);
      if (!std::binary_search(accepted.begin(), accepted.end(), id)) continue;
      SeenObject& o = objects[id];
      o.points += 1;
      o.sum_x += points[i].x;
      o.sum_y += points[i].y;
      o.sum_h += points[i].h;
      Cell c;
      if ((flags[id] & kObjectPaintTarget) && PointToCell(fine, points[i].x, points[i].y, 0.0, &c) && c.x >= 0 &&
          c.x < fine.width && c.y >= 0 && c.y < fine.height) {
        target[static_cast<std::size_t>(c.y) * fine.width + c.x] = 1;
      }
      if ((flags[id] & kObjectCollectCells) && PointToCell(fine, points[i].x, points[i].y, 0.0, &c)) {
        cells.push_back(static_cast<uint64_t>(id) << 32 | (static_cast<uint64_t>(c.y) * fine.width + c.x));
      }
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  }
};

std::vector<uint64_t> SortedUnique(std::vector<uint64_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

TEST(AccumulateSeenObjects, MatchesThePerPixelRuleOnRandomBlockyFrames) {
  constexpr int W = 48, H = 30, kStride = 53, kObjects = 9;
  const GridGeometry fine{-1.0, -1.0, 0.1, 30, 30};
  std::mt19937 rng(11);
  std::vector<uint8_t> flags(kObjects);
  for (int id = 0; id < kObjects; ++id) {
    flags[id] = id == 0 ? 0
                        : static_cast<uint8_t>(kObjectEligible | (id % 3 == 0 ? kObjectPaintTarget : 0) |
                                               (id % 2 == 1 ? kObjectCollectCells : 0));
  }
  flags[5] = kObjectPaintTarget | kObjectCollectCells;  // not eligible: ignored even though it would paint
  Reference ref;
  ref.objects.resize(kObjects);
  ref.target.assign(fine.cell_count(), 0);
  std::vector<SeenObject> objects(kObjects);
  std::vector<uint8_t> target(fine.cell_count(), 0);
  SeenObjectScratch scratch;
  size_t collected = 0;
  for (int frame = 0; frame < 40; ++frame) {
    // Runs of random length with ids in [-1, kObjects + 1) (out-of-range ids must be ignored), some runs
    // crossing row ends; the padding beyond W in each row holds ids the view must never read.
    std::vector<int32_t> ids(static_cast<std::size_t>(kStride) * H, 3);
    int id = 0, left = 0;
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        if (left-- <= 0) {
          id = static_cast<int>(rng() % (kObjects + 2)) - 1;
          left = static_cast<int>(rng() % 90);
        }
        ids[static_cast<std::size_t>(y) * kStride + x] = id;
      }
    }
    std::vector<Point3f> points;
    std::vector<int32_t> pixel;
    for (int p = 0; p < W * H; ++p) {
      if (rng() % 4 == 0) continue;  // no valid depth
      pixel.push_back(p);
      points.push_back({static_cast<float>(rng() % 2000) / 1000.0f - 1.0f,
                        static_cast<float>(rng() % 2000) / 1000.0f - 1.0f, static_cast<float>(rng() % 1000) / 1000.0f});
    }
    ref.Frame(ids, W, H, kStride, points, pixel, flags, fine);
    std::vector<int32_t> accepted(kObjects);
    std::size_t n_acc = 0;
    std::vector<uint64_t> cells = {7};  // replaced, not appended to
    ASSERT_EQ(AccumulateSeenObjects(ConstGridView<int32_t>(ids.data(), W, H, kStride), points, pixel, flags,
                                    SeenObjectRule{}, fine, GridView<uint8_t>(target.data(), fine.width, fine.height),
                                    objects, &scratch, accepted, &n_acc, &cells),
              KernelStatus::kOk);
    ASSERT_EQ(SortedUnique(cells), ref.cells) << "frame " << frame;
    collected += ref.cells.size();
    ASSERT_EQ(std::vector<int32_t>(accepted.begin(), accepted.begin() + static_cast<std::ptrdiff_t>(n_acc)),
              ref.accepted)
        << "frame " << frame;
    for (int i = 0; i < kObjects; ++i) {
      EXPECT_EQ(objects[i].frames_accepted, ref.objects[i].frames_accepted) << "frame " << frame << " id " << i;
      EXPECT_EQ(objects[i].last_pixels, ref.objects[i].last_pixels) << "frame " << frame << " id " << i;
      ASSERT_EQ(objects[i].points, ref.objects[i].points) << "frame " << frame << " id " << i;
      // Sums are added per run and per frame, the reference per point: equal up to rounding.
      EXPECT_NEAR(objects[i].sum_x, ref.objects[i].sum_x, 1e-9 * (1 + objects[i].points));
      EXPECT_NEAR(objects[i].sum_y, ref.objects[i].sum_y, 1e-9 * (1 + objects[i].points));
      EXPECT_NEAR(objects[i].sum_h, ref.objects[i].sum_h, 1e-9 * (1 + objects[i].points));
    }
    ASSERT_EQ(target, ref.target) << "frame " << frame;
  }
  int accepted_frames = 0;
  for (const SeenObject& o : objects) accepted_frames += o.frames_accepted;
  EXPECT_GT(accepted_frames, 40);  // the fixture exercises acceptance, not only rejection
  EXPECT_GT(collected, 100u);
}

}  // namespace
}  // namespace bn::kernels

namespace bn::kernels {
namespace {

// The depth-frame overload (what the map stage runs) against the cloud overload fed with BackprojectDepth's
// points: the same acceptances, targets and bit-identical sums, for pixel strides 1 and 2.
TEST(AccumulateSeenObjects, OnTheDepthFrameEqualsTheCloudOverload) {
  constexpr int W = 100, H = 60, kObjects = 7;
  const PinholeIntrinsics k = HabitatPinhole(W, H, 79.0);
  const GridGeometry fine{-6.0, -6.0, 0.05, 240, 240};
  std::mt19937 rng(5);
  std::vector<uint8_t> flags(kObjects, kObjectEligible);
  flags[0] = 0;
  flags[2] |= kObjectPaintTarget;
  flags[3] |= kObjectCollectCells;
  flags[4] |= kObjectCollectCells | kObjectPaintTarget;
  for (int stride : {1, 2}) {
    std::vector<SeenObject> by_depth(kObjects), by_cloud(kObjects);
    std::vector<uint8_t> target_depth(fine.cell_count(), 0), target_cloud(fine.cell_count(), 0);
    SeenObjectScratch s1, s2;
    size_t collected = 0;
    int certified_frames = 0;  // stride 1: frames whose accepted sums all came from the lanes
    for (int frame = 0; frame < 12; ++frame) {
      std::vector<int32_t> ids(W * H);
      std::vector<float> depth(W * H);
      int id = 0, left = 0;
      for (int p = 0; p < W * H; ++p) {
        if (left-- <= 0) {
          id = static_cast<int>(rng() % (kObjects + 1)) - 1;
          left = static_cast<int>(rng() % 400);
        }
        ids[p] = id;
        depth[p] = rng() % 7 == 0 ? 0.0f : 0.3f + static_cast<float>(rng() % 4500) / 1000.0f;
      }
      const MapCameraPose pose{0.3 * frame, -0.2 * frame, 0.0, 0.5 * frame};
      BackprojectParams bp;
      bp.pixel_stride = stride;
      std::vector<Point3f> points(W * H);
      std::vector<int32_t> pixel(W * H);
      std::size_t n = 0;
      ASSERT_EQ(BackprojectDepth(ConstGridView<float>(depth.data(), W, H), k, pose, bp, points, pixel, &n),
                KernelStatus::kOk);
      points.resize(n);
      pixel.resize(n);
      std::vector<int32_t> acc1(kObjects), acc2(kObjects);
      std::size_t n1 = 0, n2 = 0;
      std::vector<uint64_t> cells1, cells2;
      const ConstGridView<int32_t> view(ids.data(), W, H);
      ASSERT_EQ(
          AccumulateSeenObjects(view, DepthFrame{ConstGridView<float>(depth.data(), W, H), k, pose, bp}, flags,
                                SeenObjectRule{}, fine, GridView<uint8_t>(target_depth.data(), fine.width, fine.height),
                                by_depth, &s1, acc1, &n1, &cells1),
          KernelStatus::kOk);
      ASSERT_EQ(AccumulateSeenObjects(view, points, pixel, flags, SeenObjectRule{}, fine,
                                      GridView<uint8_t>(target_cloud.data(), fine.width, fine.height), by_cloud, &s2,
                                      acc2, &n2, &cells2),
                KernelStatus::kOk);
      ASSERT_EQ(cells1, cells2);
      collected += cells1.size();
      if (stride == 1) certified_frames += std::count(s1.resum.begin(), s1.resum.end(), 1) == 0 && n1 > 0;
      ASSERT_EQ(n1, n2);
      ASSERT_EQ(acc1, acc2);
      for (int i = 0; i < kObjects; ++i) {
        ASSERT_EQ(by_depth[i].frames_accepted, by_cloud[i].frames_accepted);
        ASSERT_EQ(by_depth[i].points, by_cloud[i].points);
        ASSERT_EQ(by_depth[i].sum_x, by_cloud[i].sum_x);
        ASSERT_EQ(by_depth[i].sum_y, by_cloud[i].sum_y);
        ASSERT_EQ(by_depth[i].sum_h, by_cloud[i].sum_h);
      }
      ASSERT_EQ(target_depth, target_cloud);
    }
    int accepted = 0;
    for (const SeenObject& o : by_depth) accepted += o.frames_accepted;
    EXPECT_GT(accepted, 12);
    EXPECT_GT(std::count(target_depth.begin(), target_depth.end(), 1), 0);
    EXPECT_GT(collected, 0u);
    if (stride == 1) {
      EXPECT_GT(certified_frames, 6);
    }
  }
}

// The depth-frame overload sums a run's coordinates in lanes only when every partial sum is certified exact;
// here it cannot be: one object fills a 1280x960 frame, the row above the middle at 0.1 m gives heights of
// 6.4e-5 m (units of 2^-37) while the rest sums to ~1.8e6 m of |h|. The seed's point-order sum rounds, the lane sum
// rounds differently (checked, so the fixture can tell them apart), and the kernel must give the seed's bits.
TEST(AccumulateSeenObjects, OnTheDepthFrameSumsUncertifiedInstancesPointByPoint) {
  constexpr int W = 1280, H = 960;
  const PinholeIntrinsics k = HabitatPinhole(W, H, 79.0);
  const GridGeometry fine{-6.0, -6.0, 0.05, 240, 240};
  std::vector<int32_t> ids(W * H, 1);
  std::vector<float> depth(W * H);
  std::mt19937 rng(3);
  for (int p = 0; p < W * H; ++p) {
    const int r = p / W;
    depth[p] = r == H / 2 - 1 ? 0.1f + static_cast<float>(rng() % 1000) * 1e-5f
                              : 4.0f + static_cast<float>(rng() % 800) / 1000.0f;
  }
  const std::vector<uint8_t> flags = {0, kObjectEligible | kObjectCollectCells};
  const MapCameraPose pose{0.7, -0.4, 0.0, 0.3};
  const DepthFrame frame{ConstGridView<float>(depth.data(), W, H), k, pose, {}};
  std::vector<Point3f> points(W * H);
  std::vector<int32_t> pixel(W * H);
  std::size_t n = 0;
  ASSERT_EQ(BackprojectDepth(frame.depth_m, k, pose, {}, points, pixel, &n), KernelStatus::kOk);
  ASSERT_EQ(n, static_cast<std::size_t>(W * H));
  double sequential = 0, lanes[8] = {};
  for (std::size_t i = 0; i < n; ++i) {
    sequential += points[i].h;
    lanes[i % 8] += points[i].h;
  }
  double lane_sum = 0;
  for (double l : lanes) lane_sum += l;
  ASSERT_NE(sequential, lane_sum);

  std::vector<SeenObject> by_depth(2), by_cloud(2);
  SeenObjectScratch s1, s2;
  std::vector<int32_t> acc1(2), acc2(2);
  std::size_t n1 = 0, n2 = 0;
  std::vector<uint64_t> cells1, cells2;
  const ConstGridView<int32_t> view(ids.data(), W, H);
  ASSERT_EQ(AccumulateSeenObjects(view, frame, flags, SeenObjectRule{}, fine, {}, by_depth, &s1, acc1, &n1, &cells1),
            KernelStatus::kOk);
  ASSERT_EQ(
      AccumulateSeenObjects(view, points, pixel, flags, SeenObjectRule{}, fine, {}, by_cloud, &s2, acc2, &n2, &cells2),
      KernelStatus::kOk);
  ASSERT_EQ(n1, 1u);
  ASSERT_EQ(s1.resum.size(), 2u);
  EXPECT_EQ(s1.resum[1], 1) << "the instance's lane sums were not refused";
  EXPECT_EQ(by_depth[1].points, W * H);
  EXPECT_EQ(by_depth[1].sum_h, sequential);
  EXPECT_EQ(by_depth[1].sum_h, by_cloud[1].sum_h);
  EXPECT_EQ(by_depth[1].sum_x, by_cloud[1].sum_x);
  EXPECT_EQ(by_depth[1].sum_y, by_cloud[1].sum_y);
  EXPECT_EQ(cells1, cells2);
  EXPECT_FALSE(cells1.empty());
}

TEST(AccumulateSeenObjects, OnTheDepthFrameRejectsAMismatchedIdImage) {
  const PinholeIntrinsics k = HabitatPinhole(8, 6, 79.0);
  std::vector<float> depth(48, 1.0f);
  std::vector<int32_t> ids(48, 1);
  std::vector<uint8_t> flags(2, kObjectEligible);
  std::vector<SeenObject> objects(2);
  SeenObjectScratch s;
  const DepthFrame frame{ConstGridView<float>(depth.data(), 8, 6), k, MapCameraPose{}, {}};
  EXPECT_EQ(AccumulateSeenObjects(ConstGridView<int32_t>(ids.data(), 6, 8), frame, flags, SeenObjectRule{},
                                  GridGeometry{0, 0, 0.05, 4, 4}, {}, objects, &s, {}, nullptr),
            KernelStatus::kInvalidArgument);
}

}  // namespace
}  // namespace bn::kernels

namespace bn::kernels {
namespace {

// SumMaskOverIds against the pixel-by-pixel sum on images of runs (uniform chunks, chunks that change id
// inside, negative and too-large ids, lengths that are not a multiple of 16).
TEST(SumMaskOverIds, EqualsThePixelByPixelSum) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = static_cast<int>(rng() % 3000);
    std::vector<uint8_t> mask(static_cast<size_t>(1 + rng() % 40));
    for (uint8_t& m : mask) m = static_cast<uint8_t>(rng() % 3 == 0);
    std::vector<int32_t> ids(static_cast<size_t>(n));
    int32_t id = 0;
    for (int p = 0; p < n; ++p) {
      if (rng() % (trial % 2 ? 40 : 4) == 0) id = static_cast<int32_t>(rng() % 50) - 5;
      ids[static_cast<size_t>(p)] = id;
    }
    int64_t expected = 0;
    for (int32_t v : ids)
      expected += (v >= 0 && static_cast<size_t>(v) < mask.size()) ? mask[static_cast<size_t>(v)] : 0;
    ASSERT_EQ(SumMaskOverIds(ids, mask), expected) << "trial " << trial;
  }
  EXPECT_EQ(SumMaskOverIds({}, std::vector<uint8_t>{1}), 0);
}

}  // namespace
}  // namespace bn::kernels
