#include "kernels/frontier.h"

#include <cmath>

namespace bn::kernels {

KernelStatus RasterizeCoarseLabels(const FineLayers& fine, const GridGeometry& coarse, GridView<uint8_t> labels) {
  if (labels.width != coarse.width || labels.height != coarse.height || !(coarse.resolution_m > 0)) {
    return KernelStatus::kInvalidArgument;
  }
  if (ValidateFineLayers(fine) != KernelStatus::kOk) return KernelStatus::kInvalidArgument;
  FillGrid(labels, kLabelUnknown);
  const GridGeometry& g = fine.geometry;
  constexpr double kSlack = 1e-6;
  // Column -> coarse index per axis, computed once per row/column.
  for (int32_t fy = 0; fy < g.height; ++fy) {
    const int32_t cy = GridGeometry::Clamp(
        static_cast<int32_t>(std::floor((g.CenterY(fy) - coarse.origin_y_m) / coarse.resolution_m + kSlack)),
        coarse.height);
    const float* obst = fine.obstacle_min_h.row(fy);
    const float* nav = fine.nav_h.row(fy);
    const uint8_t* expl = fine.explored.row(fy);
    uint8_t* out = labels.row(cy);
    for (int32_t fx = 0; fx < g.width; ++fx) {
      const bool o = std::isfinite(obst[fx]);
      const bool n = !std::isnan(nav[fx]);
      const bool e = expl[fx] != 0;
      if (!o && !n && !e) continue;
      const int32_t cx = GridGeometry::Clamp(
          static_cast<int32_t>(std::floor((g.CenterX(fx) - coarse.origin_x_m) / coarse.resolution_m + kSlack)),
          coarse.width);
      uint8_t& l = out[cx];
      if (o)
        l = kLabelObstacle;
      else if (n) {
        if (l != kLabelObstacle) l = kLabelNavigable;
      } else if (l == kLabelUnknown)
        l = kLabelSeen;
    }
  }
  return KernelStatus::kOk;
}

namespace {

// Flood fill (4-connected) of the non-navigable cells reachable from a 1-cell frame around the grid.
// OpenCV treats pixels outside the image as 0, so the frame is the outer background.
void FloodOuterBackground(ConstGridView<uint8_t> labels, FrontierScratch* s) {
  const int32_t W = labels.width + 2, H = labels.height + 2;
  s->background.assign(static_cast<std::size_t>(W) * H, 0);
  s->stack.clear();
  auto is_nav = [&](int32_t px, int32_t py) {
    const int32_t x = px - 1, y = py - 1;
    return x >= 0 && y >= 0 && x < labels.width && y < labels.height && labels(x, y) == kLabelNavigable;
  };
  s->background[0] = 1;
  s->stack.push_back(0);
  while (!s->stack.empty()) {
    const int32_t i = s->stack.back();
    s->stack.pop_back();
    const int32_t px = i % W, py = i / W;
    const int32_t nx[4] = {px + 1, px - 1, px, px};
    const int32_t ny[4] = {py, py, py + 1, py - 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
      const int32_t j = ny[k] * W + nx[k];
      if (s->background[j] || is_nav(nx[k], ny[k])) continue;
      s->background[j] = 1;
      s->stack.push_back(j);
    }
  }
}

}  // namespace

KernelStatus ExtractFrontiers(ConstGridView<uint8_t> labels, FrontierRule rule, FrontierScratch* s,
                              Span<Cell> cells_out, std::size_t* count, GridView<uint8_t> mask) {
  *count = 0;
  const bool want_mask = !mask.empty();
  if (want_mask && !SameShape(mask, labels)) return KernelStatus::kInvalidArgument;
  if (want_mask) FillGrid(mask, 0);
  const int32_t w = labels.width, h = labels.height;
  auto nav = [&](int32_t x, int32_t y) { return labels(x, y) == kLabelNavigable; };

  if (rule == FrontierRule::kCodeOuterContour) {
    FloodOuterBackground(labels, s);
    // cv2.dilate(obstacles, 3x3): a cell is covered when any cell of its 3x3 block is an obstacle.
    s->obstacle_dilated.assign(static_cast<std::size_t>(w) * h, 0);
    for (int32_t y = 0; y < h; ++y) {
      for (int32_t x = 0; x < w; ++x) {
        if (labels(x, y) != kLabelObstacle) continue;
        for (int32_t dy = -1; dy <= 1; ++dy) {
          for (int32_t dx = -1; dx <= 1; ++dx) {
            const int32_t xx = x + dx, yy = y + dy;
            if (xx >= 0 && yy >= 0 && xx < w && yy < h) s->obstacle_dilated[static_cast<std::size_t>(yy) * w + xx] = 1;
          }
        }
      }
    }
  }
  const int32_t W = w + 2;
  std::size_t n = 0;
  // The seed's order: ascending ix, then iy.
  for (int32_t x = 0; x < w; ++x) {
    for (int32_t y = 0; y < h; ++y) {
      if (!nav(x, y)) continue;
      bool frontier = false;
      if (rule == FrontierRule::kCodeOuterContour) {
        // An outer-contour pixel of an external blob is a navigable cell 4-adjacent to the outer background
        // (border following visits exactly those; checked against OpenCV in the tests).
        const int32_t px = x + 1, py = y + 1;
        const bool touches = s->background[static_cast<std::size_t>(py) * W + px + 1] ||
                             s->background[static_cast<std::size_t>(py) * W + px - 1] ||
                             s->background[static_cast<std::size_t>(py + 1) * W + px] ||
                             s->background[static_cast<std::size_t>(py - 1) * W + px];
        frontier = touches && !s->obstacle_dilated[static_cast<std::size_t>(y) * w + x];
      } else {
        for (int32_t dy = -1; dy <= 1 && !frontier; ++dy) {
          for (int32_t dx = -1; dx <= 1 && !frontier; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const int32_t xx = x + dx, yy = y + dy;
            frontier = xx < 0 || yy < 0 || xx >= w || yy >= h || labels(xx, yy) == kLabelUnknown;
          }
        }
      }
      if (!frontier) continue;
      if (n >= cells_out.size()) {
        *count = 0;
        return KernelStatus::kBufferTooSmall;
      }
      cells_out[n++] = Cell{x, y};
      if (want_mask) mask(x, y) = 1;
    }
  }
  *count = n;
  return KernelStatus::kOk;
}

void CellsToPoints(Span<const Cell> cells, const GridGeometry& g, CellPointMode mode, Span<Point2d> out) {
  for (std::size_t i = 0; i < cells.size() && i < out.size(); ++i) {
    if (mode == CellPointMode::kCorner) {
      out[i] = Point2d{g.CornerX(cells[i].x), g.CornerY(cells[i].y)};
    } else {
      out[i] = Point2d{g.CenterX(cells[i].x), g.CenterY(cells[i].y)};
    }
  }
}

std::size_t RasterizePoints(Span<const Point2d> points, const GridGeometry& g, double slack_cells, uint8_t value,
                            GridView<uint8_t> mask) {
  std::size_t n = 0;
  for (const Point2d& p : points) {
    Cell c;
    if (!PointToCell(g, p.x, p.y, slack_cells, &c) || !mask.contains(c.x, c.y)) continue;
    mask(c.x, c.y) = value;
    ++n;
  }
  return n;
}

}  // namespace bn::kernels
