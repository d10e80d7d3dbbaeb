#pragma once
// The drawing half of `batchnav eval --save-vis` (episode_vis.h records, this draws): the top-down frame of an
// episode, the floor plan rasterised from the scene mesh, and the two pictures, plan_NNN.png (the action value
// map A and the fused value map V over the agent's map, with frontier points, p*, the A* path, the waypoint and
// the agent) and episode.png (floor plan, explored area, obstacles, trajectory, goals, start and stop), as RGB
// images written to PNG. Pure functions of their inputs; OpenCV stays in episode_vis_draw.cpp.
// Orientation: looking down from above, +X to the right and +Z down, so a yaw-0 heading (-Z) points up and
// the picture is not mirrored.
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/grid.h"
#include "src/core/agent.h"
#include "src/core/status.h"
#include "src/core/vec.h"
#include "src/sim/plan_observer.h"

namespace bn {

struct EpisodeSpec;
struct SceneMesh;
struct FpeEpisodeMap;

// An RGB8 image, row 0 at the top.
struct VisImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height][width][3]
  const uint8_t* At(int x, int y) const { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
};

// Where mapper-frame cells land in an image. Cell (ix, iy) of `grid` is the scale x scale block whose top-left
// pixel is (left + ix * scale, top + iy * scale): mapper x (= X - X0) grows to the right, mapper y (= Z - Z0)
// grows downwards.
struct VisFrame {
  kernels::GridGeometry grid;  // the episode map's fine grid, or one around the scene's bounds (no map)
  Vec3f origin_world;          // (X0, Y0, Z0) of the mapper frame
  float floor_y = 0;           // world height of the start's floor (splits floor from walls/furniture)
  int scale = 1;               // pixels per cell
  int top = 0;                 // rows above the map (title)
  int left = 0;                // columns left of the map (a panel's offset)

  kernels::Point2d ToMap(const Vec3f& world) const { return {world.x - origin_world.x, world.z - origin_world.z}; }
  // Pixel centre of a cell.
  int CellPixelX(int32_t ix) const { return left + ix * scale + scale / 2; }
  int CellPixelY(int32_t iy) const { return top + iy * scale + scale / 2; }
  // Continuous pixel coordinates of a mapper-frame point.
  double PixelX(double x_m) const { return left + (x_m - grid.origin_x_m) / grid.resolution_m * scale; }
  double PixelY(double y_m) const { return top + (y_m - grid.origin_y_m) / grid.resolution_m * scale; }
  int MapWidthPx() const { return grid.width * scale; }
  int MapHeightPx() const { return grid.height * scale; }
};

// The fine map holds points (0.05 m cells that some navigable or scene point fell in). The known (explored)
// area and the value maps are drawn per display block of this size (max of the block's navigable cells), so they
// read as areas; obstacles, goal points, frontiers and the path are drawn at their own positions.
constexpr double kVisBlockM = 0.2;

// Rows of the title above the map and of one legend line below it.
constexpr int kVisTitleRows = 44;
constexpr int kVisLegendLineRows = 22;

// The frame of an episode: the map's fine grid when there is a (non-empty) map, else the scene's xz bounds (+0.5 m) at
// 0.05 m (coarser for scenes over 75 m), in the mapper frame of `start_base` (+ camera height when there is
// no map: only x and z matter for the picture). The scale makes the long side about 700 px (1..6 px a cell).
VisFrame MakeVisFrame(const FpeEpisodeMap* map, const SceneMesh* mesh, const Vec3f& start_base_world);

// Floor-plan labels per cell of frame.grid: 0 nothing, 1 floor (upward faces within 0.3 m of floor_y),
// 2 wall or furniture (any face between 0.15 and 1.8 m above floor_y). Other storeys and the ceiling are left
// out. Thin vertical faces still mark the cells their edges cross.
constexpr uint8_t kVisNothing = 0, kVisFloor = 1, kVisWall = 2;
std::vector<uint8_t> RasterizeFloorPlan(const SceneMesh& mesh, const VisFrame& frame);

// The goal objects of an episode as drawn: footprints (world-frame bounds) and view points.
struct VisGoals {
  std::vector<Aabb> footprints;
  std::vector<Vec3f> view_points;
};
VisGoals GoalsOf(const EpisodeSpec& spec, const SceneMesh* mesh);

// How the episode ended (episode.png's title).
struct VisOutcome {
  std::string scene_id, episode_id, object_category;
  bool finished = false;  // false: the run stopped first (--time-limit)
  double success = 0, spl = 0;
  int64_t steps = 0, plans = 0;
  bool stop_called = false;
  std::string failure_cause;
};

// Everything episode.png shows. `map` may be nullptr (no map layers); `floor_plan` may be empty.
struct VisEpisodeDrawing {
  VisFrame frame;
  const std::vector<uint8_t>* floor_plan = nullptr;
  const FpeEpisodeMap* map = nullptr;
  const VisGoals* goals = nullptr;
  const std::vector<Vec3f>* trajectory = nullptr;                  // world base positions, start first
  const std::vector<kernels::Point2d>* frontier_points = nullptr;  // mapper frame (the last plan's)
  VisOutcome outcome;
};
VisImage RenderEpisodeImage(const VisEpisodeDrawing& drawing);

// Everything a plan image shows. The map is plan.map; `frame.grid` must be its fine grid.
struct VisPlanDrawing {
  VisFrame frame;
  const std::vector<uint8_t>* floor_plan = nullptr;
  const VisGoals* goals = nullptr;
  const std::vector<Vec3f>* trajectory = nullptr;  // world base positions so far
  int64_t plan_index = 0;
  std::string episode_label;  // "<episode id>: <category>"
};
// Two panels of frame.grid side by side (A left at frame.left = 0, V right at PlanPanelLeft), jet colours from
// 0 (blue) to max(1, largest value) (red).
VisImage RenderPlanImage(const VisPlanDrawing& drawing, const PlanSnapshotView& plan);
// Left column of the V panel in a plan image.
int PlanPanelLeft(const VisFrame& frame);

// The jet colour of v in [0, vmax] (RGB): 0 -> (0, 0, 128), vmax -> (128, 0, 0).
void JetColor(float v, float vmax, uint8_t rgb[3]);

// Writes a PNG; the error names the file.
Status WritePng(const VisImage& image, const std::string& path);

}  // namespace bn
