// The HM3D-layout files of a generated house: deterministic bytes, valid glb, semantic.txt consistent with
// the semantic.glb colours, and (when available) a round trip through LoadScene and `assimp info`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"
#include "src/gen/house_writer.h"
#include "tests/house/glb_test_util.h"
#include "tests/house/shipped_config.h"
#ifdef BN_HAVE_SCENE_LOADER
#include "src/scene/scene_loader.h"
#endif

namespace bn {
namespace {

namespace fs = std::filesystem;

const GeneratedHouse& House() {
  static const GeneratedHouse* house = [] {
    Result<GeneratedHouse> h = GenerateHouse(testing::ShippedHouseConfig(), 2025, 1);
    if (!h.ok()) {
      ADD_FAILURE() << h.status().ToString();
      return new GeneratedHouse();
    }
    return new GeneratedHouse(std::move(h).value());
  }();
  return *house;
}

std::string TmpDir(const std::string& name) {
  // Per process: ctest runs this binary's tests as parallel processes.
  const fs::path p = fs::path(BN_TEST_TMP) / "house" / std::to_string(getpid()) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// Writes the house once per process into <tmp>/house/files/<id>/.
std::string WrittenSceneDir() {
  static const std::string dir = [] {
    const std::string d = TmpDir("files") + "/" + House().id;
    const Status s = WriteHouseFiles(House(), d, House().id);
    if (!s.ok()) ADD_FAILURE() << s.ToString();
    return d;
  }();
  return dir;
}

std::string PathOf(const std::string& suffix) { return WrittenSceneDir() + "/" + House().id + suffix; }

TEST(HouseFiles, AllFilesWritten) {
  for (const char* s : {".glb", ".semantic.glb", ".semantic.txt", ".rooms.json"}) {
    EXPECT_TRUE(fs::exists(PathOf(s))) << s;
    EXPECT_GT(fs::file_size(PathOf(s)), 0u) << s;
  }
}

TEST(HouseFiles, SameSeedSameBytes) {
  const std::string other = TmpDir("files_again");
  ASSERT_TRUE(WriteHouseFiles(House(), other, House().id).ok());
  // A freshly generated house from the same seed, too.
  Result<HouseConfig> c = LoadHouseConfig(std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml");
  ASSERT_TRUE(c.ok());
  Result<GeneratedHouse> again = GenerateHouse(*c, 2025, 1);
  ASSERT_TRUE(again.ok());
  const std::string third = TmpDir("files_regenerated");
  ASSERT_TRUE(WriteHouseFiles(*again, third, again->id).ok());
  for (const char* s : {".glb", ".semantic.glb", ".semantic.txt", ".rooms.json"}) {
    const std::string a = testing::ReadFileBytes(PathOf(s));
    EXPECT_EQ(a, testing::ReadFileBytes(other + "/" + House().id + s)) << s;
    EXPECT_EQ(a, testing::ReadFileBytes(third + "/" + House().id + s)) << s;
  }
  // Another seed gives other bytes.
  Result<GeneratedHouse> different = GenerateHouse(*c, 2026, 1);
  ASSERT_TRUE(different.ok());
  const std::string fourth = TmpDir("files_other_seed");
  ASSERT_TRUE(WriteHouseFiles(*different, fourth, different->id).ok());
  EXPECT_NE(testing::ReadFileBytes(PathOf(".glb")), testing::ReadFileBytes(fourth + "/" + different->id + ".glb"));
}

TEST(HouseFiles, RenderGlbMatchesMesh) {
  const SceneMesh& m = House().mesh;
  testing::ParsedGlb g;
  testing::ParseGlb(testing::ReadFileBytes(PathOf(".glb")), &g);
  ASSERT_TRUE(g.ok);
  // Generated meshes never share a vertex between colours, so vertices and indices are kept as they are.
  ASSERT_EQ(g.positions.size(), 3 * m.vertices.size());
  ASSERT_EQ(g.indices, m.indices);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    ASSERT_FLOAT_EQ(g.positions[3 * v], m.vertices[v].x);
    ASSERT_FLOAT_EQ(g.positions[3 * v + 1], -m.vertices[v].z);
    ASSERT_FLOAT_EQ(g.positions[3 * v + 2], m.vertices[v].y);
  }
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const uint32_t v = m.indices[3 * t];
    ASSERT_EQ(g.colors[4 * v], m.triangle_color[t][0]);
    ASSERT_EQ(g.colors[4 * v + 1], m.triangle_color[t][1]);
    ASSERT_EQ(g.colors[4 * v + 2], m.triangle_color[t][2]);
  }
  EXPECT_EQ(g.json["asset"]["generator"], std::string("batchnav ") + kHouseGeneratorVersion);
}

// semantic.txt entries keyed by colour.
std::map<uint32_t, std::pair<int, std::string>> ReadSemanticTxt(const std::string& path, int* lines) {
  std::istringstream in(testing::ReadFileBytes(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "HM3D Semantic Annotations");
  std::map<uint32_t, std::pair<int, std::string>> out;
  *lines = 0;
  while (std::getline(in, line)) {
    ++*lines;
    // <id>,<RRGGBB>,"<category>",<region>
    const size_t c1 = line.find(','), q1 = line.find('"'), q2 = line.rfind('"');
    EXPECT_NE(c1, std::string::npos);
    EXPECT_EQ(line[c1 + 7], ',') << line;
    const int id = std::stoi(line.substr(0, c1));
    const uint32_t color = static_cast<uint32_t>(std::stoul(line.substr(c1 + 1, 6), nullptr, 16));
    EXPECT_EQ(line.substr(c1 + 1, 6).find_first_not_of("0123456789ABCDEF"), std::string::npos) << line;
    const std::string category = line.substr(q1 + 1, q2 - q1 - 1);
    EXPECT_EQ(line[q2 + 1], ',');
    EXPECT_GE(std::stoi(line.substr(q2 + 2)), 0);
    EXPECT_TRUE(out.emplace(color, std::make_pair(id, category)).second) << "colour repeated: " << line;
  }
  return out;
}

TEST(HouseFiles, SemanticTxtAndGlbAgree) {
  const SceneMesh& m = House().mesh;
  int lines = 0;
  const auto table = ReadSemanticTxt(PathOf(".semantic.txt"), &lines);
  EXPECT_EQ(lines, static_cast<int>(m.objects.size()));
  EXPECT_EQ(table.size(), m.objects.size());
  testing::ParsedGlb g;
  testing::ParseGlb(testing::ReadFileBytes(PathOf(".semantic.glb")), &g);
  ASSERT_TRUE(g.ok);
  // Same triangles, same order, as the render glb.
  testing::ParsedGlb render;
  testing::ParseGlb(testing::ReadFileBytes(PathOf(".glb")), &render);
  ASSERT_EQ(g.indices, render.indices);
  ASSERT_EQ(g.positions, render.positions);
  // Render colours are linear floats (glTF), semantic colours raw bytes (an id table lookup).
  EXPECT_TRUE(render.colors_linear);
  EXPECT_FALSE(g.colors_linear);
  // Every triangle's vertex colours are one table colour, naming the triangle's own object.
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    uint32_t colors[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = g.indices[3 * t + k];
      colors[k] = (uint32_t{g.colors[4 * v]} << 16) | (uint32_t{g.colors[4 * v + 1]} << 8) | g.colors[4 * v + 2];
    }
    ASSERT_EQ(colors[0], colors[1]);
    ASSERT_EQ(colors[0], colors[2]);
    auto it = table.find(colors[0]);
    ASSERT_NE(it, table.end()) << "triangle " << t << " colour not in semantic.txt";
    ASSERT_EQ(it->second.first, m.triangle_object[t]);
    ASSERT_EQ(it->second.second, m.FindObject(m.triangle_object[t])->category);
  }
}

TEST(HouseFiles, RoomsJsonParses) {
  const nlohmann::json j = nlohmann::json::parse(testing::ReadFileBytes(PathOf(".rooms.json")), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["scene_id"], House().id);
  EXPECT_EQ(j["rooms"].size(), House().rooms.size());
  EXPECT_EQ(j["doors"].size(), House().doors.size());
  EXPECT_EQ(j["rooms"][0]["type"], House().rooms[0].type);
}

TEST(HouseFiles, DatasetReadmeSaysSynthetic) {
  const std::string dir = TmpDir("dataset");
  SyntheticDatasetInfo info;
  info.seed = 2025;
  info.config_path = "configs/house_rooms.yaml";
  info.scene_ids = {House().id};
  info.episodes_per_scene = 100;
  ASSERT_TRUE(WriteSyntheticDatasetReadme(dir, info).ok());
  const std::string text = testing::ReadFileBytes(dir + "/README.md");
  EXPECT_NE(text.find("This data is synthetic"), std::string::npos);
  EXPECT_NE(text.find(kHouseGeneratorVersion), std::string::npos);
  EXPECT_NE(text.find("seed: 2025"), std::string::npos);
  EXPECT_NE(text.find(House().id), std::string::npos);
  EXPECT_NE(text.find("episodes per scene: 100"), std::string::npos);
}

TEST(HouseFiles, UnwritableDirectoryNamesIt) {
  const Status s = WriteHouseFiles(House(), "/proc/nonexistent/scene", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/proc/nonexistent"), std::string::npos) << s.message();
}

TEST(HouseFiles, AssimpInfoReadsGlb) {
  if (!fs::exists("/usr/bin/assimp")) GTEST_SKIP() << "assimp command-line tool not installed";
  for (const char* s : {".glb", ".semantic.glb"}) {
    const std::string log = WrittenSceneDir() + "/assimp_info" + std::string(s) + ".txt";
    const std::string cmd = "/usr/bin/assimp info '" + PathOf(s) + "' > '" + log + "' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << testing::ReadFileBytes(log);
    const std::string out = testing::ReadFileBytes(log);
    // assimp reports the face count; it must equal ours.
    EXPECT_NE(out.find(std::to_string(House().mesh.NumTriangles())), std::string::npos) << out;
  }
}

#ifdef BN_HAVE_SCENE_LOADER
TEST(HouseFiles, LoadSceneRoundTrip) {
  Result<SceneMesh> loaded = LoadScene(PathOf(".glb"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const SceneMesh& m = House().mesh;
  ASSERT_EQ(loaded->NumTriangles(), m.NumTriangles());
  EXPECT_NEAR(loaded->bounds.min.x, m.bounds.min.x, 1e-4f);
  EXPECT_NEAR(loaded->bounds.min.y, m.bounds.min.y, 1e-4f);
  EXPECT_NEAR(loaded->bounds.min.z, m.bounds.min.z, 1e-4f);
  EXPECT_NEAR(loaded->bounds.max.x, m.bounds.max.x, 1e-4f);
  EXPECT_NEAR(loaded->bounds.max.y, m.bounds.max.y, 1e-4f);
  EXPECT_NEAR(loaded->bounds.max.z, m.bounds.max.z, 1e-4f);
  ASSERT_EQ(loaded->triangle_object.size(), m.triangle_object.size());
  EXPECT_EQ(loaded->triangle_object, m.triangle_object);
  ASSERT_EQ(loaded->objects.size(), m.objects.size());
  for (size_t i = 0; i < m.objects.size(); ++i) {
    EXPECT_EQ(loaded->objects[i].id, m.objects[i].id);
    EXPECT_EQ(loaded->objects[i].category, m.objects[i].category);
    EXPECT_EQ(loaded->objects[i].region_id, m.objects[i].region_id);
  }
  // Render colours come back as written (vertex colours, sRGB bytes).
  ASSERT_EQ(loaded->triangle_color.size(), m.triangle_color.size());
  size_t same = 0;
  for (size_t t = 0; t < m.NumTriangles(); ++t) same += loaded->triangle_color[t] == m.triangle_color[t];
  EXPECT_EQ(same, m.NumTriangles());
}
#endif

}  // namespace
}  // namespace bn
