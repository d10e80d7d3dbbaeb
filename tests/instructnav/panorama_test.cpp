// The intuition query's panorama: the code's 2 x 3 tiling of the odd scan views, the "Direction i" stamps,
// and the JPEG data URL that goes into the vision message.
#include "src/sim/instructnav_panorama.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <string>
#include <vector>

#include "tests/common/base64_decode.h"

namespace bn {
namespace {

using bn::testing::Base64Decode;

// A view filled with one colour per view index.
std::vector<uint8_t> SolidView(int w, int h, int i) {
  std::vector<uint8_t> v(static_cast<size_t>(w) * h * 3);
  for (size_t p = 0; p < v.size(); p += 3) {
    v[p] = static_cast<uint8_t>(20 * i);
    v[p + 1] = static_cast<uint8_t>(200 - 10 * i);
    v[p + 2] = 77;
  }
  return v;
}

// The kPanoramaViews scan views of w x h pixels, each SolidView(w, h, i), and the pointers RenderPanorama takes.
struct SolidViews {
  std::vector<std::vector<uint8_t>> rgb;
  std::array<const uint8_t*, kPanoramaViews> ptr{};
  SolidViews(int w, int h) {
    for (int i = 0; i < kPanoramaViews; ++i) rgb.push_back(SolidView(w, h, i));
    for (int i = 0; i < kPanoramaViews; ++i) ptr[static_cast<size_t>(i)] = rgb[static_cast<size_t>(i)].data();
  }
};

std::array<uint8_t, 3> Pixel(const std::vector<uint8_t>& rgb, int width, int x, int y) {
  const size_t o = (static_cast<size_t>(y) * width + x) * 3;
  return {rgb[o], rgb[o + 1], rgb[o + 2]};
}

TEST(PanoramaLayout, TheCodesCanvasAndTileOrigins) {
  const PanoramaLayout l{640, 480};
  EXPECT_EQ(l.canvas_width(), 1960);
  EXPECT_EQ(l.canvas_height(), 990);
  // Row 0: views 1, 3, 5; row 1: views 7, 9, 11.
  EXPECT_EQ(l.TileX(1), 0);
  EXPECT_EQ(l.TileY(1), 10);
  EXPECT_EQ(l.TileX(3), 650);
  EXPECT_EQ(l.TileX(5), 1300);
  EXPECT_EQ(l.TileY(5), 10);
  EXPECT_EQ(l.TileX(7), 0);
  EXPECT_EQ(l.TileY(7), 500);
  EXPECT_EQ(l.TileX(9), 650);
  EXPECT_EQ(l.TileX(11), 1300);
  EXPECT_EQ(l.TileY(11), 500);
  EXPECT_FALSE(PanoramaLayout::Tiled(0));
  EXPECT_FALSE(PanoramaLayout::Tiled(4));
  EXPECT_TRUE(PanoramaLayout::Tiled(11));
}

TEST(RenderPanorama, OddViewsLandInTheirTilesOnBlack) {
  const int w = 320, h = 240;
  const PanoramaLayout l{w, h};
  const SolidViews views(w, h);
  const auto& ptr = views.ptr;
  std::vector<uint8_t> canvas;
  ASSERT_TRUE(RenderPanorama(l, ptr, &canvas).ok());
  ASSERT_EQ(canvas.size(), static_cast<size_t>(l.canvas_width()) * l.canvas_height() * 3);
  const std::array<uint8_t, 3> black{0, 0, 0};
  for (int i = 1; i < kPanoramaViews; i += 2) {
    const auto want = Pixel(views.rgb[static_cast<size_t>(i)], w, 0, 0);
    // Corners and the bottom-right of each tile, away from the stamp at (100, 100).
    EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.TileX(i), l.TileY(i) + h - 1), want) << i;
    EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.TileX(i) + w - 1, l.TileY(i) + h - 1), want) << i;
    EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.TileX(i) + w - 1, l.TileY(i)), want) << i;
    // The 10-pixel gaps above and right of the tile stay black.
    EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.TileX(i) + 5, l.TileY(i) - 1), black) << i;
    EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.TileX(i) + w, l.TileY(i) + 5), black) << i;
    // The stamp: pure blue pixels (the code's BGR (255, 0, 0)) just above-right of the text origin.
    int blue = 0;
    for (int y = l.TileY(i) + 60; y < l.TileY(i) + 100; ++y) {
      for (int x = l.TileX(i) + 100; x < l.TileX(i) + w; ++x) {
        const auto p = Pixel(canvas, l.canvas_width(), x, y);
        blue += p[0] == 0 && p[1] == 0 && p[2] == 255;
      }
    }
    EXPECT_GT(blue, 200) << i;
  }
  // No even view is drawn: the bottom margin and the right margin are black.
  EXPECT_EQ(Pixel(canvas, l.canvas_width(), 5, l.canvas_height() - 1), black);
  EXPECT_EQ(Pixel(canvas, l.canvas_width(), l.canvas_width() - 1, 100), black);
}

TEST(RenderPanorama, MissingViewLeavesItsTileBlackAndEmptyLayoutFails) {
  const PanoramaLayout l{64, 48};
  std::array<const uint8_t*, kPanoramaViews> ptr{};
  std::vector<uint8_t> canvas;
  ASSERT_TRUE(RenderPanorama(l, ptr, &canvas).ok());
  for (uint8_t v : canvas) ASSERT_EQ(v, 0);
  EXPECT_FALSE(RenderPanorama(PanoramaLayout{0, 48}, ptr, &canvas).ok());
}

TEST(PanoramaDataUrl, DecodesBackToAJpegOfTheCanvasSize) {
  const int w = 160, h = 120;
  const PanoramaLayout l{w, h};
  const SolidViews views(w, h);
  const auto& ptr = views.ptr;
  auto url = PanoramaDataUrl(l, ptr, 95);
  ASSERT_TRUE(url.ok()) << url.status().ToString();
  const std::string prefix = "data:image/jpeg;base64,";
  ASSERT_EQ(url->compare(0, prefix.size(), prefix), 0);
  const std::string jpeg = Base64Decode(url->substr(prefix.size()));
  ASSERT_GT(jpeg.size(), 4u);
  EXPECT_EQ(static_cast<uint8_t>(jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<uint8_t>(jpeg[1]), 0xD8);  // SOI
  const std::vector<uint8_t> bytes(jpeg.begin(), jpeg.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, l.canvas_width());
  EXPECT_EQ(img.rows, l.canvas_height());
  // Colours survive (BGR in the decoded image): the bottom-left of view 7's tile.
  const cv::Vec3b p = img.at<cv::Vec3b>(l.TileY(7) + h - 5, l.TileX(7) + 5);
  const auto want = Pixel(views.rgb[7], w, 0, 0);
  EXPECT_NEAR(p[2], want[0], 6);
  EXPECT_NEAR(p[1], want[1], 6);
  EXPECT_NEAR(p[0], want[2], 6);
  EXPECT_FALSE(PanoramaDataUrl(l, ptr, 0).ok());
}

}  // namespace
}  // namespace bn
