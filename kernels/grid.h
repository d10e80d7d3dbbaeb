#pragma once
// Grid views and grid geometry shared by every mapping/planning kernel.
//
// Frames. All kernels work in the seed code's *mapper frame* (seed-code-facts §2): for a Habitat world point
// (X, Y, Z) and the initial camera position (X0, Y0, Z0) at reset,
//   x = X - X0,  y = Z - Z0,  h = Y - Y0     (h is height; 0 = initial camera height, the floor is near -0.88).
// A 2-D grid covers the (x, y) plane. Cell (ix, iy) spans [origin + i*res, origin + (i+1)*res) on each axis;
// ix grows with x, iy grows with y. A GridView stores row iy contiguously: element (ix, iy) is
// data[iy * stride + ix]. (The seed code's numpy matrices are indexed [ix][iy], i.e. transposed; kernels
// that must reproduce numpy/cv2 orderings say so.)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace bn::kernels {

// A 2-D view over caller-owned memory. GridView<const T> (alias ConstGridView<T>) is the read-only form.
template <class T>
struct GridView {
  T* data = nullptr;
  int32_t width = 0;          // cells along x
  int32_t height = 0;         // cells along y
  std::ptrdiff_t stride = 0;  // elements between the starts of consecutive rows (>= width)

  constexpr GridView() = default;
  constexpr GridView(T* d, int32_t w, int32_t h, std::ptrdiff_t s) : data(d), width(w), height(h), stride(s) {}
  constexpr GridView(T* d, int32_t w, int32_t h) : data(d), width(w), height(h), stride(w) {}
  // GridView<T> -> GridView<const T>.
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T>>>
  constexpr GridView(const GridView<U>& o)  // NOLINT: implicit by design
      : data(o.data), width(o.width), height(o.height), stride(o.stride) {}

  T& operator()(int32_t x, int32_t y) const { return data[y * stride + x]; }
  T* row(int32_t y) const { return data + y * stride; }
  bool contains(int32_t x, int32_t y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  std::size_t cell_count() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

template <class T>
using ConstGridView = GridView<const T>;

template <class T, class V>
void FillGrid(GridView<T> g, V value) {
  for (int32_t y = 0; y < g.height; ++y) {
    T* r = g.row(y);
    for (int32_t x = 0; x < g.width; ++x) r[x] = static_cast<T>(value);
  }
}

// Same shape (not necessarily same stride).
template <class A, class B>
bool SameShape(const GridView<A>& a, const GridView<B>& b) {
  return a.width == b.width && a.height == b.height;
}

struct Cell {
  int32_t x = 0;
  int32_t y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

struct Point2d {
  double x = 0;
  double y = 0;
};

// A mapper-frame point (metres): x, y horizontal, h height (see the frame note above).
struct Point3f {
  float x = 0;
  float y = 0;
  float h = 0;
};

// Where a grid sits in the mapper frame.
struct GridGeometry {
  double origin_x_m = 0;    // x of the corner of cell (0, 0)
  double origin_y_m = 0;    // y of the corner of cell (0, 0)
  double resolution_m = 0;  // cell edge length
  int32_t width = 0;        // cells along x
  int32_t height = 0;       // cells along y

  // floor((v - origin) / res): the seed code's point -> cell rule (not clipped).
  int32_t CellX(double x_m) const { return static_cast<int32_t>(std::floor((x_m - origin_x_m) / resolution_m)); }
  int32_t CellY(double y_m) const { return static_cast<int32_t>(std::floor((y_m - origin_y_m) / resolution_m)); }
  // The same, clipped into [0, dim-1] like the code's np.clip.
  int32_t ClampedCellX(double x_m) const { return Clamp(CellX(x_m), width); }
  int32_t ClampedCellY(double y_m) const { return Clamp(CellY(y_m), height); }
  bool Contains(int32_t ix, int32_t iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  // Cell corner (index * res + origin): what the seed code uses for cell -> metric.
  double CornerX(int32_t ix) const { return origin_x_m + ix * resolution_m; }
  double CornerY(int32_t iy) const { return origin_y_m + iy * resolution_m; }
  // Cell centre.
  double CenterX(int32_t ix) const { return origin_x_m + (ix + 0.5) * resolution_m; }
  double CenterY(int32_t iy) const { return origin_y_m + (iy + 0.5) * resolution_m; }
  std::size_t cell_count() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }

  static int32_t Clamp(int32_t i, int32_t dim) { return i < 0 ? 0 : (i >= dim ? dim - 1 : i); }
};

// Inclusive index bounds of a set of cells; valid == false for an empty set.
struct CellBounds {
  bool valid = false;
  int32_t min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  void Extend(int32_t x, int32_t y) {
    if (!valid) {
      min_x = max_x = x;
      min_y = max_y = y;
      valid = true;
      return;
    }
    if (x < min_x) min_x = x;
    if (x > max_x) max_x = x;
    if (y < min_y) min_y = y;
    if (y > max_y) max_y = y;
  }
};

// The seed code's on-the-fly grid (INAV projection.py:50-62) over points whose bounding box is
// [min, max]: origin = min, dims = ceil((max - min) / res). Each dim is at least 1 (the code would build an
// empty array for a degenerate box). A relative slack of 1e-9 cells absorbs rounding when the extent is
// an exact multiple of res, so lattice-aligned inputs give the exact integer dims.
GridGeometry BoundingBoxGeometry(double min_x_m, double min_y_m, double max_x_m, double max_y_m, double resolution_m);

// The same box for a set of *fine* cells represented by their centres (our stand-in for the code's
// point clouds): min/max are the centres of the extreme cells of `bounds` in `fine`.
GridGeometry BoundingBoxGeometryOfCells(const GridGeometry& fine, const CellBounds& bounds, double resolution_m);

// Cell index of a point with the geometry's floor rule plus a slack of `slack_cells` (>= 0) so that points
// lying on a cell boundary up to rounding land in the upper cell. Returns false when outside the grid.
// Inline: the map kernels call it once per point.
inline bool PointToCell(const GridGeometry& g, double x_m, double y_m, double slack_cells, Cell* cell) {
  const double fx = (x_m - g.origin_x_m) / g.resolution_m + slack_cells;
  const double fy = (y_m - g.origin_y_m) / g.resolution_m + slack_cells;
  const double ix = std::floor(fx), iy = std::floor(fy);
  if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) return false;
  cell->x = static_cast<int32_t>(ix);
  cell->y = static_cast<int32_t>(iy);
  return true;
}

}  // namespace bn::kernels
