#include "kernels/frontier.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>
#include <string>
#include <vector>

namespace bn::kernels {
namespace {

// Builds a label grid from rows of text (row 0 = iy 0): '#' obstacle, '.' navigable, ' ' unknown, 's' seen.
struct Labels {
  int w = 0, h = 0;
  std::vector<uint8_t> data;
  explicit Labels(const std::vector<std::string>& rows) {
    h = static_cast<int>(rows.size());
    w = static_cast<int>(rows[0].size());
    data.resize(w * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const char c = rows[y][x];
        data[y * w + x] = c == '#'   ? kLabelObstacle
                          : c == '.' ? kLabelNavigable
                          : c == 's' ? kLabelSeen
                                     : kLabelUnknown;
      }
    }
  }
  Labels(int w_, int h_) : w(w_), h(h_), data(w_ * h_, kLabelUnknown) {}
  ConstGridView<uint8_t> view() const { return ConstGridView<uint8_t>(data.data(), w, h); }
};

std::vector<std::string> Draw(const Labels& l, const std::vector<Cell>& cells) {
  std::vector<std::string> rows(l.h, std::string(l.w, '-'));
  for (const Cell& c : cells) rows[c.y][c.x] = 'F';
  return rows;
}

std::vector<Cell> Frontiers(const Labels& l, FrontierRule rule) {
  std::vector<Cell> cells(l.w * l.h);
  std::size_t n = 0;
  FrontierScratch scratch;
  EXPECT_EQ(ExtractFrontiers(l.view(), rule, &scratch, cells, &n, {}), KernelStatus::kOk);
  cells.resize(n);
  return cells;
}

TEST(ExtractFrontiersCode, OuterRimOfABlobWithoutObstacles) {
  Labels l({"       ", " ..... ", " ..... ", " ..... ", "       "});
  const std::vector<std::string> expect = {"-------", "-FFFFF-", "-F---F-", "-FFFFF-", "-------"};
  EXPECT_EQ(Draw(l, Frontiers(l, FrontierRule::kCodeOuterContour)), expect);
}

TEST(ExtractFrontiersCode, HoleBordersAndIslandsInHolesAreNotFrontiers) {
  // A navigable ring around an unknown hole that holds a navigable island: RETR_EXTERNAL keeps only the
  // ring's outer contour.
  Labels l({".........", ".       .", ". ..... .", ". .   . .", ". ..... .", ".       .", "........."});
  std::vector<std::string> expect(7, std::string(9, '-'));
  for (int x = 0; x < 9; ++x) expect[0][x] = expect[6][x] = 'F';
  for (int y = 0; y < 7; ++y) expect[y][0] = expect[y][8] = 'F';
  EXPECT_EQ(Draw(l, Frontiers(l, FrontierRule::kCodeOuterContour)), expect);
}

TEST(ExtractFrontiersCode, CellsNextToObstaclesAreRemoved) {
  Labels l({"#########", "#.......#", "#........", "#........", "#........", "#.......#", "#########"});
  // The rim cells touch obstacles everywhere except in the middle of the opening on the right.
  std::vector<std::string> expect(7, std::string(9, '-'));
  expect[3][8] = 'F';
  EXPECT_EQ(Draw(l, Frontiers(l, FrontierRule::kCodeOuterContour)), expect);
}

TEST(ExtractFrontiersCode, DiagonalGapsDoNotConnectTheInsideToTheOutside) {
  // Navigable blobs are 8-connected, the background 4-connected: the inner cell is enclosed.
  Labels l({" . ", ". .", " . "});
  const std::vector<std::string> expect = {"-F-", "F-F", "-F-"};
  EXPECT_EQ(Draw(l, Frontiers(l, FrontierRule::kCodeOuterContour)), expect);
}

TEST(ExtractFrontiersPaper, NavigableCellsNextToUnknown) {
  Labels l({"sssss", "s...s", "s... ", "s...s", "sssss"});
  const std::vector<std::string> expect = {"-----", "---F-", "---F-", "---F-", "-----"};
  EXPECT_EQ(Draw(l, Frontiers(l, FrontierRule::kPaperExploredUnknown)), expect);
}

TEST(ExtractFrontiersPaper, TheGridBorderCountsAsUnknown) {
  Labels l({"..", ".."});
  EXPECT_EQ(Frontiers(l, FrontierRule::kPaperExploredUnknown).size(), 4u);
}

TEST(ExtractFrontiers, EmitsTheSeedOrderAscendingXThenY) {
  Labels l({"..", ".."});
  const std::vector<Cell> c = Frontiers(l, FrontierRule::kCodeOuterContour);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0], (Cell{0, 0}));
  EXPECT_EQ(c[1], (Cell{0, 1}));
  EXPECT_EQ(c[2], (Cell{1, 0}));
  EXPECT_EQ(c[3], (Cell{1, 1}));
}

TEST(ExtractFrontiers, ReportsATooSmallOutput) {
  Labels l({"...", "..."});
  std::vector<Cell> cells(3);
  std::size_t n = 0;
  FrontierScratch scratch;
  EXPECT_EQ(ExtractFrontiers(l.view(), FrontierRule::kCodeOuterContour, &scratch, cells, &n, {}),
            KernelStatus::kBufferTooSmall);
}

TEST(ExtractFrontiers, RejectsAMaskOfAnotherShape) {
  Labels l({"...", "..."});
  std::vector<Cell> cells(6);
  std::vector<uint8_t> mask(4);
  std::size_t n = 0;
  FrontierScratch scratch;
  EXPECT_EQ(ExtractFrontiers(l.view(), FrontierRule::kCodeOuterContour, &scratch, cells, &n,
                             GridView<uint8_t>(mask.data(), 2, 2)),
            KernelStatus::kInvalidArgument);
}

// The seed's rule run through OpenCV on the seed's [ix][iy] matrix.
std::vector<uint8_t> OpenCvFrontierMask(const Labels& l) {
  cv::Mat nav(l.w, l.h, CV_8U, cv::Scalar(0)), obst(l.w, l.h, CV_8U, cv::Scalar(0));
  for (int y = 0; y < l.h; ++y) {
    for (int x = 0; x < l.w; ++x) {
      const uint8_t v = l.data[y * l.w + x];
      if (v == kLabelNavigable) nav.at<uint8_t>(x, y) = 255;
      if (v == kLabelObstacle) obst.at<uint8_t>(x, y) = 255;
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(nav, contours, hierarchy, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat border(l.w, l.h, CV_8U, cv::Scalar(0));
  cv::drawContours(border, contours, -1, cv::Scalar(255), 1);
  cv::Mat dil;
  cv::dilate(obst, dil, cv::Mat::ones(3, 3, CV_8U));
  std::vector<uint8_t> mask(l.w * l.h, 0);
  for (int y = 0; y < l.h; ++y) {
    for (int x = 0; x < l.w; ++x) mask[y * l.w + x] = border.at<uint8_t>(x, y) > 0 && dil.at<uint8_t>(x, y) == 0;
  }
  return mask;
}

TEST(ExtractFrontiersCode, EqualsOpenCvOnRandomGrids) {
  std::mt19937 rng(11);
  FrontierScratch scratch;
  int total_frontier = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 3 + static_cast<int>(rng() % 40), h = 3 + static_cast<int>(rng() % 40);
    Labels l(w, h);
    const double p_nav = 0.3 + 0.6 * (rng() % 100) / 100.0, p_obst = 0.15 * (rng() % 100) / 100.0;
    std::uniform_real_distribution<double> u(0, 1);
    for (auto& v : l.data) {
      const double r = u(rng);
      v = r < p_obst ? kLabelObstacle : r < p_obst + p_nav ? kLabelNavigable : kLabelUnknown;
    }
    std::vector<Cell> cells(w * h);
    std::vector<uint8_t> mask(w * h);
    std::size_t n = 0;
    ASSERT_EQ(ExtractFrontiers(l.view(), FrontierRule::kCodeOuterContour, &scratch, cells, &n,
                               GridView<uint8_t>(mask.data(), w, h)),
              KernelStatus::kOk);
    const std::vector<uint8_t> ref = OpenCvFrontierMask(l);
    ASSERT_EQ(mask, ref) << "trial " << trial << " " << w << "x" << h;
    total_frontier += static_cast<int>(n);
    for (std::size_t i = 1; i < n; ++i) {
      ASSERT_TRUE(cells[i - 1].x < cells[i].x || (cells[i - 1].x == cells[i].x && cells[i - 1].y < cells[i].y));
    }
  }
  EXPECT_GT(total_frontier, 1000);
}

// Owns fine layers for RasterizeCoarseLabels.
struct Fine {
  std::vector<float> obst, nav;
  std::vector<uint16_t> count;
  std::vector<uint8_t> expl;
  FineLayers layers;
  explicit Fine(GridGeometry g)
      : obst(g.cell_count()), nav(g.cell_count()), count(g.cell_count()), expl(g.cell_count()) {
    layers = FineLayers{
        g, GridView<float>(obst.data(), g.width, g.height), GridView<float>(nav.data(), g.width, g.height),
        GridView<uint16_t>(count.data(), g.width, g.height), GridView<uint8_t>(expl.data(), g.width, g.height)};
    ResetFineLayers(layers);
  }
};

TEST(RasterizeCoarseLabels, ObstacleOverridesNavigableAndSeenIsLowest) {
  Fine f(GridGeometry{0.0, 0.0, 0.05, 8, 4});  // 0.4 x 0.2 m
  // Coarse 0.2 m cells aligned with the fine grid: fine columns 0-3 -> coarse 0, 4-7 -> coarse 1.
  f.layers.nav_h(0, 0) = -0.9f;
  f.layers.obstacle_min_h(3, 3) = -0.5f;  // same coarse cell as the navigable one
  f.layers.nav_h(5, 1) = -0.9f;
  f.layers.explored(6, 2) = 1;
  const GridGeometry coarse{0.0, 0.0, 0.2, 3, 1};
  std::vector<uint8_t> labels(3);
  ASSERT_EQ(RasterizeCoarseLabels(f.layers, coarse, GridView<uint8_t>(labels.data(), 3, 1)), KernelStatus::kOk);
  EXPECT_EQ(labels[0], kLabelObstacle);
  EXPECT_EQ(labels[1], kLabelNavigable);
  EXPECT_EQ(labels[2], kLabelUnknown);
}

TEST(RasterizeCoarseLabels, SeedBoundingGridPutsTheLastColumnIntoTheLastCell) {
  // Navigable fine cells 0..8 along x: the seed's box spans centres 0.025 .. 0.425 = 0.4 m -> 2 cells, and
  // the cell at the max (index 2) is clipped into cell 1.
  Fine f(GridGeometry{0.0, 0.0, 0.05, 9, 1});
  for (int x = 0; x < 9; ++x) f.layers.nav_h(x, 0) = -0.9f;
  CellBounds b = NavigableBounds(f.layers.nav_h, f.layers.obstacle_min_h, true);
  const GridGeometry coarse = BoundingBoxGeometryOfCells(f.layers.geometry, b, 0.2);
  ASSERT_EQ(coarse.width, 2);
  ASSERT_EQ(coarse.height, 1);
  std::vector<uint8_t> labels(2);
  ASSERT_EQ(RasterizeCoarseLabels(f.layers, coarse, GridView<uint8_t>(labels.data(), 2, 1)), KernelStatus::kOk);
  EXPECT_EQ(labels[0], kLabelNavigable);
  EXPECT_EQ(labels[1], kLabelNavigable);
}

TEST(RasterizeCoarseLabels, RejectsALabelGridOfAnotherShape) {
  Fine f(GridGeometry{0.0, 0.0, 0.05, 8, 4});
  std::vector<uint8_t> labels(4);
  EXPECT_EQ(RasterizeCoarseLabels(f.layers, GridGeometry{0, 0, 0.2, 2, 1}, GridView<uint8_t>(labels.data(), 4, 1)),
            KernelStatus::kInvalidArgument);
}

TEST(CellsToPoints, CornerIsTheSeedConvention) {
  const GridGeometry g{1.0, -1.0, 0.2, 5, 5};
  std::vector<Cell> cells = {{2, 3}};
  std::vector<Point2d> pts(1);
  CellsToPoints(cells, g, CellPointMode::kCorner, pts);
  EXPECT_DOUBLE_EQ(pts[0].x, 1.4);
  EXPECT_DOUBLE_EQ(pts[0].y, -1.0 + 0.6000000000000001);
  CellsToPoints(cells, g, CellPointMode::kCenter, pts);
  EXPECT_DOUBLE_EQ(pts[0].x, 1.5);
}

TEST(RasterizePoints, MarksContainingCellsAndSkipsOutside) {
  const GridGeometry g{0.0, 0.0, 0.05, 4, 4};
  std::vector<Point2d> pts = {{0.025, 0.025}, {0.175, 0.125}, {0.3, 0.0}};
  std::vector<uint8_t> mask(16, 0);
  EXPECT_EQ(RasterizePoints(pts, g, 1e-6, 3, GridView<uint8_t>(mask.data(), 4, 4)), 2u);
  EXPECT_EQ(mask[0], 3);
  EXPECT_EQ(mask[2 * 4 + 3], 3);
}

}  // namespace
}  // namespace bn::kernels
