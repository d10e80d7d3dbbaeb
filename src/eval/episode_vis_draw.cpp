#include "src/eval/episode_vis_draw.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "src/scene/scene_mesh.h"
#include "src/sim/episode_spec.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"

namespace bn {

namespace {

namespace fs = std::filesystem;

// ---- Palette (RGB; the canvas is RGB and becomes BGR only when written) ----
struct Rgb {
  uint8_t r, g, b;
  cv::Scalar S() const { return cv::Scalar(r, g, b); }
};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kText{20, 20, 20};
constexpr Rgb kFloor{236, 232, 222};          // floor plan: floor
constexpr Rgb kWall{165, 160, 155};           // floor plan: walls and furniture
constexpr Rgb kExploredTint{120, 180, 235};   // blended over the floor plan where the map explored
constexpr Rgb kObstacle{60, 60, 60};          // map obstacle cells
constexpr Rgb kUnknown{215, 215, 215};        // plan images: not explored
constexpr Rgb kUnknownWall{192, 192, 192};    // plan images: not explored, a wall in the floor plan
constexpr Rgb kExploredPlain{244, 244, 244};  // plan images: explored, neither navigable nor obstacle
constexpr Rgb kFrontier{255, 0, 255};
constexpr Rgb kTrajectory{240, 120, 0};
constexpr Rgb kStart{0, 170, 0};
constexpr Rgb kStop{220, 0, 0};
constexpr Rgb kGoal{30, 80, 220};
constexpr Rgb kViewPoint{0, 190, 190};
constexpr Rgb kAgent{255, 140, 0};
constexpr Rgb kPath{255, 255, 255};

constexpr double kExploredAlpha = 0.45;
constexpr int kPanelGap = 8;
constexpr int kMinCanvasWidth = 640;
constexpr double kFontScale = 0.45;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

int Clamp(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

cv::Point Px(const VisFrame& f, double x_m, double y_m) {
  return {static_cast<int>(std::lround(f.PixelX(x_m))), static_cast<int>(std::lround(f.PixelY(y_m)))};
}

void FillCell(cv::Mat& img, const VisFrame& f, int32_t ix, int32_t iy, const Rgb& c) {
  const int x0 = f.left + ix * f.scale, y0 = f.top + iy * f.scale;
  for (int y = y0; y < y0 + f.scale; ++y) {
    uint8_t* row = img.ptr<uint8_t>(y);
    for (int x = x0; x < x0 + f.scale; ++x) {
      row[3 * x] = c.r;
      row[3 * x + 1] = c.g;
      row[3 * x + 2] = c.b;
    }
  }
}

Rgb Blend(const Rgb& a, const Rgb& b, double alpha) {
  auto mix = [alpha](uint8_t u, uint8_t v) { return static_cast<uint8_t>(std::lround((1 - alpha) * u + alpha * v)); };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

Rgb JetRgb(float v, float vmax) {
  uint8_t c[3];
  JetColor(v, vmax, c);
  return {c[0], c[1], c[2]};
}

void Text(cv::Mat& img, const std::string& s, int x, int baseline_y, const Rgb& c = kText) {
  cv::putText(img, s, {x, baseline_y}, kFont, kFontScale, c.S(), 1, cv::LINE_AA);
}

int TextWidth(const std::string& s) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, kFontScale, 1, &baseline).width;
}

// ---- Markers ----
enum class Swatch { kFill, kDot, kHollowCircle, kLine, kOutlinedLine, kRing, kCross, kSquare, kHollowSquare };
struct LegendItem {
  Swatch kind;
  Rgb color;
  std::string label;
};

void DrawCross(cv::Mat& img, cv::Point p, int r) {
  for (int pass = 0; pass < 2; ++pass) {
    const cv::Scalar c = pass == 0 ? kBlack.S() : kWhite.S();
    const int t = pass == 0 ? 4 : 2;
    cv::line(img, {p.x - r, p.y - r}, {p.x + r, p.y + r}, c, t, cv::LINE_AA);
    cv::line(img, {p.x - r, p.y + r}, {p.x + r, p.y - r}, c, t, cv::LINE_AA);
  }
}

void DrawSwatch(cv::Mat& img, const LegendItem& item, cv::Point at) {
  const cv::Point c{at.x + 7, at.y};
  switch (item.kind) {
    case Swatch::kFill:
      cv::rectangle(img, {at.x, at.y - 6}, {at.x + 13, at.y + 6}, item.color.S(), cv::FILLED);
      cv::rectangle(img, {at.x, at.y - 6}, {at.x + 13, at.y + 6}, kBlack.S(), 1);
      break;
    case Swatch::kDot: cv::circle(img, c, 4, item.color.S(), cv::FILLED, cv::LINE_AA); break;
    case Swatch::kLine: cv::line(img, {at.x, at.y}, {at.x + 14, at.y}, item.color.S(), 3, cv::LINE_AA); break;
    case Swatch::kHollowCircle: cv::circle(img, c, 5, item.color.S(), 2); break;
    case Swatch::kOutlinedLine:
      cv::line(img, {at.x, at.y}, {at.x + 14, at.y}, kBlack.S(), 4, cv::LINE_AA);
      cv::line(img, {at.x, at.y}, {at.x + 14, at.y}, item.color.S(), 2, cv::LINE_AA);
      break;
    case Swatch::kRing:
      cv::circle(img, c, 5, item.color.S(), cv::FILLED, cv::LINE_AA);
      cv::circle(img, c, 5, kBlack.S(), 1, cv::LINE_AA);
      break;
    case Swatch::kCross: DrawCross(img, c, 5); break;
    case Swatch::kSquare:
      cv::rectangle(img, {c.x - 5, c.y - 5}, {c.x + 5, c.y + 5}, item.color.S(), cv::FILLED);
      cv::rectangle(img, {c.x - 5, c.y - 5}, {c.x + 5, c.y + 5}, kBlack.S(), 1);
      break;
    case Swatch::kHollowSquare: cv::rectangle(img, {c.x - 5, c.y - 5}, {c.x + 5, c.y + 5}, item.color.S(), 2); break;
  }
}

// Legend entries flow left to right and wrap; returns the rows they need for `width` columns.
int LegendRows(const std::vector<LegendItem>& items, const std::vector<std::string>& notes, int width) {
  int lines = 1, x = 6;
  for (const LegendItem& item : items) {
    const int w = 20 + TextWidth(item.label) + 14;
    if (x + w > width && x > 6) {
      ++lines;
      x = 6;
    }
    x += w;
  }
  return (lines + static_cast<int>(notes.size()) + 1) * kVisLegendLineRows + 4;  // + the scale bar's line
}

void DrawLegend(cv::Mat& img, const std::vector<LegendItem>& items, const std::vector<std::string>& notes, int top) {
  int x = 6, y = top + kVisLegendLineRows / 2 + 2;
  for (const LegendItem& item : items) {
    const int w = 20 + TextWidth(item.label) + 14;
    if (x + w > img.cols && x > 6) {
      y += kVisLegendLineRows;
      x = 6;
    }
    DrawSwatch(img, item, {x, y});
    Text(img, item.label, x + 20, y + 5);
    x += w;
  }
  for (const std::string& note : notes) {
    y += kVisLegendLineRows;
    Text(img, note, 6, y + 5);
  }
}

// A 1 m scale bar on the legend's last line.
void DrawScaleBar(cv::Mat& img, const VisFrame& f) {
  const int len = static_cast<int>(std::lround(1.0 / f.grid.resolution_m * f.scale));
  const int y = img.rows - kVisLegendLineRows / 2 - 2;
  Text(img, "scale", 6, y + 5);
  const int x0 = 6 + TextWidth("scale") + 8, x1 = x0 + len;
  cv::line(img, {x0, y}, {x1, y}, kBlack.S(), 2);
  cv::line(img, {x0, y - 4}, {x0, y + 4}, kBlack.S(), 1);
  cv::line(img, {x1, y - 4}, {x1, y + 4}, kBlack.S(), 1);
  Text(img, "1 m", x1 + 6, y + 5);
}

const char* kOrientation = "top-down view: +X right, +Z down (yaw 0 = -Z = up)";

// ---- Layers shared by both images ----

// The FPE map is a point map at 0.05 m: navigable and scene points fill only some fine cells. For a readable
// picture, "known" (explored) area and the value maps are shown per display block of kVisBlockM.
int BlockCells(const kernels::GridGeometry& g) {
  return std::max(1, static_cast<int>(std::lround(kVisBlockM / g.resolution_m)));
}

bool MapMatches(const FpeEpisodeMap* map, const kernels::GridGeometry& g) {
  const size_t cells = g.cell_count();
  return map && map->fine.width == g.width && map->fine.height == g.height && map->explored.size() == cells &&
         map->obstacle_min_h.size() == cells && map->nav_h.size() == cells;
}

// Per fine cell: 1 when its display block holds any mapped point (navigable, obstacle or scene).
std::vector<uint8_t> KnownArea(const FpeEpisodeMap& map) {
  const kernels::GridGeometry& g = map.fine;
  const int b = BlockCells(g);
  const int bw = (g.width + b - 1) / b, bh = (g.height + b - 1) / b;
  std::vector<uint8_t> blocks(static_cast<size_t>(bw) * bh, 0);
  for (int32_t iy = 0; iy < g.height; ++iy) {
    for (int32_t ix = 0; ix < g.width; ++ix) {
      const size_t i = static_cast<size_t>(iy) * g.width + ix;
      if (map.explored[i] || !std::isnan(map.nav_h[i]) || std::isfinite(map.obstacle_min_h[i])) {
        blocks[static_cast<size_t>(iy / b) * bw + ix / b] = 1;
      }
    }
  }
  std::vector<uint8_t> known(g.cell_count(), 0);
  for (int32_t iy = 0; iy < g.height; ++iy) {
    for (int32_t ix = 0; ix < g.width; ++ix) {
      known[static_cast<size_t>(iy) * g.width + ix] = blocks[static_cast<size_t>(iy / b) * bw + ix / b];
    }
  }
  return known;
}

void DrawObstacles(cv::Mat& img, const VisFrame& f, const FpeEpisodeMap& map) {
  for (int32_t iy = 0; iy < f.grid.height; ++iy) {
    for (int32_t ix = 0; ix < f.grid.width; ++ix) {
      const size_t i = static_cast<size_t>(iy) * f.grid.width + ix;
      if (std::isfinite(map.obstacle_min_h[i])) FillCell(img, f, ix, iy, kObstacle);
    }
  }
}

void DrawFloorPlanAndMap(cv::Mat& img, const VisFrame& f, const std::vector<uint8_t>* floor_plan,
                         const FpeEpisodeMap* map) {
  const bool plan_ok = floor_plan && floor_plan->size() == f.grid.cell_count();
  const bool map_ok = MapMatches(map, f.grid);
  const std::vector<uint8_t> known = map_ok ? KnownArea(*map) : std::vector<uint8_t>();
  for (int32_t iy = 0; iy < f.grid.height; ++iy) {
    for (int32_t ix = 0; ix < f.grid.width; ++ix) {
      const size_t i = static_cast<size_t>(iy) * f.grid.width + ix;
      const uint8_t label = plan_ok ? (*floor_plan)[i] : kVisNothing;
      Rgb c = label == kVisFloor ? kFloor : (label == kVisWall ? kWall : kWhite);
      if (map_ok && known[i]) c = Blend(c, kExploredTint, kExploredAlpha);
      FillCell(img, f, ix, iy, c);
    }
  }
  if (map_ok) DrawObstacles(img, f, *map);
}

// Max of each display block's values (-inf where the block has no navigable cell with a value).
std::vector<float> BlockMax(const kernels::GridGeometry& g, kernels::Span<const int32_t> nav_cells,
                            kernels::Span<const float> values) {
  const int b = BlockCells(g);
  const int bw = (g.width + b - 1) / b, bh = (g.height + b - 1) / b;
  std::vector<float> out(static_cast<size_t>(bw) * bh, -INFINITY);
  const size_t cells = g.cell_count();
  for (size_t k = 0; k < nav_cells.size() && k < values.size(); ++k) {
    const int32_t cell = nav_cells[k];
    if (cell < 0 || static_cast<size_t>(cell) >= cells) continue;
    float v = values[k];
    if (!std::isfinite(v)) v = 0;
    float& m = out[static_cast<size_t>(cell / g.width / b) * bw + (cell % g.width) / b];
    m = std::max(m, v);
  }
  return out;
}

void DrawBlocks(cv::Mat& img, const VisFrame& f, const std::vector<float>& blocks, float vmax) {
  const int b = BlockCells(f.grid);
  const int bw = (f.grid.width + b - 1) / b;
  for (size_t k = 0; k < blocks.size(); ++k) {
    if (!std::isfinite(blocks[k])) continue;
    const Rgb c = JetRgb(blocks[k], vmax);
    const int32_t bx = static_cast<int32_t>(k % bw), by = static_cast<int32_t>(k / bw);
    for (int32_t iy = by * b; iy < std::min(f.grid.height, (by + 1) * b); ++iy) {
      for (int32_t ix = bx * b; ix < std::min(f.grid.width, (bx + 1) * b); ++ix) FillCell(img, f, ix, iy, c);
    }
  }
}

void DrawGoals(cv::Mat& img, const VisFrame& f, const VisGoals* goals, bool filled) {
  if (!goals) return;
  for (const Aabb& b : goals->footprints) {
    const cv::Point p0 = Px(f, b.min.x - f.origin_world.x, b.min.z - f.origin_world.z);
    const cv::Point p1 = Px(f, b.max.x - f.origin_world.x, b.max.z - f.origin_world.z);
    if (filled) {
      cv::rectangle(img, p0, p1, kGoal.S(), cv::FILLED);
      cv::rectangle(img, p0, p1, kBlack.S(), 1);
    } else {
      cv::rectangle(img, p0, p1, kGoal.S(), 2);
    }
  }
  if (!filled) return;
  const int r = std::max(2, f.scale);
  for (const Vec3f& v : goals->view_points) {
    const kernels::Point2d m = f.ToMap(v);
    cv::circle(img, Px(f, m.x, m.y), r, kViewPoint.S(), cv::FILLED, cv::LINE_AA);
  }
}

void DrawTrajectory(cv::Mat& img, const VisFrame& f, const std::vector<Vec3f>* trajectory, int thickness) {
  if (!trajectory || trajectory->size() < 2) return;
  std::vector<cv::Point> pts;
  pts.reserve(trajectory->size());
  for (const Vec3f& p : *trajectory) {
    const kernels::Point2d m = f.ToMap(p);
    pts.push_back(Px(f, m.x, m.y));
  }
  cv::polylines(img, pts, false, kTrajectory.S(), thickness, cv::LINE_AA);
}

// Filled dots, or rings (radius FrontierRadius, 2 px wide) that leave the values under them visible.
int FrontierRadius(const VisFrame& f) { return std::max(3, f.scale); }
void DrawFrontiers(cv::Mat& img, const VisFrame& f, const kernels::Point2d* points, size_t n, bool rings) {
  const int r = FrontierRadius(f);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point p = Px(f, points[i].x, points[i].y);
    if (rings) {
      cv::circle(img, p, r, kFrontier.S(), 2);
    } else {
      cv::circle(img, p, r + 1, kBlack.S(), cv::FILLED);
      cv::circle(img, p, r, kFrontier.S(), cv::FILLED);
    }
  }
}

cv::Mat Canvas(int width, int height) { return cv::Mat(height, width, CV_8UC3, kWhite.S()); }

VisImage ToImage(const cv::Mat& m) {
  VisImage out;
  out.width = m.cols;
  out.height = m.rows;
  out.rgb.assign(m.data, m.data + m.total() * 3);
  return out;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

const char* KindName(FpePlanKind k) {
  switch (k) {
    case FpePlanKind::kNormal: return "normal";
    case FpePlanKind::kApproach: return "approach";
    case FpePlanKind::kFailure: return "failure";
    case FpePlanKind::kNoNavigable: return "no navigable cells";
  }
  return "?";
}

// Marks the cells of triangle (a, b, c), in cell units, whose centres it covers, and the cells its edges cross
// (so faces seen edge-on, i.e. walls, still show).
template <class Mark>
void RasterTriangle(const double a[2], const double b[2], const double c[2], int w, int h, Mark mark) {
  const double min_x = std::min({a[0], b[0], c[0]}), max_x = std::max({a[0], b[0], c[0]});
  const double min_y = std::min({a[1], b[1], c[1]}), max_y = std::max({a[1], b[1], c[1]});
  if (max_x < 0 || max_y < 0 || min_x >= w || min_y >= h) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(min_x)));
  const int x1 = std::min(w - 1, static_cast<int>(std::floor(max_x)));
  const int y0 = std::max(0, static_cast<int>(std::floor(min_y)));
  const int y1 = std::min(h - 1, static_cast<int>(std::floor(max_y)));
  const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  if (std::fabs(area) > 1e-9) {
    for (int y = y0; y <= y1; ++y) {
      const double py = y + 0.5;
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5;
        const double e0 = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
        const double e1 = (c[0] - b[0]) * (py - b[1]) - (c[1] - b[1]) * (px - b[0]);
        const double e2 = (a[0] - c[0]) * (py - c[1]) - (a[1] - c[1]) * (px - c[0]);
        const bool inside = area > 0 ? (e0 >= 0 && e1 >= 0 && e2 >= 0) : (e0 <= 0 && e1 <= 0 && e2 <= 0);
        if (inside) mark(x, y);
      }
    }
  }
  const double* v[3] = {a, b, c};
  for (int e = 0; e < 3; ++e) {
    const double* p = v[e];
    const double* q = v[(e + 1) % 3];
    const double len = std::hypot(q[0] - p[0], q[1] - p[1]);
    const int n = static_cast<int>(std::ceil(len * 2)) + 1;  // half-cell steps
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const int x = static_cast<int>(std::floor(p[0] + t * (q[0] - p[0])));
      const int y = static_cast<int>(std::floor(p[1] + t * (q[1] - p[1])));
      if (x >= 0 && y >= 0 && x < w && y < h) mark(x, y);
    }
  }
}

}  // namespace

// ---- Frame, floor plan, goals ----

VisFrame MakeVisFrame(const FpeEpisodeMap* map, const SceneMesh* mesh, const Vec3f& start_base_world) {
  VisFrame f;
  f.floor_y = start_base_world.y;
  if (map && map->fine.width > 0 && map->fine.height > 0 && map->fine.resolution_m > 0) {
    f.grid = map->fine;
    f.origin_world = map->origin_world;
  } else {
    f.origin_world = start_base_world;
    Aabb b;
    if (mesh && !mesh->bounds.Empty()) {
      b = mesh->bounds;
    } else {
      b.Extend(start_base_world - Vec3f{5, 0, 5});
      b.Extend(start_base_world + Vec3f{5, 0, 5});
    }
    const double margin_m = 0.5;
    const double min_x = b.min.x - f.origin_world.x - margin_m, max_x = b.max.x - f.origin_world.x + margin_m;
    const double min_y = b.min.z - f.origin_world.z - margin_m, max_y = b.max.z - f.origin_world.z + margin_m;
    double res = 0.05;
    const double extent = std::max(max_x - min_x, max_y - min_y);
    if (extent / res > 1500) res = extent / 1500;  // a huge scene: keep the picture near 1500 cells a side
    f.grid.resolution_m = res;
    f.grid.origin_x_m = std::floor(min_x / res) * res;
    f.grid.origin_y_m = std::floor(min_y / res) * res;
    f.grid.width = std::max(1, static_cast<int32_t>(std::ceil((max_x - f.grid.origin_x_m) / res)));
    f.grid.height = std::max(1, static_cast<int32_t>(std::ceil((max_y - f.grid.origin_y_m) / res)));
  }
  const int long_side = std::max(1, std::max(f.grid.width, f.grid.height));
  f.scale = Clamp(700 / long_side, 1, 6);
  f.top = kVisTitleRows;
  f.left = 0;
  return f;
}

std::vector<uint8_t> RasterizeFloorPlan(const SceneMesh& mesh, const VisFrame& frame) {
  const kernels::GridGeometry& g = frame.grid;
  std::vector<uint8_t> labels(g.cell_count(), kVisNothing);
  if (g.width <= 0 || g.height <= 0) return labels;
  const double floor_y = frame.floor_y;
  const size_t triangles = mesh.NumTriangles();
  for (size_t t = 0; t < triangles; ++t) {
    const Vec3f& p0 = mesh.vertices[mesh.indices[3 * t]];
    const Vec3f& p1 = mesh.vertices[mesh.indices[3 * t + 1]];
    const Vec3f& p2 = mesh.vertices[mesh.indices[3 * t + 2]];
    const double lo = std::min({p0.y, p1.y, p2.y}) - floor_y, hi = std::max({p0.y, p1.y, p2.y}) - floor_y;
    const Vec3f n = (p1 - p0).Cross(p2 - p0);
    const float norm = n.Norm();
    const bool horizontal = norm > 0 && std::fabs(n.y) > 0.7f * norm;
    uint8_t label = kVisNothing;
    if (horizontal && lo >= -0.3 && hi <= 0.3) {
      label = kVisFloor;
    } else if (lo < 1.8 && hi > 0.15) {
      label = kVisWall;
    }
    if (label == kVisNothing) continue;
    double a[2], b[2], c[2];
    const Vec3f* v[3] = {&p0, &p1, &p2};
    double* out[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      out[k][0] = (v[k]->x - frame.origin_world.x - g.origin_x_m) / g.resolution_m;
      out[k][1] = (v[k]->z - frame.origin_world.z - g.origin_y_m) / g.resolution_m;
    }
    RasterTriangle(a, b, c, g.width, g.height, [&](int x, int y) {
      uint8_t& cell = labels[static_cast<size_t>(y) * g.width + x];
      if (label > cell) cell = label;  // walls and furniture over floor
    });
  }
  return labels;
}

VisGoals GoalsOf(const EpisodeSpec& spec, const SceneMesh* mesh) {
  VisGoals goals;
  goals.view_points = spec.view_points;
  if (mesh) {
    for (int32_t id : spec.goal_object_ids) {
      const SceneObject* o = mesh->FindObject(id);
      if (o && !o->bounds.Empty()) goals.footprints.push_back(o->bounds);
    }
  }
  return goals;
}

void JetColor(float v, float vmax, uint8_t rgb[3]) {
  float t = vmax > 0 ? v / vmax : 0.f;
  if (!(t >= 0)) t = 0;  // NaN too
  if (t > 1) t = 1;
  auto ch = [t](float centre) {
    const float x = 1.5f - std::fabs(4.f * t - centre);
    return static_cast<uint8_t>(std::lround(255.f * std::min(1.f, std::max(0.f, x))));
  };
  rgb[0] = ch(3.f);
  rgb[1] = ch(2.f);
  rgb[2] = ch(1.f);
}

// ---- episode.png ----

VisImage RenderEpisodeImage(const VisEpisodeDrawing& d) {
  const VisFrame& f = d.frame;
  const int width = std::max(kMinCanvasWidth, f.left + f.MapWidthPx());
  std::vector<LegendItem> legend = {
      {Swatch::kFill, kFloor, "floor"},
      {Swatch::kFill, kWall, "wall/furniture"},
  };
  if (d.map) {
    legend.push_back({Swatch::kFill, Blend(kFloor, kExploredTint, kExploredAlpha), "explored"});
    legend.push_back({Swatch::kFill, kObstacle, "obstacle (map)"});
    legend.push_back({Swatch::kDot, kFrontier, "frontier (last plan)"});
  }
  legend.push_back({Swatch::kLine, kTrajectory, "trajectory"});
  legend.push_back({Swatch::kRing, kStart, "start"});
  legend.push_back(d.outcome.stop_called ? LegendItem{Swatch::kSquare, kStop, "STOP"}
                                         : LegendItem{Swatch::kHollowSquare, kStop, "end (no STOP)"});
  legend.push_back({Swatch::kFill, kGoal, "goal object"});
  legend.push_back({Swatch::kDot, kViewPoint, "goal view point"});
  std::vector<std::string> notes = {std::string(kOrientation) + "; cell " + Fixed(f.grid.resolution_m, 2) + " m"};
  if (d.map) notes.push_back("explored: the " + Fixed(kVisBlockM, 1) + " m blocks holding map points");
  const int legend_top = f.top + f.MapHeightPx();
  cv::Mat img = Canvas(width, legend_top + LegendRows(legend, notes, width));

  DrawFloorPlanAndMap(img, f, d.floor_plan, d.map);
  // Markers stay inside the map (a goal outside a capped map window must not run into the title).
  cv::Mat view = img(cv::Rect(f.left, f.top, f.MapWidthPx(), f.MapHeightPx()));
  VisFrame local = f;
  local.left = 0;
  local.top = 0;
  DrawGoals(view, local, d.goals, /*filled=*/true);
  if (d.frontier_points) DrawFrontiers(view, local, d.frontier_points->data(), d.frontier_points->size(), false);
  DrawTrajectory(view, local, d.trajectory, std::max(2, f.scale / 2 + 1));
  if (d.trajectory && !d.trajectory->empty()) {
    const kernels::Point2d s = f.ToMap(d.trajectory->front());
    const kernels::Point2d e = f.ToMap(d.trajectory->back());
    const cv::Point ps = Px(local, s.x, s.y), pe = Px(local, e.x, e.y);
    const Rgb end_color = kStop;
    if (d.outcome.stop_called) {
      cv::rectangle(view, {pe.x - 6, pe.y - 6}, {pe.x + 6, pe.y + 6}, end_color.S(), cv::FILLED);
      cv::rectangle(view, {pe.x - 6, pe.y - 6}, {pe.x + 6, pe.y + 6}, kBlack.S(), 1);
    } else {
      cv::rectangle(view, {pe.x - 6, pe.y - 6}, {pe.x + 6, pe.y + 6}, end_color.S(), 2);
    }
    // The start on top: it is the marker a reader looks for first.
    cv::circle(view, ps, 7, kStart.S(), cv::FILLED, cv::LINE_AA);
    cv::circle(view, ps, 7, kBlack.S(), 1, cv::LINE_AA);
  }

  const VisOutcome& o = d.outcome;
  Text(img, "episode " + o.episode_id + "   goal: " + o.object_category + "   scene: " + o.scene_id, 6, 17);
  std::string line2;
  if (!o.finished) {
    line2 = "unfinished (the run stopped at step " + std::to_string(o.steps) + ")";
  } else {
    line2 = std::string(o.success > 0 ? "SUCCESS" : "FAILURE: " + o.failure_cause) + "   success " +
            Fixed(o.success, 0) + "   SPL " + Fixed(o.spl, 3) + "   steps " + std::to_string(o.steps) + "   plans " +
            std::to_string(o.plans) + (o.stop_called ? "   (called STOP)" : "   (no STOP)");
  }
  Text(img, line2, 6, 37, o.finished && o.success > 0 ? Rgb{0, 120, 0} : (o.finished ? Rgb{170, 0, 0} : kText));
  DrawLegend(img, legend, notes, legend_top);
  DrawScaleBar(img, f);
  return ToImage(img);
}

// ---- plan_NNN.png ----

int PlanPanelLeft(const VisFrame& frame) { return frame.left + frame.MapWidthPx() + kPanelGap; }

VisImage RenderPlanImage(const VisPlanDrawing& d, const PlanSnapshotView& plan) {
  VisFrame left = d.frame;
  left.left = 0;
  VisFrame right = left;
  right.left = PlanPanelLeft(left);
  const int width = std::max(kMinCanvasWidth, right.left + right.MapWidthPx());
  const std::vector<LegendItem> legend = {
      {Swatch::kFill, kUnknown, "unknown"},
      {Swatch::kFill, kExploredPlain, "explored"},
      {Swatch::kFill, kObstacle, "obstacle"},
      {Swatch::kHollowCircle, kFrontier, "frontier point"},
      {Swatch::kOutlinedLine, kPath, "A* path"},
      {Swatch::kRing, kBlack, "waypoint"},
      {Swatch::kCross, kWhite, "p*"},
      {Swatch::kRing, kAgent, "agent + heading"},
      {Swatch::kLine, kTrajectory, "trajectory"},
      {Swatch::kFill, kGoal, "goal (GT box / seen by map)"},
  };
  const std::vector<std::string> notes = {
      "values: jet, 0 blue ... 1 red (or the largest value if above 1)",
      "values and explored area per " + Fixed(kVisBlockM, 1) + " m block (max of its navigable cells)",
      std::string(kOrientation) + "; cell " + Fixed(left.grid.resolution_m, 2) + " m"};
  const int legend_top = left.top + left.MapHeightPx();
  cv::Mat img = Canvas(width, legend_top + LegendRows(legend, notes, width));

  const FpeEpisodeMap* map = plan.map;
  const kernels::GridGeometry& g = left.grid;
  const size_t cells = g.cell_count();
  const bool map_ok = MapMatches(map, g);
  const bool plan_labels = d.floor_plan && d.floor_plan->size() == cells;
  const size_t nav_n = plan.nav_cells.size();
  const bool have_values = !plan.values.empty() && plan.values.size() >= nav_n;
  const bool have_action = !plan.action.empty() && plan.action.size() >= nav_n;

  float max_v = 0.f, max_a = 0.f;
  for (size_t k = 0; k < nav_n; ++k) {
    if (have_values && std::isfinite(plan.values[k])) max_v = std::max(max_v, plan.values[k]);
    if (have_action && std::isfinite(plan.action[k])) max_a = std::max(max_a, plan.action[k]);
  }
  const float vmax_v = std::max(1.f, max_v), vmax_a = std::max(1.f, max_a);
  const std::vector<uint8_t> known = map_ok ? KnownArea(*map) : std::vector<uint8_t>();

  // Background of both panels: what the agent knows.
  for (const VisFrame* f : {&left, &right}) {
    for (int32_t iy = 0; iy < g.height; ++iy) {
      for (int32_t ix = 0; ix < g.width; ++ix) {
        const size_t i = static_cast<size_t>(iy) * g.width + ix;
        Rgb c = plan_labels && (*d.floor_plan)[i] == kVisWall ? kUnknownWall : kUnknown;
        if (map_ok && known[i]) c = kExploredPlain;
        FillCell(img, *f, ix, iy, c);
      }
    }
  }
  // The value maps per display block, then the map's obstacles and goal points over them.
  if (have_action) DrawBlocks(img, left, BlockMax(g, plan.nav_cells, plan.action), vmax_a);
  if (have_values) DrawBlocks(img, right, BlockMax(g, plan.nav_cells, plan.values), vmax_v);
  if (map_ok) {
    for (const VisFrame* f : {&left, &right}) {
      DrawObstacles(img, *f, *map);
      if (map->target.size() == cells) {
        for (size_t i = 0; i < cells; ++i) {
          if (!map->target[i]) continue;
          FillCell(img, *f, static_cast<int32_t>(i % g.width), static_cast<int32_t>(i / g.width), kGoal);
        }
      }
    }
  }
  // Overlays, the same on both panels.
  const FpePlanResult* result = plan.plan;
  for (const VisFrame* f : {&left, &right}) {
    // Overlays must not spill into the other panel: draw into a view clipped to this one.
    cv::Mat view = img(cv::Rect(f->left, f->top, f->MapWidthPx(), f->MapHeightPx()));
    VisFrame local = *f;
    local.left = 0;
    local.top = 0;
    DrawGoals(view, local, d.goals, /*filled=*/false);
    DrawTrajectory(view, local, d.trajectory, 1);
    DrawFrontiers(view, local, plan.frontier_points.data(), plan.frontier_points.size(), /*rings=*/true);
    if (result) {
      if (result->path.size() >= 2) {
        std::vector<cv::Point> pts;
        for (const kernels::Point2d& p : result->path) pts.push_back(Px(local, p.x, p.y));
        cv::polylines(view, pts, false, kBlack.S(), 4, cv::LINE_AA);
        cv::polylines(view, pts, false, kPath.S(), 2, cv::LINE_AA);
      }
      if (result->has_target) {
        const cv::Point w = Px(local, result->waypoint.x, result->waypoint.y);
        cv::circle(view, w, 5, kBlack.S(), cv::FILLED, cv::LINE_AA);
        cv::circle(view, w, 2, kWhite.S(), cv::FILLED, cv::LINE_AA);
        DrawCross(view, Px(local, result->target.x, result->target.y), 6);
      }
    }
    const cv::Point a = Px(local, plan.camera.x_m, plan.camera.y_m);
    const double ahead_m = 0.6;
    const cv::Point h = Px(local, plan.camera.x_m - std::sin(plan.camera.yaw_rad) * ahead_m,
                           plan.camera.y_m - std::cos(plan.camera.yaw_rad) * ahead_m);
    cv::line(view, a, h, kBlack.S(), 2, cv::LINE_AA);
    cv::circle(view, a, 5, kAgent.S(), cv::FILLED, cv::LINE_AA);
    cv::circle(view, a, 5, kBlack.S(), 1, cv::LINE_AA);
  }
  if (!have_action) {
    Text(img, "no action value map in this plan", left.left + 6, left.top + 18);
  }
  if (!have_values) {
    Text(img, "no value map in this plan", right.left + 6, right.top + 18);
  }

  std::string line1 = "plan " + std::to_string(d.plan_index) + "   step " + std::to_string(plan.step) + "   kind " +
                      (result ? KindName(result->kind) : "?");
  if (result && result->fell_back) line1 += " (max V = 0: fell back to explore)";
  if (result && result->has_target) {
    line1 += "   p* (" + Fixed(result->target.x, 2) + ", " + Fixed(result->target.y, 2) +
             ") V=" + Fixed(result->target_value, 3);
  }
  line1 += "   frontier pts " + std::to_string(plan.frontier_points.size()) + "   nav cells " + std::to_string(nav_n);
  Text(img, line1, 6, 17);
  const std::string line2 = d.episode_label + "   |  left: action value map A (max " + Fixed(max_a, 3) +
                            ")   right: fused value V (max " + Fixed(max_v, 3) + ")";
  Text(img, line2, 6, 37);
  DrawLegend(img, legend, notes, legend_top);
  DrawScaleBar(img, left);
  return ToImage(img);
}

// ---- Files ----

Status WritePng(const VisImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    return InvalidArgument("cannot write PNG " + path + ": empty or malformed image");
  }
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return IoError("cannot write PNG " + path + ": folder " + parent.string() + " does not exist");
  }
  try {
    const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (!cv::imwrite(path, bgr, {cv::IMWRITE_PNG_COMPRESSION, 3})) {
      return IoError("cannot write PNG " + path + " (is the disk full or the folder read-only?)");
    }
  } catch (const cv::Exception& e) {
    return IoError("cannot write PNG " + path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace bn
