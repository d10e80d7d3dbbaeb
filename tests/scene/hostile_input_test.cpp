// Scene files made by someone else: nothing in them may crash the loader or abort the process.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "src/scene/ply_reader.h"
#include "src/scene/scene_loader.h"
#include "src/scene/semantic_formats.h"
#include "src/scene/texture_decode.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

using testing::TmpDir;

std::string Nested(int depth) {
  return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']');
}

// A binary glTF holding only the JSON chunk `json` (padded with spaces to 4 bytes, as the format wants).
std::string GlbWithJson(std::string json) {
  while (json.size() % 4) json += ' ';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = static_cast<uint32_t>(12 + 8 + json.size());
  return "glTF" + u32(2) + u32(total) + u32(static_cast<uint32_t>(json.size())) + "JSON" + json;
}

void WriteBytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// Regression: the JSON chunk of a .glb nested a million levels deep crashed inside assimp (stack overflow).
TEST(HostileScene, DeeplyNestedGlbJsonChunkIsAParseError) {
  const std::string path = TmpDir("hostile_glb") + "/deep.glb";
  WriteBytes(path, GlbWithJson(R"({"asset": {"version": "2.0"}, "extras": )" + Nested(1000000) + "}"));
  auto scene = LoadScene(path);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kParseError);
  EXPECT_NE(scene.status().message().find(path + ": glTF JSON chunk: JSON nested deeper than"), std::string::npos)
      << scene.status().message();
}

TEST(HostileScene, DeeplyNestedGltfTextIsAParseError) {
  const std::string path = TmpDir("hostile_gltf") + "/deep.gltf";
  WriteBytes(path, R"({"asset": {"version": "2.0"}, "extras": )" + Nested(1000000) + "}");
  auto scene = LoadScene(path);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("nested deeper than"), std::string::npos) << scene.status().message();
}

TEST(HostileScene, GlbWhoseJsonChunkRunsPastTheFileIsAParseError) {
  std::string glb = GlbWithJson(R"({"asset": {"version": "2.0"}})");
  const uint32_t huge = 1u << 30;
  std::memcpy(glb.data() + 12, &huge, 4);
  EXPECT_EQ(CheckGltfBytes(glb, glb.size(), false, "x.glb").code(), StatusCode::kParseError);
  const std::string good = GlbWithJson(R"({"asset": {"version": "2.0"}})");
  EXPECT_TRUE(CheckGltfBytes(good, good.size(), false, "x.glb").ok());
  EXPECT_TRUE(CheckGltfBytes("not a glb at all", 16, false, "x.obj").ok());  // other formats go to assimp
}

TEST(HostileScene, DeeplyNestedStageConfigIsAParseError) {
  const std::string dir = TmpDir("hostile_stage");
  WriteBytes(dir + "/room.glb", GlbWithJson(R"({"asset": {"version": "2.0"}})"));
  WriteBytes(dir + "/room.stage_config.json", R"({"up": )" + Nested(100000) + "}");
  auto scene = LoadScene(dir + "/room.glb");
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("room.stage_config.json: JSON nested deeper than"), std::string::npos)
      << scene.status().message();
}

// Regression: a semantic .txt with instance id 2147483647 (or 1000000000) loaded, and the eval then aborted when
// a table was sized by the largest id (max_id + 1 overflowed). Ids above kMaxObjectId are a load error naming
// the line.
TEST(HostileScene, HugeSemanticIdsAreALoadErrorNamingTheLine) {
  for (const std::string id : {"2147483647", "1000000000", "65536"}) {
    const std::string text = "HM3D Semantic Annotations\n1,FF0000,\"chair\",0\n" + id + ",00FF00,\"bed\",1\n";
    auto parsed = ParseHm3dSemanticText(text, "room.semantic.txt");
    ASSERT_FALSE(parsed.ok()) << id;
    EXPECT_NE(parsed.status().message().find("room.semantic.txt:3: instance id '" + id + "'"), std::string::npos)
        << parsed.status().message();
  }
  EXPECT_TRUE(ParseHm3dSemanticText("HM3D Semantic Annotations\n65535,FF0000,\"chair\",0\n", "x").ok());
  auto house = ParseHouseText("ASCII 1.1\nC 0 1 chair 3 chair\nO 2147483647 0 0 0 0 0\n", "x.house");
  ASSERT_FALSE(house.ok());
  EXPECT_NE(house.status().message().find("x.house:3:"), std::string::npos) << house.status().message();
}

// A PLY header may claim any count and a face any object_id or colour; none may size an allocation, wrap or
// hit undefined float-to-int conversions.
TEST(HostileScene, PlyCountsAndIdsAreCheckedBeforeUse) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float red\nproperty float green\nproperty float blue\n";
  const std::string verts = "0 0 0 300 -5 nan\n1 0 0 1 2 3\n0 1 0 4 5 6\n";
  auto huge = ParsePly(
      "ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n",
      "big.ply");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find("declares 999999999999 entries"), std::string::npos)
      << huge.status().message();
  auto id =
      ParsePly(header + "element face 1\nproperty list uchar int vertex_indices\nproperty int object_id\nend_header\n" +
                   verts + "3 0 1 2 2147483647\n",
               "id.ply");
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.status().message().find("object_id"), std::string::npos) << id.status().message();
  auto ok =
      ParsePly(header + "element face 1\nproperty list uchar int vertex_indices\nproperty int object_id\nend_header\n" +
                   verts + "3 0 1 2 7\n",
               "ok.ply");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->vertex_colors[0], (std::array<uint8_t, 3>{255, 0, 0}));  // 300 -> 255, -5 -> 0, nan -> 0
  EXPECT_EQ(ok->triangle_object, std::vector<int32_t>{7});
  auto list = ParsePly(
      header + "element face 1\nproperty list float int vertex_indices\nend_header\n" + verts + "1e300 0 1 2\n",
      "list.ply");
  EXPECT_FALSE(list.ok());
  // Found by fuzz_ply (UBSan): a vertex index of 2.3e74 was converted to long long for the error message, and a
  // coordinate beyond FLT_MAX would be converted to float.
  auto index = ParsePly(
      header + "element face 1\nproperty list uchar double vertex_indices\nend_header\n" + verts + "3 0 1 2.3e74\n",
      "index.ply");
  ASSERT_FALSE(index.ok());
  EXPECT_NE(index.status().message().find("vertex index 2.3e+74 out of range"), std::string::npos)
      << index.status().message();
  // Found by fuzz_ply (ASan): a second vertex element resized the vertices but not their colours.
  auto twice =
      ParsePly(header + "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + verts +
                   "0 0 0\n1 0 0\n0 1 0\n1 1 0\n",
               "twice.ply");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("twice.ply: element vertex appears twice"), std::string::npos)
      << twice.status().message();
  auto far = ParsePly(header + "end_header\n0 0 0 1 2 3\n1e300 0 0 1 2 3\n0 1 0 4 5 6\n", "far.ply");
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.status().message().find("far.ply: vertex 1: coordinate 1e+300"), std::string::npos)
      << far.status().message();
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A texture whose header claims 30000 x 30000 pixels (2.7 GB of RGB) is refused before the decoder allocates.
TEST(HostileScene, TextureSizeIsReadFromTheHeaderBeforeDecoding) {
  const std::string corpus = std::string(BN_SOURCE_DIR) + "/tests/fuzz/corpus/texture_jpeg/";
  const std::string png = FileBytes(corpus + "gradient_8x6.png"), jpeg = FileBytes(corpus + "pattern_12x8.jpg");
  auto png_size = SniffImageSize(png), jpeg_size = SniffImageSize(jpeg);
  ASSERT_TRUE(png_size && jpeg_size);
  EXPECT_EQ(png_size->width * 100 + png_size->height, 806);
  EXPECT_EQ(jpeg_size->width * 100 + jpeg_size->height, 1208);
  Texture t;
  ASSERT_TRUE(DecodeTextureBytes(png, &t));
  EXPECT_EQ(t.width, 8);
  EXPECT_EQ(t.rgb.size(), 8u * 6 * 3);
  ASSERT_TRUE(DecodeTextureBytes(jpeg, &t));
  EXPECT_EQ(t.height, 8);
  std::string huge = png;                                  // IHDR width and height at bytes 16..23, big endian
  const unsigned char side[4] = {0x00, 0x00, 0x75, 0x30};  // 30000
  std::memcpy(huge.data() + 16, side, 4);
  std::memcpy(huge.data() + 20, side, 4);
  EXPECT_FALSE(DecodeTextureBytes(huge, &t));
  // Found by fuzz_texture_jpeg (UBSan): sides of 0xfcfcfcfc made width * height overflow int64.
  const unsigned char vast[4] = {0xfc, 0xfc, 0xfc, 0xfc};
  std::memcpy(huge.data() + 16, vast, 4);
  std::memcpy(huge.data() + 20, vast, 4);
  EXPECT_FALSE(DecodeTextureBytes(huge, &t));
  EXPECT_FALSE(DecodeTextureBytes(png, &t, /*max_pixels=*/47));
  EXPECT_FALSE(SniffImageSize(jpeg.substr(0, 10)).has_value());
  EXPECT_FALSE(DecodeTextureBytes("not an image", &t));
}

}  // namespace
}  // namespace bn
