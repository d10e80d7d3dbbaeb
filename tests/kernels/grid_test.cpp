#include "kernels/grid.h"

#include <gtest/gtest.h>

#include <vector>

namespace bn::kernels {
namespace {

TEST(GridGeometry, FloorRuleCornersAndCentres) {
  GridGeometry g{-1.0, 2.0, 0.2, 10, 5};
  EXPECT_EQ(g.CellX(-1.0), 0);
  EXPECT_EQ(g.CellX(-1.01), -1);
  EXPECT_EQ(g.CellX(-0.79), 1);
  EXPECT_EQ(g.CellY(2.99), 4);
  EXPECT_EQ(g.ClampedCellX(100.0), 9);
  EXPECT_EQ(g.ClampedCellY(-100.0), 0);
  EXPECT_DOUBLE_EQ(g.CornerX(3), -1.0 + 3 * 0.2);
  EXPECT_DOUBLE_EQ(g.CenterY(1), 2.0 + 1.5 * 0.2);
  EXPECT_TRUE(g.Contains(9, 4));
  EXPECT_FALSE(g.Contains(10, 0));
}

TEST(GridGeometry, BoundingBoxUsesCeilOfExtentLikeTheSeed) {
  // 1.0 m extent at 0.2 m: ceil(5) = 5 cells; the point at max maps to index 5 and is clipped to 4.
  GridGeometry g = BoundingBoxGeometry(0.3, -0.1, 1.3, 0.5, 0.2);
  EXPECT_EQ(g.width, 5);
  EXPECT_EQ(g.height, 3);
  EXPECT_EQ(g.ClampedCellX(1.3), 4);
  // 1.01 m extent: 6 cells.
  EXPECT_EQ(BoundingBoxGeometry(0.0, 0.0, 1.01, 0.0, 0.2).width, 6);
}

TEST(GridGeometry, DegenerateBoxHasOneCell) {
  GridGeometry g = BoundingBoxGeometry(1.0, 1.0, 1.0, 1.0, 0.2);
  EXPECT_EQ(g.width, 1);
  EXPECT_EQ(g.height, 1);
}

TEST(GridGeometry, BoundingBoxOfFineCellsStartsAtTheFirstCellCentre) {
  GridGeometry fine{-2.0, -2.0, 0.05, 80, 80};
  CellBounds b;
  b.Extend(10, 20);
  b.Extend(30, 21);
  GridGeometry c = BoundingBoxGeometryOfCells(fine, b, 0.2);
  EXPECT_DOUBLE_EQ(c.origin_x_m, fine.CenterX(10));
  EXPECT_DOUBLE_EQ(c.origin_y_m, fine.CenterY(20));
  EXPECT_EQ(c.width, 5);   // 20 fine cells = 1.0 m = 5 coarse cells
  EXPECT_EQ(c.height, 1);  // 1 fine cell = 0.05 m -> ceil(0.25) = 1
}

TEST(GridView, IndexesRowsByStride) {
  std::vector<int> buf(4 * 3, 0);
  GridView<int> v(buf.data(), 3, 3, 4);  // padded rows
  v(2, 1) = 7;
  EXPECT_EQ(buf[1 * 4 + 2], 7);
  ConstGridView<int> cv = v;
  EXPECT_EQ(cv(2, 1), 7);
  FillGrid(v, 3);
  EXPECT_EQ(buf[3], 0);  // padding untouched
  EXPECT_EQ(buf[4 * 2 + 2], 3);
}

TEST(PointToCell, RejectsOutsideAndAppliesSlack) {
  GridGeometry g{0.0, 0.0, 0.05, 4, 4};
  Cell c;
  EXPECT_TRUE(PointToCell(g, 0.149999999999, 0.0, 1e-6, &c));
  EXPECT_EQ(c.x, 3);
  EXPECT_FALSE(PointToCell(g, 0.2, 0.0, 0.0, &c));
  EXPECT_FALSE(PointToCell(g, -0.001, 0.0, 0.0, &c));
}

}  // namespace
}  // namespace bn::kernels
