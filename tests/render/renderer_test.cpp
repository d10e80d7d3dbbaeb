// BatchRenderer and RenderScene: analytic depth and semantics, packet == single-ray, thread-count
// independence, odd resolutions, RGB shading and textures, and the single-ray queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "src/core/parallel.h"
#include "src/render/renderer.h"
#include "src/render/test_scenes.h"
#include "tests/common/error_cases.h"

namespace bn {
namespace {

std::shared_ptr<const RenderScene> BuildOrDie(SceneMesh mesh) {
  auto scene = RenderScene::Build(std::make_shared<const SceneMesh>(std::move(mesh)));
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  return scene.ok() ? *scene : nullptr;
}

std::unique_ptr<BatchRenderer> CreateOrDie(const CameraSpec& camera, int slots, bool rgb, int packet_width = 0) {
  auto renderer = BatchRenderer::Create(camera, slots, rgb, packet_width);
  EXPECT_TRUE(renderer.ok()) << renderer.status().ToString();
  return renderer.ok() ? std::move(*renderer) : nullptr;
}

// A camera of width x height pixels, the other settings CameraSpec's defaults unless given.
CameraSpec Camera(int width, int height, float hfov_deg = CameraSpec().hfov_deg) {
  CameraSpec camera;
  camera.width = width;
  camera.height = height;
  camera.hfov_deg = hfov_deg;
  return camera;
}

AgentPose Pose(float x, float y, float z, float yaw) {
  AgentPose p;
  p.position = {x, y, z};
  p.yaw_rad = yaw;
  return p;
}

void RenderAll(BatchRenderer* renderer, const RenderScene* scene, const std::vector<AgentPose>& poses,
               SensorMode mode) {
  std::vector<const RenderScene*> scenes(poses.size(), scene);
  const Status status = renderer->Render(scenes.data(), poses.data(), nullptr, static_cast<int>(poses.size()), mode);
  ASSERT_TRUE(status.ok()) << status.ToString();
}

// Closed-form z-depth and plane of the first hit in an axis-aligned room, for the ray the renderer builds.
struct Expected {
  double depth;
  int plane;      // 0 floor, 1 ceiling, 2 x-min, 3 x-max, 4 z-min, 5 z-max (object id = plane + 1)
  double margin;  // relative gap to the second-nearest plane (small near room edges)
};

Expected RoomHit(const Aabb& room, const Vec3f& o, double dx, double dy, double yaw) {
  const double c = std::cos(static_cast<float>(yaw)), s = std::sin(static_cast<float>(yaw));
  const double d[3] = {c * dx - s, dy, -s * dx - c};
  const double org[3] = {o.x, o.y, o.z};
  const double lo[3] = {room.min.x, room.min.y, room.min.z};
  const double hi[3] = {room.max.x, room.max.y, room.max.z};
  const int plane_of[3][2] = {{2, 3}, {0, 1}, {4, 5}};  // axis -> (min plane, max plane)
  double best = INFINITY, second = INFINITY;
  int plane = -1;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0) continue;
    const bool up = d[axis] > 0;
    const double t = ((up ? hi[axis] : lo[axis]) - org[axis]) / d[axis];
    if (t < best) {
      second = best;
      best = t;
      plane = plane_of[axis][up ? 1 : 0];
    } else if (t < second) {
      second = t;
    }
  }
  return {best, plane, (second - best) / best};
}

void ExpectAnalyticRoom(const CameraSpec& camera, int packet_width, SensorMode mode) {
  const Aabb room{{-2.f, 0.f, -6.5f}, {2.5f, 2.5f, 1.5f}};
  auto scene = BuildOrDie(MakeBoxRoom(room, 0.1f));
  const std::vector<AgentPose> poses = {Pose(0, 0, 0, 0), Pose(1.2f, 0, -1, 0.5f), Pose(-1.5f, 0, 1, 1.5707963f),
                                        Pose(0.3f, 0, -5.5f, 2.f), Pose(2.f, 0, 0.5f, -2.7f)};
  auto renderer = CreateOrDie(camera, static_cast<int>(poses.size()), false, packet_width);
  RenderAll(renderer.get(), scene.get(), poses, mode);
  const CameraIntrinsics k = renderer->intrinsics();
  int clipped_far = 0, checked_semantics = 0;
  for (size_t slot = 0; slot < poses.size(); ++slot) {
    const Vec3f o = CameraPositionOf(camera, poses[slot]);
    const float* depth = renderer->depth(static_cast<int>(slot));
    const int32_t* semantic = renderer->semantic(static_cast<int>(slot));
    for (int r = 0; r < camera.height; ++r) {
      for (int c = 0; c < camera.width; ++c) {
        const float dx = (static_cast<float>(c) - k.cx) / k.f_px;
        const float dy = (k.cy - static_cast<float>(r)) / k.f_px;
        const Expected e = RoomHit(room, o, dx, dy, poses[slot].yaw_rad);
        const double want = std::min(std::max(e.depth, 0.5), 5.0);
        clipped_far += e.depth > 5.0;
        const size_t p = static_cast<size_t>(r) * camera.width + c;
        ASSERT_NEAR(depth[p], want, 1e-4) << "slot " << slot << " pixel (" << r << ", " << c << ")";
        if (e.margin > 1e-3) {
          ASSERT_EQ(semantic[p], e.plane + 1) << "slot " << slot << " pixel (" << r << ", " << c << ")";
          ++checked_semantics;
        }
      }
    }
  }
  EXPECT_GT(clipped_far, 0) << "the poses should see beyond max_depth somewhere";
  EXPECT_GT(checked_semantics, static_cast<int>(poses.size()) * camera.width * camera.height * 9 / 10);
}

// A camera and the packet widths it renders with, in one mode: the closed-form room and packet == single-ray cases.
struct CameraCase {
  std::string name;
  CameraSpec camera;
  std::vector<int> packet_widths;
  SensorMode mode;
};

void PrintTo(const CameraCase& c, std::ostream* os) { *os << c.name; }

class BatchRendererRoom : public ::testing::TestWithParam<CameraCase> {};

TEST_P(BatchRendererRoom, DepthAndSemanticsAreClosedForm) {
  for (int packet_width : GetParam().packet_widths) {
    SCOPED_TRACE("packet width " + std::to_string(packet_width));
    ExpectAnalyticRoom(GetParam().camera, packet_width, GetParam().mode);
  }
}

INSTANTIATE_TEST_SUITE_P(
    BatchRenderer, BatchRendererRoom,
    ::testing::Values(CameraCase{"BoxRoomDepthIsClosedFormPacket16", Camera(96, 72), {16}, SensorMode::kPacket},
                      CameraCase{"BoxRoomDepthIsClosedFormPacket8", Camera(96, 72), {8}, SensorMode::kPacket},
                      CameraCase{"BoxRoomDepthIsClosedFormSingle", Camera(96, 72), {0}, SensorMode::kSingle},
                      CameraCase{"OddResolutionMatchesClosedForm", Camera(30, 17, 90.f), {16, 8}, SensorMode::kPacket}),
    testing::CaseName<CameraCase>);

TEST(BatchRenderer, NearHitsReadMinDepth) {
  const Aabb room{{-2.f, 0.f, -3.f}, {2.f, 2.5f, 3.f}};
  auto scene = BuildOrDie(MakeBoxRoom(room));
  const CameraSpec camera = Camera(16, 12, 30.f);
  auto renderer = CreateOrDie(camera, 1, false);
  RenderAll(renderer.get(), scene.get(), {Pose(0, 0, -2.7f, 0)}, SensorMode::kPacket);  // 0.3 m from z-min wall
  for (int p = 0; p < camera.width * camera.height; ++p) {
    ASSERT_FLOAT_EQ(renderer->depth(0)[p], 0.5f);
    ASSERT_EQ(renderer->semantic(0)[p], 5);
  }
}

// A box of id 7 filling the camera-frame square |x|, |y| < 0.25 at depth 2 (its front face is 1 m wide
// and centred on the camera axis); the rest of the view sees the far room.
TEST(BatchRenderer, SemanticIdsLandOnTheRightObject) {
  SceneMesh mesh = MakeBoxRoom({{-10.f, -1.f, -10.f}, {10.f, 4.f, 10.f}});
  AppendBox({{-0.5f, 0.38f, -3.f}, {0.5f, 1.38f, -2.f}}, 7, {200, 10, 10}, &mesh);
  AddObject(7, "chair", &mesh);
  FinishObjects(&mesh);
  auto scene = BuildOrDie(std::move(mesh));
  const CameraSpec camera = Camera(64, 48);
  for (int packet_width : {16, 8}) {
    auto renderer = CreateOrDie(camera, 1, false, packet_width);
    RenderAll(renderer.get(), scene.get(), {Pose(0, 0, 0, 0)}, SensorMode::kPacket);
    const CameraIntrinsics k = renderer->intrinsics();
    const float pad = 1.f / k.f_px;
    int inside = 0;
    for (int r = 0; r < camera.height; ++r) {
      for (int c = 0; c < camera.width; ++c) {
        const float x = std::fabs((c - k.cx) / k.f_px), y = std::fabs((k.cy - r) / k.f_px);
        const size_t p = static_cast<size_t>(r) * camera.width + c;
        if (x < 0.25f - pad && y < 0.25f - pad) {
          ASSERT_EQ(renderer->semantic(0)[p], 7) << r << "," << c;
          ASSERT_NEAR(renderer->depth(0)[p], 2.f, 1e-4);
          ++inside;
        } else if (x > 0.25f + pad || y > 0.25f + pad) {
          ASSERT_NE(renderer->semantic(0)[p], 7) << r << "," << c;
        }
      }
    }
    // |dx| < 0.25 spans about 0.25 * 2 * f = 19.6 columns and rows.
    EXPECT_GE(inside, 16 * 16);
  }
}

// Positive yaw turns left (Habitat): at yaw pi/2 the camera faces -x and its right is -z. A box seen to the
// upper right at yaw 0 lands in the same image region after rotating both box and agent.
TEST(BatchRenderer, YawAndImageOrientationFollowHabitat) {
  SceneMesh mesh = MakeBoxRoom({{-10.f, -1.f, -10.f}, {10.f, 4.f, 10.f}});
  // yaw 0: forward -z, right +x. Box right of and above the optical axis (camera at y = 0.88).
  AppendBox({{0.2f, 1.08f, -3.f}, {1.f, 1.68f, -2.f}}, 7, {200, 10, 10}, &mesh);
  // yaw pi/2: forward -x, right -z. The same box rotated with the agent.
  AppendBox({{-3.f, 1.08f, 9.f - 1.f}, {-2.f, 1.68f, 9.f - 0.2f}}, 8, {10, 200, 10}, &mesh);
  AddObject(7, "a", &mesh);
  AddObject(8, "b", &mesh);
  FinishObjects(&mesh);
  auto scene = BuildOrDie(std::move(mesh));
  const CameraSpec camera = Camera(40, 30);
  auto renderer = CreateOrDie(camera, 2, false);
  RenderAll(renderer.get(), scene.get(), {Pose(0, 0, 0, 0), Pose(0, 0, 9.f, static_cast<float>(M_PI / 2))},
            SensorMode::kPacket);
  for (int slot = 0; slot < 2; ++slot) {
    const int32_t id = 7 + slot;
    int count = 0;
    for (int r = 0; r < camera.height; ++r) {
      for (int c = 0; c < camera.width; ++c) {
        if (renderer->semantic(slot)[r * camera.width + c] != id) continue;
        ++count;
        EXPECT_GT(c, camera.width / 2) << "slot " << slot << ": object should be right of centre";
        EXPECT_LT(r, camera.height / 2) << "slot " << slot << ": object should be above centre (row 0 = top)";
      }
    }
    EXPECT_GT(count, 20) << "slot " << slot;
    EXPECT_EQ(std::count(renderer->semantic(slot), renderer->semantic(slot) + camera.width * camera.height, 15 - id),
              0);
  }
}

// The synthetic apartment from `count` sampled view poses, and two RGB renderers of `camera` with a slot for each:
// for the tests that render the same frames two ways.
struct TwoRenderers {
  std::shared_ptr<const RenderScene> scene;
  std::vector<AgentPose> poses;
  std::unique_ptr<BatchRenderer> a, b;
};

TwoRenderers ApartmentTwice(const CameraSpec& camera, int count, uint64_t seed, int packet_width = 0) {
  TwoRenderers t;
  t.scene = BuildOrDie(MakeSyntheticApartment());
  t.poses = SampleViewPoses(*t.scene, 0.f, count, seed);
  t.a = CreateOrDie(camera, count, true, packet_width);
  t.b = CreateOrDie(camera, count, true, packet_width);
  return t;
}

void ExpectPacketEqualsSingle(const CameraSpec& camera, int packet_width) {
  const TwoRenderers t = ApartmentTwice(camera, 6, 11, packet_width);
  ASSERT_EQ(t.poses.size(), 6u);
  BatchRenderer* packet = t.a.get();
  BatchRenderer* single = t.b.get();
  RenderAll(packet, t.scene.get(), t.poses, SensorMode::kPacket);
  RenderAll(single, t.scene.get(), t.poses, SensorMode::kSingle);
  const size_t pixels = static_cast<size_t>(6) * camera.width * camera.height;
  size_t depth_diff = 0, semantic_diff = 0, rgb_diff = 0;
  for (size_t p = 0; p < pixels; ++p) {
    depth_diff += packet->depth(0)[p] != single->depth(0)[p];
    semantic_diff += packet->semantic(0)[p] != single->semantic(0)[p];
  }
  for (size_t p = 0; p < 3 * pixels; ++p) rgb_diff += packet->rgb(0)[p] != single->rgb(0)[p];
  EXPECT_EQ(depth_diff, 0u);
  EXPECT_EQ(semantic_diff, 0u);
  EXPECT_EQ(rgb_diff, 0u);
  // The images are not trivially equal: several objects are seen and every pixel hits (a closed apartment).
  std::vector<int32_t> ids(packet->semantic(0), packet->semantic(0) + pixels);
  std::sort(ids.begin(), ids.end());
  EXPECT_GT(std::unique(ids.begin(), ids.end()) - ids.begin(), 5);
  EXPECT_EQ(std::count(packet->depth(0), packet->depth(0) + pixels, 0.f), 0);
}

class BatchRendererPacket : public ::testing::TestWithParam<CameraCase> {};

TEST_P(BatchRendererPacket, EqualsSingleRays) {
  for (int packet_width : GetParam().packet_widths) {
    SCOPED_TRACE("packet width " + std::to_string(packet_width));
    ExpectPacketEqualsSingle(GetParam().camera, packet_width);
  }
}

INSTANTIATE_TEST_SUITE_P(
    BatchRenderer, BatchRendererPacket,
    ::testing::Values(CameraCase{"Packet16EqualsSingleRays", Camera(160, 120), {16}, SensorMode::kPacket},
                      CameraCase{"Packet8EqualsSingleRays", Camera(160, 120), {8}, SensorMode::kPacket},
                      CameraCase{
                          "PacketEqualsSingleRaysAtOddResolution", Camera(30, 17), {16, 8}, SensorMode::kPacket}),
    testing::CaseName<CameraCase>);

TEST(BatchRenderer, ThreadCountDoesNotChangeImages) {
  const CameraSpec camera = Camera(128, 96);
  const TwoRenderers t = ApartmentTwice(camera, 8, 5);
  ASSERT_EQ(t.poses.size(), 8u);  // a renders with one thread, b with two
  {
    ThreadLimit limit(1);
    RenderAll(t.a.get(), t.scene.get(), t.poses, SensorMode::kPacket);
  }
  {
    ThreadLimit limit(2);
    RenderAll(t.b.get(), t.scene.get(), t.poses, SensorMode::kPacket);
  }
  const size_t pixels = static_cast<size_t>(8) * camera.width * camera.height;
  EXPECT_EQ(std::memcmp(t.a->depth(0), t.b->depth(0), pixels * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(t.a->semantic(0), t.b->semantic(0), pixels * sizeof(int32_t)), 0);
  EXPECT_EQ(std::memcmp(t.a->rgb(0), t.b->rgb(0), pixels * 3), 0);
}

TEST(BatchRenderer, RgbWantedLimitsShadingToThoseSlots) {
  const CameraSpec camera = Camera(64, 48);
  const TwoRenderers t = ApartmentTwice(camera, 4, 11);
  ASSERT_EQ(t.poses.size(), 4u);  // a shades every slot, b only the wanted ones
  RenderAll(t.a.get(), t.scene.get(), t.poses, SensorMode::kPacket);
  std::vector<const RenderScene*> scenes(t.poses.size(), t.scene.get());
  const uint8_t wanted[4] = {1, 0, 1, 0};
  ASSERT_TRUE(t.b->Render(scenes.data(), t.poses.data(), nullptr, 4, SensorMode::kPacket, wanted).ok());
  const size_t pixels = static_cast<size_t>(camera.width) * camera.height;
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(std::memcmp(t.a->depth(s), t.b->depth(s), pixels * sizeof(float)), 0) << s;
    EXPECT_EQ(std::memcmp(t.a->semantic(s), t.b->semantic(s), pixels * sizeof(int32_t)), 0) << s;
    size_t lit = 0;
    for (size_t p = 0; p < 3 * pixels; ++p) lit += t.b->rgb(s)[p] != 0;
    if (wanted[s]) {
      EXPECT_EQ(std::memcmp(t.a->rgb(s), t.b->rgb(s), pixels * 3), 0) << s;
    } else {
      EXPECT_EQ(lit, 0u) << "slot " << s << " was shaded";  // still the zero-initialised buffer
    }
  }
}

TEST(BatchRenderer, InactiveSlotsKeepTheirImages) {
  const Aabb room{{-2.f, 0.f, -3.f}, {2.f, 2.5f, 3.f}};
  auto scene = BuildOrDie(MakeBoxRoom(room));
  const CameraSpec camera = Camera(20, 12);
  auto renderer = CreateOrDie(camera, 3, false);
  std::vector<AgentPose> poses = {Pose(0, 0, 0, 0), Pose(0, 0, 0, 0), Pose(0, 0, 0, 0)};
  RenderAll(renderer.get(), scene.get(), poses, SensorMode::kPacket);
  const float before = renderer->depth(1)[0];
  poses[0].yaw_rad = poses[1].yaw_rad = 3.1f;
  const RenderScene* scenes[3] = {scene.get(), nullptr, scene.get()};  // an inactive slot needs no scene
  const uint8_t active[3] = {1, 0, 1};
  ASSERT_TRUE(renderer->Render(scenes, poses.data(), active, 3).ok());
  EXPECT_EQ(renderer->depth(1)[0], before);
  EXPECT_NE(renderer->depth(0)[0], before);
  EXPECT_EQ(renderer->depth(2)[0], before);
}

TEST(BatchRenderer, RenderRejectsMoreSlotsThanAllocated) {
  auto scene = BuildOrDie(MakeBoxRoom({{-1.f, 0.f, -1.f}, {1.f, 2.f, 1.f}}));
  auto renderer = CreateOrDie(CameraSpec{}, 1, false);
  const RenderScene* scenes[2] = {scene.get(), scene.get()};
  const AgentPose poses[2];
  const Status status = renderer->Render(scenes, poses, nullptr, 2);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("2 slots"), std::string::npos) << status.message();
}

TEST(BatchRenderer, RenderRejectsActiveSlotWithoutScene) {
  auto renderer = CreateOrDie(CameraSpec{}, 2, false);
  const RenderScene* scenes[2] = {nullptr, nullptr};
  const AgentPose poses[2];
  const uint8_t active[2] = {0, 1};
  const Status status = renderer->Render(scenes, poses, active, 2);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("slot 1"), std::string::npos) << status.message();
}

TEST(BatchRenderer, MissesReadZeroDepthNoObjectAndBlack) {
  SceneMesh mesh;
  AppendBox({{-0.5f, 0.38f, -3.f}, {0.5f, 1.38f, -2.f}}, 4, {90, 120, 150}, &mesh);
  AddObject(4, "box", &mesh);
  FinishObjects(&mesh);
  auto scene = BuildOrDie(std::move(mesh));
  const CameraSpec camera = Camera(33, 21);
  auto renderer = CreateOrDie(camera, 1, true);
  RenderAll(renderer.get(), scene.get(), {Pose(0, 0, 0, 0)}, SensorMode::kPacket);
  const int corner = 0, centre = (camera.height / 2) * camera.width + camera.width / 2;
  EXPECT_EQ(renderer->depth(0)[corner], 0.f);
  EXPECT_EQ(renderer->semantic(0)[corner], -1);
  EXPECT_EQ(renderer->rgb(0)[3 * corner] + renderer->rgb(0)[3 * corner + 1] + renderer->rgb(0)[3 * corner + 2], 0);
  EXPECT_EQ(renderer->semantic(0)[centre], 4);
  // The centre pixel looks straight at the front face: full headlight, the material colour itself.
  EXPECT_EQ(renderer->rgb(0)[3 * centre], 90);
  EXPECT_EQ(renderer->rgb(0)[3 * centre + 1], 120);
  EXPECT_EQ(renderer->rgb(0)[3 * centre + 2], 150);
  EXPECT_EQ(renderer->rgb_enabled(), true);
}

TEST(BatchRenderer, RgbIsNullWhenDisabled) {
  auto renderer = CreateOrDie(CameraSpec{}, 2, false);
  EXPECT_EQ(renderer->rgb(0), nullptr);
  EXPECT_EQ(renderer->rgb(1), nullptr);
}

// A 2x2 texture on a 2 m x 2 m wall at z = -2 facing the camera: each image quadrant shows its texel,
// dimmed by the headlight term ambient + (1 - ambient) * cos.
TEST(BatchRenderer, TexturedWallShowsNearestTexelWithHeadlightShading) {
  SceneMesh mesh;
  const float y0 = 0.88f - 1.f, y1 = 0.88f + 1.f;
  mesh.vertices = {{-1.f, y1, -2.f}, {1.f, y1, -2.f}, {1.f, y0, -2.f}, {-1.f, y0, -2.f}};
  mesh.uvs = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};  // v = 0 at the top edge
  mesh.indices = {0, 3, 2, 0, 2, 1};                            // counter-clockwise seen from +z
  mesh.triangle_object = {3, 3};
  mesh.triangle_color = {{1, 1, 1}, {1, 1, 1}};
  mesh.triangle_texture = {0, 0};
  Texture tex;
  tex.width = 2;
  tex.height = 2;
  tex.rgb = {250, 0, 0,   0,   250, 0,   // top row: red, green
             0,   0, 250, 250, 250, 0};  // bottom row: blue, yellow
  mesh.textures.push_back(tex);
  AddObject(3, "painting", &mesh);
  FinishObjects(&mesh);
  auto scene = BuildOrDie(std::move(mesh));
  const CameraSpec camera = Camera(40, 40, 40.f);  // the wall (tan = 0.5) fills the view (tan(20 deg) = 0.36)
  for (SensorMode mode : {SensorMode::kPacket, SensorMode::kSingle}) {
    auto renderer = CreateOrDie(camera, 1, true);
    RenderAll(renderer.get(), scene.get(), {Pose(0, 0, 0, 0)}, mode);
    const CameraIntrinsics k = renderer->intrinsics();
    const uint8_t* rgb = renderer->rgb(0);
    for (int r = 0; r < camera.height; ++r) {
      for (int c = 0; c < camera.width; ++c) {
        const int texel = (r < camera.height / 2 ? 0 : 2) + (c < camera.width / 2 ? 0 : 1);
        const double dx = (c - k.cx) / k.f_px, dy = (k.cy - r) / k.f_px;
        const double shade = 0.25 + 0.75 / std::sqrt(1 + dx * dx + dy * dy);
        for (int ch = 0; ch < 3; ++ch) {
          const double want = tex.rgb[3 * texel + ch] * shade;
          ASSERT_NEAR(rgb[3 * (r * camera.width + c) + ch], want, 1.0) << r << "," << c << " ch " << ch;
        }
      }
    }
  }
}

TEST(RenderScene, CastRayHitsTheExpectedWall) {
  const Aabb room{{-2.f, 0.f, -3.f}, {2.f, 2.5f, 3.f}};
  auto scene = BuildOrDie(MakeBoxRoom(room));
  const RenderScene::Hit hit = scene->CastRay({0.5f, 1.f, 0.f}, {2.f, 0.f, 0.f});  // |dir| = 2
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t, 0.75f, 1e-6);
  EXPECT_EQ(hit.object_id, 4);  // x-max wall
  EXPECT_NEAR(hit.point.x, 2.f, 1e-6);
  EXPECT_NEAR(hit.point.y, 1.f, 1e-6);
  EXPECT_GE(hit.triangle, 0);
  EXPECT_EQ(scene->mesh().triangle_object[hit.triangle], 4);
  const RenderScene::Hit down = scene->CastRay({0.f, 1.f, 0.f}, {0.f, -1.f, 0.f});
  ASSERT_TRUE(down.hit);
  EXPECT_EQ(down.object_id, 1);  // floor
  EXPECT_NEAR(down.t, 1.f, 1e-6);
}

TEST(RenderScene, CastRayRespectsTMax) {
  auto scene = BuildOrDie(MakeBoxRoom({{-2.f, 0.f, -3.f}, {2.f, 2.5f, 3.f}}));
  EXPECT_FALSE(scene->CastRay({0.5f, 1.f, 0.f}, {1.f, 0.f, 0.f}, 1.4f).hit);
  EXPECT_TRUE(scene->CastRay({0.5f, 1.f, 0.f}, {1.f, 0.f, 0.f}, 1.6f).hit);
}

TEST(RenderScene, CastRayMissesOutsideTheMesh) {
  auto scene = BuildOrDie(MakeBoxRoom({{-2.f, 0.f, -3.f}, {2.f, 2.5f, 3.f}}));
  const RenderScene::Hit hit = scene->CastRay({0.f, 10.f, 0.f}, {0.f, 1.f, 0.f});
  EXPECT_FALSE(hit.hit);
  EXPECT_EQ(hit.triangle, -1);
  EXPECT_EQ(hit.object_id, -1);
}

TEST(RenderScene, OccludedSeesBoxesBetweenPoints) {
  SceneMesh mesh = MakeBoxRoom({{-3.f, 0.f, -3.f}, {3.f, 2.5f, 3.f}});
  AppendBox({{-0.5f, 0.f, -0.5f}, {0.5f, 1.f, 0.5f}}, 9, {1, 2, 3}, &mesh);
  AddObject(9, "table", &mesh);
  FinishObjects(&mesh);
  auto scene = BuildOrDie(std::move(mesh));
  EXPECT_TRUE(scene->Occluded({-2.f, 0.5f, 0.f}, {2.f, 0.5f, 0.f}));   // through the box
  EXPECT_FALSE(scene->Occluded({-2.f, 1.5f, 0.f}, {2.f, 1.5f, 0.f}));  // above it
  EXPECT_FALSE(scene->Occluded({-2.f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f})) << "target on the box surface is visible";
  EXPECT_TRUE(scene->Occluded({-2.f, 0.5f, 0.f}, {0.5f, 0.5f, 0.f})) << "the far face is hidden by the near one";
  EXPECT_FALSE(scene->Occluded({1.f, 1.f, 1.f}, {1.f, 1.f, 1.f}));
}

// Each malformed mesh is rejected at Build with its source path named.
void ExpectBuildRejects(SceneMesh mesh, const std::string& what) {
  mesh.source_path = "scenes/bad.glb";
  auto scene = RenderScene::Build(std::make_shared<const SceneMesh>(std::move(mesh)));
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(scene.status().message().find("scenes/bad.glb"), std::string::npos) << scene.status().message();
  EXPECT_NE(scene.status().message().find(what), std::string::npos) << scene.status().message();
}

SceneMesh OneBox() {
  SceneMesh mesh;
  AppendBox({{0.f, 0.f, 0.f}, {1.f, 1.f, 1.f}}, 1, {1, 1, 1}, &mesh);
  return mesh;
}

TEST(RenderSceneBuild, NullMeshIsRejected) { EXPECT_FALSE(RenderScene::Build(nullptr).ok()); }

// A malformed mesh: OneBox() as `spoil` changes it, and what Build's error must name.
using BadMeshCase = testing::SpoiledCase<SceneMesh>;

const BadMeshCase kBadMeshes[] = {
    {"EmptyMeshIsRejected", [](SceneMesh& m) { m = SceneMesh{}; }, "no triangles"},
    {"IndexCountNotMultipleOfThreeIsRejected", [](SceneMesh& m) { m.indices.push_back(0); }, "multiple of 3"},
    {"IndexOutOfRangeIsRejected", [](SceneMesh& m) { m.indices[7] = 1000; }, "triangle 2 references vertex 1000"},
    {"NonFiniteVertexIsRejected", [](SceneMesh& m) { m.vertices[3].y = NAN; }, "vertex 3"},
    {"MissingTriangleObjectsAreRejected", [](SceneMesh& m) { m.triangle_object.pop_back(); }, "triangle_object"},
    {"WrongTriangleColorCountIsRejected", [](SceneMesh& m) { m.triangle_color.pop_back(); }, "triangle_color"},
    {"WrongUvCountIsRejected", [](SceneMesh& m) { m.uvs.resize(2); }, "uvs"},
    {"TextureIndexOutOfRangeIsRejected",
     [](SceneMesh& m) {
       m.uvs.resize(m.vertices.size());
       m.triangle_texture.assign(m.NumTriangles(), -1);
       m.triangle_texture[4] = 0;
     },
     "triangle 4 uses texture 0"},
    {"TexturedTriangleWithoutUvsIsRejected",
     [](SceneMesh& m) {
       m.textures.push_back(Texture{1, 1, {1, 2, 3}});
       m.triangle_texture.assign(m.NumTriangles(), 0);
     },
     "no uvs"},
    {"TruncatedTextureIsRejected",
     [](SceneMesh& m) {
       m.textures.push_back(Texture{2, 2, {1, 2, 3}});
     },
     "texture 0 is 2x2"},
};

class RenderSceneBuildBad : public ::testing::TestWithParam<BadMeshCase> {};

TEST_P(RenderSceneBuildBad, IsRejected) {
  SceneMesh mesh = OneBox();
  GetParam().spoil(mesh);
  ExpectBuildRejects(mesh, GetParam().what);
}

INSTANTIATE_TEST_SUITE_P(RenderSceneBuild, RenderSceneBuildBad, ::testing::ValuesIn(kBadMeshes),
                         testing::CaseName<BadMeshCase>);

}  // namespace
}  // namespace bn
