#pragma once
// `batchnav eval --save-vis N`: top-down PNGs of the first N episodes (file order), the debugging view of the
// paper's Figures 2-4. Per episode, in <out>/vis/<scene id, '/' -> '_'>__<episode id>/:
//   plan_000.png, plan_001.png, ...  one per plan, drawn when the policy plans (PlanObserver): the action value
//                                    map A (left) and the fused value map V (right) over the agent's map, with
//                                    frontier points, p*, the A* path, the waypoint and the agent's pose
//   episode.png                      at the end: floor plan, explored area, obstacles, the last plan's
//                                    frontiers, the trajectory, goal objects and view points, start and stop
// Orientation: looking down from above, +X to the right and +Z down, so a yaw-0 heading (-Z) points up and
// the picture is not mirrored. Policies without a map (oracle, random) get episode.png without map layers.
//
// A slot without a recorder pays nothing: the evaluator keeps a list of the slots that record. Nothing here
// changes what a policy does, so episodes.jsonl is identical with and without --save-vis. A PNG that cannot
// be written is reported once (naming the file) and the run goes on; the recorder of that episode stops
// writing.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "kernels/grid.h"
#include "src/core/agent.h"
#include "src/core/status.h"
#include "src/core/vec.h"
#include "src/sim/plan_observer.h"
#include "src/sim/step.h"

namespace bn {

struct EpisodeSpec;
struct SceneResources;
struct SceneMesh;
struct FpeEpisodeMap;
struct EpisodeRow;
class BatchSimulator;
class Policy;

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
  const std::vector<Vec3f>* trajectory = nullptr;          // world base positions, start first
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
// "<scene id with every character outside [A-Za-z0-9._-] replaced by '_'>__<episode id, likewise>".
std::string VisFolderName(const std::string& scene_id, const std::string& episode_id);

// Counts vis files and failures of a run; reports the first failure (naming the file) and stays quiet after.
class VisSink {
 public:
  void Wrote() { files_.fetch_add(1, std::memory_order_relaxed); }
  void Fail(const std::string& message);
  int64_t files() const { return files_.load(); }
  int64_t failures() const { return failures_.load(); }

 private:
  std::atomic<int64_t> files_{0}, failures_{0};
};

// One slot's recorder; reused for every vis episode of the slot.
class EpisodeVisRecorder final : public PlanObserver {
 public:
  explicit EpisodeVisRecorder(VisSink* sink) : sink_(sink) {}

  // A new episode: (re)creates `dir` empty, rasterises the floor plan. `map` is the slot's episode map
  // after the policy's Reset (nullptr without one); `start` the snapped start pose.
  void Begin(const std::string& dir, const EpisodeSpec& spec, const SceneResources& scene, const AgentPose& start,
             const FpeEpisodeMap* map);
  // The agent's base position after a step.
  void RecordPosition(const Vec3f& position) { trajectory_.push_back(position); }
  // Draws and writes plan_NNN.png (on the worker thread that planned; touches this recorder only).
  void OnPlan(const PlanSnapshotView& plan) override;
  // Draws and writes episode.png. `map` as at the end of the episode (nullptr without one).
  void Finish(const VisOutcome& outcome, const FpeEpisodeMap* map);

  const std::string& dir() const { return dir_; }
  int64_t plans() const { return plans_; }
  const std::vector<Vec3f>& trajectory() const { return trajectory_; }

 private:
  void Write(const VisImage& image, const std::string& path);

  VisSink* sink_;
  bool failed_ = false;  // a write failed: this episode writes nothing more
  std::string dir_, episode_label_;
  VisFrame frame_;
  std::vector<uint8_t> floor_plan_;
  VisGoals goals_;
  std::vector<Vec3f> trajectory_;
  std::vector<kernels::Point2d> last_frontiers_;
  int64_t plans_ = 0;
};

// The evaluator's side of --save-vis: recorders for the first `first_n` episodes (indices in file order),
// attached to the slots that run them.
class EvalVis final : public EpisodeObserver {
 public:
  EvalVis(const std::string& out_dir, int64_t first_n, int num_slots);
  bool enabled() const { return first_n_ > 0; }
  // After the simulator and the policy reset `slot` for episode `episode_index` (file order), before the
  // episode's first frame is mapped and planned on (ResetStage).
  void OnEpisodeStart(int slot, size_t episode_index, const BatchSimulator& sim, Policy* policy) override;
  // After every step: the recording slots append their position when it took a step.
  void OnStep(const BatchSimulator& sim);
  // Before the simulator releases a finished slot.
  void OnFinish(int slot, const BatchSimulator& sim, Policy* policy, const EpisodeRow& row);
  // At the end of the run (recorders of unfinished episodes write episode.png with finished = false).
  void Close(const BatchSimulator& sim, Policy* policy);
  const VisSink& sink() const { return sink_; }

 private:
  void Detach(int slot, Policy* policy);

  std::string root_;
  int64_t first_n_;
  VisSink sink_;
  std::vector<std::unique_ptr<EpisodeVisRecorder>> recorders_;  // [slots], made on first use
  std::vector<uint8_t> attached_;                               // [slots]
  std::vector<int32_t> last_steps_;                             // [slots]
  std::vector<int> recording_;                                  // slots with an attached recorder
};

}  // namespace bn
