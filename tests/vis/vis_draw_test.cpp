// --save-vis drawing on hand-made maps, meshes and plans: image sizes, the colours at known cells (start
// marker, obstacle, explored, value cells of both panels), the floor-plan raster, the orientation, and the
// error handling (a PNG that cannot be written names the file; a recorder whose folder cannot be made keeps
// going without writing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "src/eval/episode_vis.h"
#include "src/scene/scene_mesh.h"
#include "src/sim/episode_spec.h"
#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;
namespace k = bn::kernels;

std::string TmpDir(const std::string& name) { return bn::testing::ScratchDir("vis", name); }

struct Color {
  int r, g, b;
};
Color At(const VisImage& img, int x, int y) {
  const uint8_t* p = img.At(x, y);
  return {p[0], p[1], p[2]};
}
#define EXPECT_COLOR(img, x, y, R, G, B)                          \
  do {                                                            \
    const Color c_ = At(img, x, y);                               \
    EXPECT_EQ(c_.r, R) << "pixel (" << (x) << ", " << (y) << ")"; \
    EXPECT_EQ(c_.g, G) << "pixel (" << (x) << ", " << (y) << ")"; \
    EXPECT_EQ(c_.b, B) << "pixel (" << (x) << ", " << (y) << ")"; \
  } while (0)

// A 4 x 3 m map: mapper x in [-2, 2), y in [-1.5, 1.5). The start camera is at world (1, 1.5, 2).
// Explored: the left half; obstacles: column ix = 10; navigable: explored and not obstacle.
FpeEpisodeMap HandMap() {
  FpeEpisodeMap m;
  m.fine = {-2.0, -1.5, 0.05, 80, 60};
  m.origin_world = {1.f, 1.5f, 2.f};
  const size_t n = m.fine.cell_count();
  m.obstacle_min_h.assign(n, std::numeric_limits<float>::infinity());
  m.nav_h.assign(n, std::numeric_limits<float>::quiet_NaN());
  m.nav_count.assign(n, 0);
  m.traj_h.assign(n, std::numeric_limits<float>::quiet_NaN());
  m.explored.assign(n, 0);
  m.target.assign(n, 0);
  for (int32_t iy = 0; iy < 60; ++iy) {
    for (int32_t ix = 0; ix < 40; ++ix) {
      const size_t i = static_cast<size_t>(iy) * 80 + ix;
      m.explored[i] = 1;
      if (ix == 10) {
        m.obstacle_min_h[i] = -0.5f;
      } else {
        m.nav_h[i] = -0.88f;
      }
    }
  }
  return m;
}

// The frame of HandMap: the map's own grid, 700 / 80 -> 6 px per cell (capped), title above.
TEST(VisFrame, UsesTheMapGridAndScalesToAbout700Pixels) {
  const FpeEpisodeMap m = HandMap();
  const VisFrame f = MakeVisFrame(&m, nullptr, {1.f, 0.62f, 2.f});
  EXPECT_EQ(f.grid.width, 80);
  EXPECT_EQ(f.grid.height, 60);
  EXPECT_EQ(f.scale, 6);
  EXPECT_EQ(f.top, kVisTitleRows);
  EXPECT_FLOAT_EQ(f.floor_y, 0.62f);
  // World (1, *, 2) is the mapper origin: cell (40, 30).
  const k::Point2d p = f.ToMap({1.f, 0.f, 2.f});
  EXPECT_EQ(f.grid.CellX(p.x), 40);
  EXPECT_EQ(f.grid.CellY(p.y), 30);
  // +Z goes down the image, +X to the right.
  EXPECT_GT(f.PixelY(f.ToMap({1.f, 0.f, 3.f}).y), f.PixelY(p.y));
  EXPECT_GT(f.PixelX(f.ToMap({2.f, 0.f, 2.f}).x), f.PixelX(p.x));
}

TEST(VisFrame, WithoutAMapCoversTheSceneBounds) {
  SceneMesh mesh;
  mesh.bounds.Extend({-3.f, 0.f, -1.f});
  mesh.bounds.Extend({7.f, 3.f, 4.f});
  const VisFrame f = MakeVisFrame(nullptr, &mesh, {0.f, 0.1f, 0.f});
  EXPECT_DOUBLE_EQ(f.grid.resolution_m, 0.05);
  EXPECT_LE(f.grid.origin_x_m, -3.5 + 1e-9);
  EXPECT_LE(f.grid.origin_y_m, -1.5 + 1e-9);
  EXPECT_GE(f.grid.origin_x_m + f.grid.width * 0.05, 7.5 - 1e-9);
  EXPECT_GE(f.grid.origin_y_m + f.grid.height * 0.05, 4.5 - 1e-9);
  EXPECT_LE(f.grid.width, 221);  // 11 m at 0.05 m (+1 for the lattice snap)
  EXPECT_EQ(f.scale, 700 / f.grid.width);
}

// A quad (two triangles) with corners (x0, z0)-(x1, z1) at height y, or a vertical one spanning y0..y1 at x.
void AddFloor(SceneMesh* m, float x0, float z0, float x1, float z1, float y) {
  const uint32_t b = static_cast<uint32_t>(m->vertices.size());
  m->vertices.insert(m->vertices.end(), {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}});
  m->indices.insert(m->indices.end(), {b, b + 2, b + 1, b, b + 3, b + 2});
}
void AddWall(SceneMesh* m, float x, float z0, float z1, float y0, float y1) {
  const uint32_t b = static_cast<uint32_t>(m->vertices.size());
  m->vertices.insert(m->vertices.end(), {{x, y0, z0}, {x, y0, z1}, {x, y1, z1}, {x, y1, z0}});
  m->indices.insert(m->indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
}

TEST(VisFloorPlan, FloorWallsAndNoCeiling) {
  SceneMesh mesh;
  AddFloor(&mesh, 0.f, 0.f, 2.f, 2.f, 0.f);        // floor
  AddWall(&mesh, 1.f, 0.f, 1.f, 0.f, 2.5f);        // a wall seen edge-on at x = 1, z in [0, 1]
  AddFloor(&mesh, 0.f, 0.f, 2.f, 2.f, 2.6f);       // ceiling: left out
  AddFloor(&mesh, 3.f, 0.f, 4.f, 1.f, -3.f);       // the storey below: left out
  AddFloor(&mesh, 0.2f, 1.5f, 0.6f, 1.9f, 0.75f);  // a table top: furniture
  for (const Vec3f& v : mesh.vertices) mesh.bounds.Extend(v);
  const VisFrame f = MakeVisFrame(nullptr, &mesh, {0.5f, 0.f, 0.5f});
  const std::vector<uint8_t> plan = RasterizeFloorPlan(mesh, f);
  ASSERT_EQ(plan.size(), f.grid.cell_count());
  auto label = [&](float wx, float wz) {
    const k::Point2d p = f.ToMap({wx, 0.f, wz});
    return plan[static_cast<size_t>(f.grid.CellY(p.y)) * f.grid.width + f.grid.CellX(p.x)];
  };
  EXPECT_EQ(label(0.5f, 0.5f), kVisFloor);
  EXPECT_EQ(label(1.7f, 1.2f), kVisFloor);
  EXPECT_EQ(label(1.0f, 0.5f), kVisWall);     // the edge-on wall still shows
  EXPECT_EQ(label(1.0f, 1.5f), kVisFloor);    // past the wall's end
  EXPECT_EQ(label(0.4f, 1.7f), kVisWall);     // the table
  EXPECT_EQ(label(3.5f, 0.5f), kVisNothing);  // other storey
}

VisOutcome Outcome(bool stop) {
  VisOutcome o;
  o.scene_id = "scenes/a.glb";
  o.episode_id = "7";
  o.object_category = "chair";
  o.finished = true;
  o.success = 1;
  o.spl = 0.5;
  o.steps = 42;
  o.plans = 3;
  o.stop_called = stop;
  o.failure_cause = "success";
  return o;
}

TEST(VisEpisodeImage, SizeStartMarkerAndLayers) {
  const FpeEpisodeMap m = HandMap();
  const Vec3f start{1.f, 0.62f, 2.f};  // cell (40, 30)
  const VisFrame f = MakeVisFrame(&m, nullptr, start);
  // The agent walked 1 m towards +X (world), i.e. to cell (60, 30), and stopped there.
  const std::vector<Vec3f> trajectory = {start, {1.5f, 0.62f, 2.f}, {2.f, 0.62f, 2.f}};
  VisGoals goals;
  goals.footprints.push_back({});
  goals.footprints.back().Extend({-0.5f, 0.f, 2.5f});  // mapper x in [-1.5, -1.2], y in [0.5, 0.8]
  goals.footprints.back().Extend({-0.2f, 1.f, 2.8f});
  const std::vector<k::Point2d> frontiers = {{-1.5, -1.0}};
  VisEpisodeDrawing d;
  d.frame = f;
  d.map = &m;
  d.goals = &goals;
  d.trajectory = &trajectory;
  d.frontier_points = &frontiers;
  d.outcome = Outcome(true);
  const VisImage img = RenderEpisodeImage(d);
  EXPECT_EQ(img.width, 640);  // 80 cells * 6 px = 480 < the 640-px minimum
  EXPECT_GT(img.height, kVisTitleRows + 60 * 6);
  EXPECT_EQ(img.rgb.size(), static_cast<size_t>(img.width) * img.height * 3);

  EXPECT_COLOR(img, f.CellPixelX(40), f.CellPixelY(30), 0, 170, 0);  // start: green
  EXPECT_COLOR(img, f.CellPixelX(60), f.CellPixelY(30), 220, 0, 0);  // STOP: red square
  EXPECT_COLOR(img, f.CellPixelX(10), f.CellPixelY(5), 60, 60, 60);  // map obstacle
  // Explored without a floor plan: white blended with the explored tint.
  EXPECT_COLOR(img, f.CellPixelX(20), f.CellPixelY(50), 194, 221, 246);
  EXPECT_COLOR(img, f.CellPixelX(70), f.CellPixelY(50), 255, 255, 255);  // unexplored, nothing in the floor plan
  const k::Point2d goal = {-1.35, 0.65};
  EXPECT_COLOR(img, static_cast<int>(f.PixelX(goal.x)), static_cast<int>(f.PixelY(goal.y)), 30, 80, 220);
  EXPECT_COLOR(img, static_cast<int>(f.PixelX(-1.5)), static_cast<int>(f.PixelY(-1.0)), 255, 0, 255);  // frontier
  // Trajectory (orange) half-way between start and stop, on the line's centre (mapper (0.5, 0)).
  EXPECT_COLOR(img, static_cast<int>(std::lround(f.PixelX(0.5))), static_cast<int>(std::lround(f.PixelY(0.0))), 240,
               120, 0);
}

TEST(VisEpisodeImage, WithoutAMapOnlyTheFloorPlanAndTheEndRingWithoutStop) {
  SceneMesh mesh;
  AddFloor(&mesh, -2.f, -2.f, 4.f, 4.f, 0.f);
  for (const Vec3f& v : mesh.vertices) mesh.bounds.Extend(v);
  const Vec3f start{0.f, 0.f, 0.f};
  const VisFrame f = MakeVisFrame(nullptr, &mesh, start);
  const std::vector<uint8_t> plan = RasterizeFloorPlan(mesh, f);
  const std::vector<Vec3f> trajectory = {start, {0.f, 0.f, 1.f}, {1.f, 0.f, 1.f}};
  VisEpisodeDrawing d;
  d.frame = f;
  d.floor_plan = &plan;
  d.trajectory = &trajectory;
  d.outcome = Outcome(false);
  const VisImage img = RenderEpisodeImage(d);
  const int32_t sx = f.grid.CellX(0.0), sy = f.grid.CellY(0.0);
  EXPECT_COLOR(img, f.CellPixelX(sx), f.CellPixelY(sy), 0, 170, 0);
  // The end without STOP is a red ring (half-size 6 px): inside it, off the trajectory that comes from the
  // left, the floor shows.
  const int ex = static_cast<int>(std::lround(f.PixelX(1.0))), ey = static_cast<int>(std::lround(f.PixelY(1.0)));
  EXPECT_COLOR(img, ex + 3, ey - 3, 236, 232, 222);
  EXPECT_COLOR(img, ex + 6, ey - 3, 220, 0, 0);
  // A floor cell far from everything.
  EXPECT_COLOR(img, f.CellPixelX(f.grid.CellX(3.0)), f.CellPixelY(f.grid.CellY(-1.5)), 236, 232, 222);
}

// A plan over HandMap: three navigable cells with values and actions, frontier points, a path and p*.
struct HandPlan {
  std::vector<int32_t> nav_cells;
  std::vector<float> values, action;
  std::vector<k::Point2d> frontiers;
  FpePlanResult result;
  PlanSnapshotView View(const FpeEpisodeMap& m, bool with_action) const {
    PlanSnapshotView v;
    v.step = 25;
    v.map = &m;
    v.nav_cells = nav_cells;
    v.values = values;
    if (with_action) v.action = action;
    v.frontier_points = frontiers;
    v.plan = &result;
    v.camera = {-0.975, 1.025, 0.0, 0.0};  // centre of cell (20, 50), heading -y (up)
    return v;
  }
};

HandPlan MakeHandPlan() {
  HandPlan p;
  // Cells (5, 5) V=0 A=1, (30, 5) V=1 A=0, (5, 40) V=0.5 A=0.5.
  p.nav_cells = {5 * 80 + 5, 5 * 80 + 30, 40 * 80 + 5};
  p.values = {0.f, 1.f, 0.5f};
  p.action = {1.f, 0.f, 0.5f};
  p.frontiers = {{-0.6, 0.0}};  // cell (28, 30)
  p.result.kind = FpePlanKind::kNormal;
  p.result.has_target = true;
  p.result.target = {-0.475, -1.225};  // centre of cell (30, 5)
  p.result.target_value = 1.f;
  p.result.path = {{-0.975, 1.025}, {-0.975, 0.025}, {-0.5, -1.2}};
  p.result.waypoint = {-0.975, 0.025};  // centre of cell (20, 30)
  return p;
}

TEST(VisPlanImage, TwoPanelsWithJetValuesAndOverlays) {
  const FpeEpisodeMap m = HandMap();
  const HandPlan hp = MakeHandPlan();
  VisPlanDrawing d;
  d.frame = MakeVisFrame(&m, nullptr, {1.f, 0.62f, 2.f});
  d.plan_index = 2;
  d.episode_label = "7: chair";
  const VisImage img = RenderPlanImage(d, hp.View(m, true));
  const VisFrame& f = d.frame;
  const int right = PlanPanelLeft(f);
  EXPECT_EQ(right, 80 * 6 + 8);
  EXPECT_EQ(img.width, right + 80 * 6);
  EXPECT_GT(img.height, kVisTitleRows + 60 * 6);

  // Left panel: A. (5, 5) has A = 1 -> dark red; (30, 5) has A = 0 -> dark blue.
  EXPECT_COLOR(img, f.CellPixelX(5), f.CellPixelY(5), 128, 0, 0);
  EXPECT_COLOR(img, f.CellPixelX(5), f.CellPixelY(40), 128, 255, 128);  // 0.5: jet's middle
  // Right panel: V. (5, 5) has V = 0 -> dark blue.
  EXPECT_COLOR(img, right + f.CellPixelX(5), f.CellPixelY(5), 0, 0, 128);
  EXPECT_COLOR(img, right + f.CellPixelX(5), f.CellPixelY(40), 128, 255, 128);
  // Values fill their 0.2 m display block (4 x 4 fine cells): (4, 7) shares (5, 5)'s block, (8, 5) does not.
  EXPECT_COLOR(img, right + f.CellPixelX(4), f.CellPixelY(7), 0, 0, 128);
  EXPECT_COLOR(img, f.CellPixelX(4), f.CellPixelY(7), 128, 0, 0);
  EXPECT_COLOR(img, right + f.CellPixelX(8), f.CellPixelY(5), 244, 244, 244);
  // p* sits on cell (30, 5): the white cross centre, in both panels.
  EXPECT_COLOR(img, right + f.CellPixelX(30), f.CellPixelY(5), 255, 255, 255);
  EXPECT_COLOR(img, f.CellPixelX(30), f.CellPixelY(5), 255, 255, 255);
  // The agent (orange) at cell (20, 50); the waypoint centre (white dot in black) at cell (20, 30).
  EXPECT_COLOR(img, right + f.CellPixelX(20), f.CellPixelY(50), 255, 140, 0);
  EXPECT_COLOR(img, f.CellPixelX(20), f.CellPixelY(30), 255, 255, 255);
  // Frontier point: a magenta ring of radius 6 px (= scale), so the values under it stay visible.
  EXPECT_COLOR(img, right + static_cast<int>(f.PixelX(-0.6)) + 6, static_cast<int>(f.PixelY(0.0)), 255, 0, 255);
  EXPECT_COLOR(img, right + static_cast<int>(f.PixelX(-0.6)), static_cast<int>(f.PixelY(0.0)), 244, 244, 244);
  // Background: obstacle column, explored non-navigable cells are none here, unknown right half.
  EXPECT_COLOR(img, right + f.CellPixelX(10), f.CellPixelY(57), 60, 60, 60);
  EXPECT_COLOR(img, right + f.CellPixelX(70), f.CellPixelY(57), 215, 215, 215);
  // Navigable cells without a value (not in nav_cells) keep the explored colour.
  EXPECT_COLOR(img, right + f.CellPixelX(35), f.CellPixelY(57), 244, 244, 244);
}

TEST(VisPlanImage, ValuesAboveOneStretchTheScale) {
  const FpeEpisodeMap m = HandMap();
  HandPlan hp = MakeHandPlan();
  hp.values = {0.f, 2.f, 1.f};  // paper fusion: V = A + H can exceed 1
  VisPlanDrawing d;
  d.frame = MakeVisFrame(&m, nullptr, {1.f, 0.62f, 2.f});
  const VisImage img = RenderPlanImage(d, hp.View(m, true));
  const int right = PlanPanelLeft(d.frame);
  EXPECT_COLOR(img, right + d.frame.CellPixelX(5), d.frame.CellPixelY(40), 128, 255, 128);  // 1 of 2: middle
}

TEST(VisPlanImage, AnApproachPlanWithoutActionMapLeavesTheLeftPanelUncoloured) {
  const FpeEpisodeMap m = HandMap();
  HandPlan hp = MakeHandPlan();
  hp.result.kind = FpePlanKind::kApproach;
  VisPlanDrawing d;
  d.frame = MakeVisFrame(&m, nullptr, {1.f, 0.62f, 2.f});
  const VisImage img = RenderPlanImage(d, hp.View(m, /*with_action=*/false));
  const VisFrame& f = d.frame;
  EXPECT_COLOR(img, f.CellPixelX(5), f.CellPixelY(40), 244, 244, 244);                     // explored, no A
  EXPECT_COLOR(img, PlanPanelLeft(f) + f.CellPixelX(5), f.CellPixelY(40), 128, 255, 128);  // V still drawn
}

TEST(VisJet, Endpoints) {
  uint8_t c[3];
  JetColor(0.f, 1.f, c);
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], 0);
  EXPECT_EQ(c[2], 128);
  JetColor(1.f, 1.f, c);
  EXPECT_EQ(c[0], 128);
  EXPECT_EQ(c[1], 0);
  EXPECT_EQ(c[2], 0);
  JetColor(std::numeric_limits<float>::quiet_NaN(), 1.f, c);  // NaN draws as 0
  EXPECT_EQ(c[2], 128);
  JetColor(5.f, 1.f, c);  // clipped
  EXPECT_EQ(c[0], 128);
}

TEST(VisPng, WrittenFileReadsBackWithTheSameSizeAndColours) {
  const FpeEpisodeMap m = HandMap();
  VisEpisodeDrawing d;
  d.frame = MakeVisFrame(&m, nullptr, {1.f, 0.62f, 2.f});
  d.map = &m;
  const std::vector<Vec3f> trajectory = {{1.f, 0.62f, 2.f}};
  d.trajectory = &trajectory;
  d.outcome = Outcome(true);
  const VisImage img = RenderEpisodeImage(d);
  const std::string path = TmpDir("png") + "/episode.png";
  ASSERT_TRUE(WritePng(img, path).ok());
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, img.width);
  EXPECT_EQ(back.rows, img.height);
  const cv::Vec3b start = back.at<cv::Vec3b>(d.frame.CellPixelY(30), d.frame.CellPixelX(40));  // BGR
  EXPECT_EQ(start[0], 0);
  EXPECT_EQ(start[1], 170);
  EXPECT_EQ(start[2], 0);
  const cv::Vec3b obstacle = back.at<cv::Vec3b>(d.frame.CellPixelY(5), d.frame.CellPixelX(10));
  EXPECT_EQ(obstacle[0], 60);
}

TEST(VisPng, AMissingFolderIsAnErrorNamingTheFile) {
  VisImage img;
  img.width = img.height = 4;
  img.rgb.assign(48, 0);
  const std::string path = TmpDir("missing") + "/no/such/dir/x.png";
  const Status s = WritePng(img, path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
}

TEST(VisPng, AMalformedImageIsAnError) {
  VisImage img;
  img.width = 4;
  img.height = 4;
  img.rgb.assign(10, 0);
  const std::string path = TmpDir("malformed") + "/x.png";
  const Status s = WritePng(img, path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), std::string::npos);
  EXPECT_FALSE(fs::exists(path));
}

TEST(VisFolder, NamesAreFileSafe) {
  EXPECT_EQ(VisFolderName("hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb", "12"),
            "hm3d_val_00800-TEEsavR23oF_TEEsavR23oF.basis.glb__12");
  EXPECT_EQ(VisFolderName("a b", "x/y:z"), "a_b__x_y_z");
}

EpisodeSpec Spec() {
  EpisodeSpec spec;
  spec.scene_id = "s";
  spec.episode_id = "3";
  spec.object_category = "bed";
  spec.view_points = {{0.f, 0.f, 1.f}};
  return spec;
}

TEST(VisRecorder, WritesOnePngPerPlanAndEpisodePng) {
  const FpeEpisodeMap m = HandMap();
  const HandPlan hp = MakeHandPlan();
  VisSink sink;
  EpisodeVisRecorder rec(&sink);
  const std::string dir = TmpDir("recorder") + "/s__3";
  fs::create_directories(dir);
  std::ofstream(dir + "/plan_009.png") << "stale";  // from an earlier run: Begin clears the folder
  SceneResources scene;
  const EpisodeSpec spec = Spec();
  rec.Begin(dir, spec, scene, {{1.f, 0.62f, 2.f}, 0.f}, &m);
  rec.RecordPosition({1.2f, 0.62f, 2.f});
  rec.OnPlan(hp.View(m, true));
  rec.RecordPosition({1.4f, 0.62f, 2.f});
  rec.OnPlan(hp.View(m, false));
  rec.Finish(Outcome(true), &m);
  EXPECT_EQ(rec.plans(), 2);
  EXPECT_EQ(rec.trajectory().size(), 3u);
  EXPECT_TRUE(fs::exists(dir + "/plan_000.png"));
  EXPECT_TRUE(fs::exists(dir + "/plan_001.png"));
  EXPECT_TRUE(fs::exists(dir + "/episode.png"));
  EXPECT_FALSE(fs::exists(dir + "/plan_009.png"));
  EXPECT_FALSE(fs::exists(dir + "/plan_002.png"));
  EXPECT_EQ(sink.files(), 3);
  EXPECT_EQ(sink.failures(), 0);
}

TEST(VisRecorder, AFolderThatCannotBeMadeIsCountedOnceAndTheRecorderKeepsGoing) {
  const FpeEpisodeMap m = HandMap();
  const HandPlan hp = MakeHandPlan();
  const std::string base = TmpDir("blocked");
  std::ofstream(base + "/file") << "not a folder";
  VisSink sink;
  EpisodeVisRecorder rec(&sink);
  SceneResources scene;
  const EpisodeSpec spec = Spec();
  rec.Begin(base + "/file/ep", spec, scene, {{1.f, 0.62f, 2.f}, 0.f}, &m);
  rec.OnPlan(hp.View(m, true));
  rec.Finish(Outcome(true), &m);
  EXPECT_EQ(rec.plans(), 1);      // still counted
  EXPECT_EQ(sink.failures(), 1);  // the folder; nothing else was attempted
  EXPECT_EQ(sink.files(), 0);
}

}  // namespace
}  // namespace bn
