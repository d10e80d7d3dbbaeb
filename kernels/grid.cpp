#include "kernels/grid.h"

#include <algorithm>

namespace bn::kernels {

namespace {
int32_t CeilDims(double extent_m, double resolution_m) {
  const double cells = extent_m / resolution_m;
  const int32_t d = static_cast<int32_t>(std::ceil(cells - 1e-9 * std::max(1.0, cells)));
  return std::max<int32_t>(1, d);
}
}  // namespace

GridGeometry BoundingBoxGeometry(double min_x_m, double min_y_m, double max_x_m, double max_y_m, double resolution_m) {
  GridGeometry g;
  g.origin_x_m = min_x_m;
  g.origin_y_m = min_y_m;
  g.resolution_m = resolution_m;
  g.width = CeilDims(max_x_m - min_x_m, resolution_m);
  g.height = CeilDims(max_y_m - min_y_m, resolution_m);
  return g;
}

GridGeometry BoundingBoxGeometryOfCells(const GridGeometry& fine, const CellBounds& bounds, double resolution_m) {
  if (!bounds.valid)
    return BoundingBoxGeometry(fine.origin_x_m, fine.origin_y_m, fine.origin_x_m, fine.origin_y_m, resolution_m);
  return BoundingBoxGeometry(fine.CenterX(bounds.min_x), fine.CenterY(bounds.min_y), fine.CenterX(bounds.max_x),
                             fine.CenterY(bounds.max_y), resolution_m);
}

}  // namespace bn::kernels
