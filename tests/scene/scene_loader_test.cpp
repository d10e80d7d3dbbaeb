// LoadScene on the real habitat-sim test assets: instancing, the z-up rotation, stage configs, formats.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "src/scene/scene_loader.h"
#include "tests/scene/glb_fixture.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

const std::string kScenes = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/scenes/";

using testing::TmpDir;

void ExpectVec(const Vec3f& v, float x, float y, float z, float tol) {
  EXPECT_NEAR(v.x, x, tol);
  EXPECT_NEAR(v.y, y, tol);
  EXPECT_NEAR(v.z, z, tol);
}

void ExpectBounds(const Aabb& b, const Vec3f& min, const Vec3f& max, float tol) {
  ExpectVec(b.min, min.x, min.y, min.z, tol);
  ExpectVec(b.max, max.x, max.y, max.z, tol);
}

// The scene at `path`; when it does not load, a failure naming the error and an empty mesh (whose bounds and counts
// then fail the checks that follow too).
SceneMesh LoadOrFail(const std::string& path, const SceneLoadOptions& options = {}) {
  auto r = LoadScene(path, options);
  if (r.ok()) return std::move(*r);
  ADD_FAILURE() << path << ": " << r.status().ToString();
  return SceneMesh{};
}

TEST(SceneLoaderTest, SimpleRoomInstancesEveryNodeAndRotatesZUp) {
  auto r = LoadScene(kScenes + "simple_room.glb");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const SceneMesh& m = *r;
  // 7 mesh primitives / 84 triangles in the file; assimp info (with FindInstances) reports only 48.
  EXPECT_EQ(m.NumTriangles(), 84u);
  EXPECT_EQ(m.vertices.size(), 190u);
  EXPECT_EQ(m.triangle_object.size(), 84u);
  EXPECT_EQ(m.triangle_color.size(), 84u);
  EXPECT_TRUE(std::all_of(m.triangle_object.begin(), m.triangle_object.end(), [](int32_t id) { return id == -1; }));
  EXPECT_TRUE(m.objects.empty());
  // File-frame bounds x -5.247..5.280, y -5.398..5.449, z -0.061..2.154; world = (x, z, -y).
  ExpectBounds(m.bounds, {-5.247026f, -0.061382f, -5.448618f}, {5.279844f, 2.153503f, 5.397877f}, 1e-4f);
  // Material 0.8 linear grey -> sRGB 231.
  EXPECT_EQ(m.triangle_color[0][0], 231);
  EXPECT_EQ(m.source_path, kScenes + "simple_room.glb");
}

TEST(SceneLoaderTest, SimpleRoomTableLegsAppearAtFourPositions) {
  // Name the four leg nodes through a YAML map, so each instance becomes one object.
  const std::string dir = TmpDir("legs");
  const std::string map = dir + "/legs.yaml";
  std::ofstream(map) << "- pattern: '^Cube\\.00[3-6]$'\n  category: leg\n";
  SceneLoadOptions opt;
  opt.semantics_path = map;
  auto r = LoadScene(kScenes + "simple_room.glb", opt);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->objects.size(), 4u);
  std::set<std::pair<int, int>> xz;  // centroid x, z rounded to cm
  for (const SceneObject& o : r->objects) {
    EXPECT_EQ(o.category, "leg");
    size_t tris = std::count(r->triangle_object.begin(), r->triangle_object.end(), o.id);
    EXPECT_EQ(tris, 12u);  // each instance is a full cube
    // Node translations (0|0.5, 0|0.5, 0.64) in the z-up file: world x = x_f, z = -y_f.
    xz.insert({static_cast<int>(std::lround(o.centroid.x * 100)), static_cast<int>(std::lround(o.centroid.z * 100))});
    EXPECT_NEAR(o.bounds.max.x - o.bounds.min.x, 0.15f, 1e-3f);  // cube scaled by 0.075 (half-size)
    EXPECT_NEAR(o.bounds.max.y - o.bounds.min.y, 1.0f, 1e-3f);   // and by 0.5 along the file's z (world y)
  }
  EXPECT_EQ(xz, (std::set<std::pair<int, int>>{{0, 0}, {50, 0}, {0, -50}, {50, -50}}));
}

TEST(SceneLoaderTest, UpAxisOverrideKeepsFileFrame) {
  SceneLoadOptions opt;
  opt.up_axis = UpAxis::kY;
  SceneMesh m = LoadOrFail(kScenes + "simple_room.glb", opt);
  ExpectBounds(m.bounds, {-5.247026f, -5.397877f, -0.061382f}, {5.279844f, 5.448618f, 2.153503f}, 1e-4f);
}

TEST(SceneLoaderTest, StageFloorConfigIsYUpWithScale) {
  SceneMesh m = LoadOrFail(kScenes + "stage_floor1.glb");
  EXPECT_EQ(m.NumTriangles(), 2048u);
  EXPECT_EQ(m.vertices.size(), 1089u);
  // stage_floor1.stage_config.json: up [0,1,0] (no rotation), scale [2,2,2].
  ExpectBounds(m.bounds, {-2 * 9.998819f, -2 * 0.793098f, -2 * 9.998819f},
               {2 * 9.998819f, 2 * 1.077979f, 2 * 9.998819f}, 1e-3f);
}

TEST(SceneLoaderTest, ForcedZUpRotatesStageFloor) {
  SceneLoadOptions opt;
  opt.up_axis = UpAxis::kZ;  // overrides the stage config's up axis; its scale (2) still applies (scene.scale: 0)
  SceneMesh m = LoadOrFail(kScenes + "stage_floor1.glb", opt);
  ExpectBounds(m.bounds, {2 * -9.998819f, 2 * -9.998819f, 2 * -1.077979f},
               {2 * 9.998819f, 2 * 9.998819f, 2 * 0.793098f}, 1e-3f);
  opt.scale = 1;  // and scene.scale overrides the scale on its own
  m = LoadOrFail(kScenes + "stage_floor1.glb", opt);
  ExpectBounds(m.bounds, {-9.998819f, -9.998819f, -1.077979f}, {9.998819f, 9.998819f, 0.793098f}, 1e-3f);
}

TEST(SceneLoaderTest, PlaneWithoutConfigIsZUpAndBecomesFloor) {
  SceneMesh m = LoadOrFail(kScenes + "plane.glb");
  EXPECT_EQ(m.NumTriangles(), 2048u);
  ExpectBounds(m.bounds, {-100, 0, -100}, {100, 0, 100}, 1e-3f);
  // Every face points up (+y) after the rotation.
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const Vec3f& a = m.vertices[m.indices[3 * t]];
    const Vec3f n = (m.vertices[m.indices[3 * t + 1]] - a).Cross(m.vertices[m.indices[3 * t + 2]] - a);
    ASSERT_GT(n.y, 0) << "triangle " << t;
  }
}

TEST(SceneLoaderTest, AsciiPlyIsTakenAsStored) {
  SceneMesh m = LoadOrFail(kScenes + "receptacle_mesh_simple_room_table.ply");
  EXPECT_EQ(m.NumTriangles(), 2u);
  // A plain .ply is y-up as stored (habitat places this table-top receptacle at y = 1.1675).
  ExpectBounds(m.bounds, {-0.45f, 1.167508f, -0.95f}, {0.95f, 1.167508f, 0.45f}, 1e-5f);
}

TEST(SceneLoaderTest, MirroringNodeTransformKeepsCounterClockwiseFaces) {
  const std::string dir = TmpDir("mirror");
  testing::GlbScene s;
  testing::GlbPrimitive tri;
  tri.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};  // CCW seen from +z (file up): normal +z
  tri.indices = {0, 1, 2};
  s.meshes = {{tri}};
  testing::GlbNode plain{"plain", 0};
  testing::GlbNode mirrored{"mirrored", 0};
  mirrored.scale = {-1, 1, 1};
  s.nodes = {plain, mirrored};
  s.roots = {0, 1};
  testing::WriteGlb(dir + "/tri.glb", s);
  auto r = LoadScene(dir + "/tri.glb");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->NumTriangles(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    const Vec3f& a = r->vertices[r->indices[3 * t]];
    const Vec3f n = (r->vertices[r->indices[3 * t + 1]] - a).Cross(r->vertices[r->indices[3 * t + 2]] - a);
    EXPECT_GT(n.y, 0) << "triangle " << t;  // file +z is world +y
  }
  EXPECT_NEAR(r->bounds.min.x, -1, 1e-6);
}

TEST(SceneLoaderTest, EmbeddedTextureIsDecodedWithTopRowAtVZero) {
  const std::string dir = TmpDir("texture");
  // 2x2 PNG: top row red, bottom row blue.
  const std::vector<uint8_t> png = testing::EncodePng({255, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 255}, 2, 2);
  testing::GlbScene s;
  testing::GlbPrimitive quad;
  quad.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  quad.uvs = {0, 0, 1, 0, 1, 1, 0, 1};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.material = 0;
  s.meshes = {{quad}};
  s.nodes = {{"quad", 0}};
  s.roots = {0};
  s.materials = {{{1, 1, 1, 1}, 0}};
  s.png_images = {png};
  testing::WriteGlb(dir + "/quad.glb", s);
  auto r = LoadScene(dir + "/quad.glb");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->textures.size(), 1u);
  const Texture& tex = r->textures[0];
  ASSERT_EQ(tex.width, 2);
  ASSERT_EQ(tex.height, 2);
  EXPECT_EQ(tex.rgb[0], 255);  // row 0 (top) red
  EXPECT_EQ(tex.rgb[2], 0);
  EXPECT_EQ(tex.rgb[6], 0);  // row 1 blue
  EXPECT_EQ(tex.rgb[8], 255);
  ASSERT_EQ(r->uvs.size(), r->vertices.size());
  ASSERT_EQ(r->triangle_texture, (std::vector<int32_t>{0, 0}));
  // UVs come back in the file's glTF convention.
  EXPECT_FLOAT_EQ(r->uvs[0][1], 0.f);
  EXPECT_FLOAT_EQ(r->uvs[2][1], 1.f);

  SceneLoadOptions no_tex;
  no_tex.load_textures = false;
  auto plain = LoadScene(dir + "/quad.glb", no_tex);
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->textures.empty());
  EXPECT_TRUE(plain->triangle_texture.empty());
}

TEST(SceneLoaderTest, MaterialColourIsConvertedFromLinear) {
  const std::string dir = TmpDir("colour");
  testing::GlbScene s;
  s.meshes = {{testing::Box({0, 0, 0}, {1, 1, 1}, {}, false, 0)}, {testing::Box({2, 0, 0}, {3, 1, 1}, {}, false, 1)}};
  s.nodes = {{"red", 0}, {"half", 1}};
  s.roots = {0, 1};
  s.materials = {{{1, 0, 0, 1}}, {{0.5f, 0.5f, 0.5f, 1}}};
  testing::WriteGlb(dir + "/c.glb", s);
  auto r = LoadScene(dir + "/c.glb");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->NumTriangles(), 24u);
  EXPECT_EQ(r->triangle_color[0], (std::array<uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(r->triangle_color[12], (std::array<uint8_t, 3>{188, 188, 188}));  // sRGB(0.5)
}

}  // namespace
}  // namespace bn
