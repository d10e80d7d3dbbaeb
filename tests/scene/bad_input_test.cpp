// Bad input: each case gives a clear error naming the file (and the line or entry), never a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "src/scene/ply_reader.h"
#include "src/scene/scene_loader.h"
#include "src/scene/semantic_formats.h"
#include "tests/common/error_cases.h"
#include "tests/scene/glb_fixture.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

using testing::Box;
using testing::TmpDir;

const std::string kScenes = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/scenes/";

#define EXPECT_ERROR(result, want_code, ...)                                        \
  do {                                                                              \
    ASSERT_FALSE((result).ok());                                                    \
    EXPECT_EQ((result).status().code(), want_code) << (result).status().ToString(); \
    for (const std::string& part : std::vector<std::string>{__VA_ARGS__}) {         \
      EXPECT_NE((result).status().message().find(part), std::string::npos)          \
          << "'" << part << "' not in: " << (result).status().message();            \
    }                                                                               \
  } while (0)

// A two-box room whose semantic twin is painted with the given colours.
void WriteHm3dRoom(const std::string& dir, std::array<uint8_t, 3> a, std::array<uint8_t, 3> b, const std::string& txt) {
  testing::GlbScene render, sem;
  render.meshes = {{Box({0, 0, 0}, {1, 1, 1})}, {Box({2, 0, 0}, {3, 1, 1})}};
  render.nodes = {{"a", 0}, {"b", 1}};
  render.roots = {0, 1};
  sem = render;
  sem.meshes = {{Box({0, 0, 0}, {1, 1, 1}, a, true)}, {Box({2, 0, 0}, {3, 1, 1}, b, true)}};
  testing::WriteGlb(dir + "/room.glb", render);
  testing::WriteGlb(dir + "/room.semantic.glb", sem);
  std::ofstream(dir + "/room.semantic.txt") << txt;
}

TEST(SceneBadInputTest, MissingFile) {
  const std::string path = TmpDir("bad_missing") + "/nope.glb";
  auto r = LoadScene(path);
  EXPECT_ERROR(r, StatusCode::kNotFound, path, "not found");
}

TEST(SceneBadInputTest, TruncatedGlb) {
  const std::string dir = TmpDir("bad_truncated");
  std::ifstream in(kScenes + "simple_room.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4000u);
  std::ofstream(dir + "/cut.glb", std::ios::binary) << bytes.substr(0, 4000);
  auto r = LoadScene(dir + "/cut.glb");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/cut.glb", "truncated");
}

TEST(SceneBadInputTest, SemanticTxtLineDoesNotParse) {
  const std::string dir = TmpDir("bad_txt_line");
  WriteHm3dRoom(dir, {255, 0, 0}, {0, 255, 0}, "HM3D Semantic Annotations\n1,FF0000,\"chair\",0\n2,00FF00,sofa,0\n");
  auto r = LoadScene(dir + "/room.glb");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/room.semantic.txt:3:", "quoted");
}

TEST(SceneBadInputTest, SemanticMeshColourMissingFromTable) {
  const std::string dir = TmpDir("bad_colour");
  WriteHm3dRoom(dir, {255, 0, 0}, {0, 0, 255}, "HM3D Semantic Annotations\n1,FF0000,\"chair\",0\n");
  auto r = LoadScene(dir + "/room.glb");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/room.semantic.glb", "#0000FF", dir + "/room.semantic.txt",
               "triangle 12");
}

TEST(SceneBadInputTest, SemanticMeshMissingForExplicitTxt) {
  const std::string dir = TmpDir("bad_no_semantic_glb");
  std::ofstream(dir + "/x.semantic.txt") << "HM3D Semantic Annotations\n";
  SceneLoadOptions opt;
  opt.semantics_path = dir + "/x.semantic.txt";
  auto r = LoadScene(kScenes + "plane.glb", opt);
  EXPECT_ERROR(r, StatusCode::kNotFound, dir + "/x.semantic.glb");
}

TEST(SceneBadInputTest, Mp3dObjectIdMissingFromHouse) {
  const std::string dir = TmpDir("bad_mp3d_id");
  std::ofstream(dir + "/m.house") << "ASCII 1.1\nC 0 3 chair 3 chair 0 0 0 0 0\nO 0 1 0 0 0 0\n";
  std::ofstream out(dir + "/m_semantic.ply", std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nproperty int object_id\n"
         "end_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  out.write(reinterpret_cast<const char*>(v), sizeof(v));
  const uint8_t n = 3;
  const int32_t face[4] = {0, 1, 2, 42};
  out.write(reinterpret_cast<const char*>(&n), 1);
  out.write(reinterpret_cast<const char*>(face), sizeof(face));
  out.close();
  auto r = LoadScene(dir + "/m_semantic.ply");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/m_semantic.ply", "object_id 42", dir + "/m.house");
}

TEST(SceneBadInputTest, TruncatedPly) {
  const std::string dir = TmpDir("bad_ply");
  std::ofstream out(dir + "/t_semantic.ply", std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[5] = {0, 0, 0, 1, 0};  // 2 floats short
  out.write(reinterpret_cast<const char*>(v), sizeof(v));
  out.close();
  auto r = ReadPly(dir + "/t_semantic.ply");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/t_semantic.ply", "vertex 1 of 3");
}

TEST(SceneBadInputTest, YamlMapInvalidRegex) {
  const std::string dir = TmpDir("bad_regex");
  std::ofstream(dir + "/map.yaml")
      << "- pattern: '^Chair'\n  category: chair\n- pattern: 'Table[('\n  category: table\n";
  SceneLoadOptions opt;
  opt.semantics_path = dir + "/map.yaml";
  auto r = LoadScene(kScenes + "simple_room.glb", opt);
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/map.yaml:3:", "entry 2", "invalid regex", "Table[(");
}

// Found by fuzz_semantic_yaml: with the default backtracking executor, "^G***...$" over a near-miss name took more
// than 20 s (exponential in the name's length). Name patterns run on the breadth-first executor now.
TEST(SceneBadInputTest, YamlMapPatternsThatBacktrackExponentiallyStillMatchQuickly) {
  auto rules = ParseSemanticMapYamlText(
      "- pattern: '^G****************************$'\n  category: chair\n"
      "- pattern: '^(a+)+b'\n  category: table\n"
      "- pattern: '(x|x)*y'\n  category: sofa\n",
      "slow.yaml");
  ASSERT_TRUE(rules.ok()) << rules.status().ToString();
  const std::string near_miss_g(std::string(60, 'G') + "!");
  const std::string near_miss_a(std::string(60, 'a') + "!");
  const std::string near_miss_x(std::string(60, 'x'));
  EXPECT_EQ(FirstMatchingRule(*rules, near_miss_g), -1);
  EXPECT_EQ(FirstMatchingRule(*rules, near_miss_a), -1);
  EXPECT_EQ(FirstMatchingRule(*rules, near_miss_x), -1);
  EXPECT_EQ(FirstMatchingRule(*rules, std::string(60, 'G')), 0);
  EXPECT_EQ(FirstMatchingRule(*rules, std::string(60, 'a') + "b"), 1);
  EXPECT_EQ(FirstMatchingRule(*rules, near_miss_x + "y"), 2);
}

TEST(SceneBadInputTest, YamlMapBackReferenceIsRefusedByName) {
  auto r = ParseSemanticMapYamlText("- pattern: '(ab)\\1'\n  category: chair\n", "br.yaml");
  EXPECT_ERROR(r, StatusCode::kParseError, "br.yaml", "entry 1", "invalid regex", "back-references");
}

// One file that must not parse: its name and bytes (written to a fresh folder named after the case), the reader,
// where in the file the error must point (appended to its path: ":3:" is line 3), and what else it names.
struct BadFile {
  std::string name;
  std::string file;
  std::string bytes;
  std::function<Status(const std::string& path)> read;
  std::string at;
  std::vector<std::string> message_has;
};

void PrintTo(const BadFile& c, std::ostream* os) { *os << c.name; }

Status ReadHm3dTxt(const std::string& path) { return ParseHm3dSemanticTxt(path).status(); }
Status ReadPlyFile(const std::string& path) { return ReadPly(path).status(); }
Status ReadHouse(const std::string& path) { return ParseHouseFile(path).status(); }
Status ReadYamlMap(const std::string& path) { return ParseSemanticMapYaml(path).status(); }
Status ReadScene(const std::string& path) { return LoadScene(path).status(); }

std::string Garbage() {
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk.push_back(static_cast<char>((i * 7919 + 13) % 251));
  return junk;
}

const char kAsciiPlyHeader[] =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

const BadFile kBadFiles[] = {
    {"GarbageBytes", "junk.glb", Garbage(), ReadScene, "", {}},
    {"SemanticTxtBadColour",
     "x.semantic.txt",
     "HM3D Semantic Annotations\n1,FF00G0,\"chair\",0\n",
     ReadHm3dTxt,
     ":2:",
     {"FF00G0"}},
    {"SemanticTxtWithoutHeader",
     "x.semantic.txt",
     "1,FF0000,\"chair\",0\n",
     ReadHm3dTxt,
     ":1:",
     {"HM3D Semantic Annotations"}},
    {"SemanticTxtDuplicateId",
     "x.semantic.txt",
     "HM3D Semantic Annotations\n1,FF0000,\"a\",0\n1,00FF00,\"b\",0\n",
     ReadHm3dTxt,
     ":3:",
     {"line 2"}},
    {"PlyFaceIndexOutOfRange",
     "a.ply",
     std::string(kAsciiPlyHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
     ReadPlyFile,
     "",
     {"face 0", "vertex index 7"}},
    {"HouseRecordDoesNotParse",
     "h.house",
     "ASCII 1.1\nC 0 3 chair 3 chair\nO 0 x 0 0 0 0\n",
     ReadHouse,
     ":3:",
     {"O record"}},
    {"HouseObjectWithUnknownCategory",
     "h.house",
     "ASCII 1.1\nC 0 3 chair 3 chair\nO 0 1 5 0 0 0\n",
     ReadHouse,
     ":3:",
     {"category index 5"}},
    {"YamlMapUnknownKey", "map.yaml", "- pattern: x\n  categroy: chair\n", ReadYamlMap, "", {"entry 1", "categroy"}},
    {"YamlMapSyntaxError", "map.yaml", "- pattern: [x\n  category: chair\n", ReadYamlMap, "", {}},
};

class SceneBadFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(SceneBadFile, IsAParseErrorNamingTheFile) {
  const BadFile& c = GetParam();
  const std::string path = TmpDir(c.name) + "/" + c.file;
  std::ofstream(path, std::ios::binary) << c.bytes;
  const Status status = c.read(path);
  std::vector<std::string> parts = {path + c.at};
  parts.insert(parts.end(), c.message_has.begin(), c.message_has.end());
  testing::ExpectErrorHas(status, parts);
  EXPECT_EQ(status.code(), StatusCode::kParseError) << status.ToString();
}

INSTANTIATE_TEST_SUITE_P(SceneBadInputTest, SceneBadFile, ::testing::ValuesIn(kBadFiles), testing::CaseName<BadFile>);

TEST(SceneBadInputTest, StageConfigNotJson) {
  const std::string dir = TmpDir("bad_stage_config");
  std::filesystem::copy_file(kScenes + "plane.glb", dir + "/plane.glb");
  std::ofstream(dir + "/plane.stage_config.json") << "{\"up\": [0, 1,}";
  auto r = LoadScene(dir + "/plane.glb");
  EXPECT_ERROR(r, StatusCode::kParseError, dir + "/plane.stage_config.json");
}

TEST(SceneBadInputTest, UnknownSemanticsExtension) {
  SceneLoadOptions opt;
  opt.semantics_path = kScenes + "simple_room.stage_config.json";
  auto r = LoadScene(kScenes + "simple_room.glb", opt);
  EXPECT_ERROR(r, StatusCode::kInvalidArgument, "simple_room.stage_config.json", "semantics format");
}

}  // namespace
}  // namespace bn
