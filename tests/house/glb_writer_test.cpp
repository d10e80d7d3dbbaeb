// glb writer on hand-made meshes: container validity, the z-up file frame, colour splitting, errors.
#include <gtest/gtest.h>

#include <set>

#include "src/gen/house_writer.h"
#include "src/scene/glb_writer.h"
#include "tests/house/glb_test_util.h"

namespace bn {
namespace {

// Two triangles sharing an edge (vertices 1 and 2), in the world frame.
SceneMesh TwoTriangles() {
  SceneMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 0, -1}, {1, 2, -1}};
  m.indices = {0, 1, 2, 2, 1, 3};
  m.triangle_object = {1, 2};
  m.triangle_color = {{{255, 0, 0}}, {{0, 128, 255}}};
  return m;
}

TEST(GlbWriter, ContainerIsValidAndZUp) {
  const SceneMesh m = TwoTriangles();
  Result<std::string> bytes = EncodeGlb(m, m.triangle_color);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  testing::ParsedGlb g;
  testing::ParseGlb(*bytes, &g);
  ASSERT_TRUE(g.ok);
  // Vertices 1 and 2 carry two colours, so they are duplicated after the originals: 4 + 2.
  ASSERT_EQ(g.positions.size(), 3u * 6);
  ASSERT_EQ(g.indices.size(), 6u);
  // File frame (x, -z, y); Habitat's rotation world = (x_f, z_f, -y_f) gives the world point back.
  for (size_t t = 0; t < 6; ++t) {
    const Vec3f& w = m.vertices[m.indices[t]];
    const uint32_t v = g.indices[t];
    const float xf = g.positions[3 * v], yf = g.positions[3 * v + 1], zf = g.positions[3 * v + 2];
    EXPECT_FLOAT_EQ(xf, w.x);
    EXPECT_FLOAT_EQ(zf, w.y);
    EXPECT_FLOAT_EQ(-yf, w.z);
    const auto& c = m.triangle_color[t / 3];
    EXPECT_EQ(g.colors[4 * v], c[0]);
    EXPECT_EQ(g.colors[4 * v + 1], c[1]);
    EXPECT_EQ(g.colors[4 * v + 2], c[2]);
    EXPECT_EQ(g.colors[4 * v + 3], 255);
  }
  // The first triangle keeps the original vertex numbers.
  EXPECT_EQ(g.indices[0], 0u);
  EXPECT_EQ(g.indices[1], 1u);
  EXPECT_EQ(g.indices[2], 2u);
  // Normals: the first triangle faces world +y (counter-clockwise seen from above), i.e. file +z.
  ASSERT_EQ(g.normals.size(), g.positions.size());
  EXPECT_NEAR(g.normals[2], 1.0f, 1e-6f);
}

TEST(GlbWriter, YUpOptionKeepsCoordinates) {
  const SceneMesh m = TwoTriangles();
  GlbWriteOptions o;
  o.z_up_file_frame = false;
  o.write_normals = false;
  Result<std::string> bytes = EncodeGlb(m, m.triangle_color, o);
  ASSERT_TRUE(bytes.ok());
  testing::ParsedGlb g;
  testing::ParseGlb(*bytes, &g);
  ASSERT_TRUE(g.ok);
  EXPECT_TRUE(g.normals.empty());
  EXPECT_FLOAT_EQ(g.positions[3 * 3 + 1], 2.0f);
  EXPECT_FLOAT_EQ(g.positions[3 * 3 + 2], -1.0f);
}

TEST(GlbWriter, SameColourSharesVertices) {
  SceneMesh m = TwoTriangles();
  m.triangle_color[1] = m.triangle_color[0];
  Result<std::string> bytes = EncodeGlb(m, m.triangle_color);
  ASSERT_TRUE(bytes.ok());
  testing::ParsedGlb g;
  testing::ParseGlb(*bytes, &g);
  EXPECT_EQ(g.positions.size(), 3u * 4);
  EXPECT_EQ(g.indices, m.indices);
}

TEST(GlbWriter, DeterministicBytes) {
  const SceneMesh m = TwoTriangles();
  EXPECT_EQ(*EncodeGlb(m, m.triangle_color), *EncodeGlb(m, m.triangle_color));
}

TEST(GlbWriter, EmptyMeshIsAnError) {
  SceneMesh m;
  Result<std::string> bytes = EncodeGlb(m, {});
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.status().code(), StatusCode::kInvalidArgument);
}

TEST(GlbWriter, ColourCountMismatchIsAnError) {
  const SceneMesh m = TwoTriangles();
  Result<std::string> bytes = EncodeGlb(m, {{{1, 2, 3}}});
  ASSERT_FALSE(bytes.ok());
  EXPECT_NE(bytes.status().message().find("1 triangle colours for 2 triangles"), std::string::npos);
}

TEST(GlbWriter, BadIndexIsAnError) {
  SceneMesh m = TwoTriangles();
  m.indices[5] = 99;
  EXPECT_FALSE(EncodeGlb(m, m.triangle_color).ok());
}

TEST(GlbWriter, UnwritablePathNamesFile) {
  const SceneMesh m = TwoTriangles();
  Status s = WriteGlbFile("/nonexistent_dir/x.glb", m, m.triangle_color);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("/nonexistent_dir/x.glb"), std::string::npos);
}

TEST(SemanticColor, UniqueAndNeverBlack) {
  std::set<uint32_t> seen;
  for (int32_t id = 1; id <= 200000; ++id) {
    const auto c = SemanticColor(id);
    const uint32_t v = (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | c[2];
    ASSERT_NE(v, 0u) << id;
    ASSERT_TRUE(seen.insert(v).second) << "colour repeats at id " << id;
  }
  EXPECT_EQ(SemanticColor(0), (std::array<uint8_t, 3>{0, 0, 0}));
}

}  // namespace
}  // namespace bn
