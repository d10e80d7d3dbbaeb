#include "kernels/seen_objects.h"

#include <gtest/gtest.h>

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
  ASSERT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 10, 10}, {},
                                  objects, &scratch, accepted, &n_acc),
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
  for (int i = 0; i < 307; ++i) ids[i] = 1;          // 307 <= 307.2: rejected
  for (int i = 1000; i < 1308; ++i) ids[i] = 2;      // 308 > 307.2: accepted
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

TEST(AccumulateSeenObjects, IgnoresIdsOutsideTheObjectTable) {
  Scene s;
  s.Paint(7, 0, 50, 50, 0.0f, 0.0f);
  s.ids[60] = -3;
  std::vector<uint8_t> flags = {kObjectEligible, kObjectEligible};
  std::vector<SeenObject> objects(2);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  ASSERT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 4, 4}, {},
                                  objects, &scratch, {}, &n),
            KernelStatus::kOk);
  EXPECT_EQ(n, 0u);
}

TEST(AccumulateSeenObjects, RejectsMismatchedSpans) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  std::vector<uint8_t> flags = {0, kObjectEligible, 0};
  std::vector<SeenObject> objects(2);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  EXPECT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 4, 4}, {},
                                  objects, &scratch, {}, &n),
            KernelStatus::kInvalidArgument);
}

TEST(AccumulateSeenObjects, RejectsAPixelIndexOutsideTheImage) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  s.pixel[3] = Scene::W * Scene::H;
  std::vector<uint8_t> flags = {0, kObjectEligible};
  std::vector<SeenObject> objects(2);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  EXPECT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 4, 4}, {},
                                  objects, &scratch, {}, &n),
            KernelStatus::kInvalidArgument);
}

TEST(AccumulateSeenObjects, ReportsATooSmallAcceptedList) {
  Scene s;
  s.Paint(1, 0, 20, 20, 0.0f, 0.0f);
  s.Paint(2, 100, 20, 20, 0.0f, 0.0f);
  std::vector<uint8_t> flags = {0, kObjectEligible, kObjectEligible};
  std::vector<SeenObject> objects(3);
  std::vector<int32_t> accepted(1);
  SeenObjectScratch scratch;
  std::size_t n = 0;
  EXPECT_EQ(AccumulateSeenObjects(s.view(), s.points, s.pixel, flags, SeenObjectRule{}, GridGeometry{0, 0, 0.05, 4, 4}, {},
                                  objects, &scratch, accepted, &n),
            KernelStatus::kBufferTooSmall);
  EXPECT_EQ(accepted[0], 1);
}

}  // namespace
}  // namespace bn::kernels
