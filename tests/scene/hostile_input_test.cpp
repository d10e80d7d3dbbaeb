// Scene files made by someone else: nothing in them may crash the loader or abort the process.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "src/scene/scene_loader.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

using testing::TmpDir;

std::string Nested(int depth) { return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']'); }

// A binary glTF holding only the JSON chunk `json` (padded with spaces to 4 bytes, as the format wants).
std::string GlbWithJson(std::string json) {
  while (json.size() % 4) json += ' ';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = static_cast<uint32_t>(12 + 8 + json.size());
  return "glTF" + u32(2) + u32(total) + u32(static_cast<uint32_t>(json.size())) + "JSON" + json;
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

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

}  // namespace
}  // namespace bn
