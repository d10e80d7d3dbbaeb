// `batchnav scene-info` end to end: output on real scenes, and a non-zero exit naming the file on bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/common/run_command.h"
#include "tests/scene/glb_fixture.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

const std::string kScenes = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/scenes/";

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

RunResult RunSceneInfo(const std::string& args) {
  const std::string cmd = std::string(BN_BATCHNAV_EXE) + " scene-info " + args + " 2>&1";
  const testing::CommandResult c = testing::RunCommand(cmd);
  return RunResult{c.exit_code, c.out};
}

// Every one of `parts` is in the command's output (shown whole when one is not).
void ExpectOutputHas(const RunResult& r, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(r.output.find(part), std::string::npos) << "no '" << part << "' in:\n" << r.output;
  }
}

TEST(SceneInfoCliTest, PrintsCountsForSimpleRoom) {
  RunResult r = RunSceneInfo(kScenes + "simple_room.glb");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ExpectOutputHas(r, {"triangles:  84\n", "vertices:   190\n", "semantics:  none", "load time:"});
}

TEST(SceneInfoCliTest, JsonListsCategories) {
  const std::string dir = testing::TmpDir("cli_json");
  std::ofstream(dir + "/legs.yaml") << "- pattern: '^Cube\\.00[3-6]$'\n  category: leg\n"
                                       "- pattern: '^Cube\\.002$'\n  category: table_top\n";
  RunResult r = RunSceneInfo(kScenes + "simple_room.glb --json --semantics " + dir + "/legs.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["triangles"], 84);
  EXPECT_EQ(j["objects"], 5);
  EXPECT_EQ(j["categories"]["leg"], 4);
  EXPECT_EQ(j["categories"]["table_top"], 1);
  EXPECT_EQ(j["semantics"]["format"], "yaml");
  EXPECT_NEAR(j["bounds"]["min"][1].get<double>(), -0.061382, 1e-4);
  EXPECT_GE(j["load_ms"].get<double>(), 0.0);
}

TEST(SceneInfoCliTest, StageConfigUpAxis) {
  RunResult r = RunSceneInfo(kScenes + "stage_floor1.glb --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["triangles"], 2048);
  EXPECT_NEAR(j["bounds"]["max"][1].get<double>(), 2 * 1.077979, 1e-3);
}

TEST(SceneInfoCliTest, ANavmeshThatCannotBeBuiltStillPrintsTheReport) {
  // stage_floor1 forced z-up lies on its side: no navigable area. The report still says why, then the exit is 2.
  RunResult r = RunSceneInfo(kScenes + "stage_floor1.glb --up z --navmesh");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  ExpectOutputHas(r, {"triangles:  2048\n", "up axis:    z", "navmesh:    none\n", "no navigable area", "--up y"});
  RunResult j = RunSceneInfo(kScenes + "stage_floor1.glb --up z --navmesh --json");
  EXPECT_EQ(j.exit_code, 2) << j.output;
  auto json = nlohmann::json::parse(j.output);
  EXPECT_EQ(json["triangles"], 2048);
  EXPECT_NE(json["navmesh"]["error"].get<std::string>().find("no navigable area"), std::string::npos) << j.output;
}

TEST(SceneInfoCliTest, MissingFileExitsNonZero) {
  const std::string path = testing::TmpDir("cli_missing") + "/absent.glb";
  RunResult r = RunSceneInfo(path);
  EXPECT_NE(r.exit_code, 0);
  ExpectOutputHas(r, {path});
}

TEST(SceneInfoCliTest, CorruptMeshExitsNonZero) {
  const std::string dir = testing::TmpDir("cli_corrupt");
  std::ofstream(dir + "/bad.glb", std::ios::binary) << "glTF\x02garbage garbage garbage";
  RunResult r = RunSceneInfo(dir + "/bad.glb");
  EXPECT_NE(r.exit_code, 0);
  ExpectOutputHas(r, {dir + "/bad.glb"});
}

// An HM3D-style scene in `dir`: one box as r.glb, its semantic twin r.semantic.glb painted `colour`, and `txt` as
// r.semantic.txt.
void WriteOneBoxHm3dScene(const std::string& dir, std::array<uint8_t, 3> colour, const std::string& txt) {
  testing::GlbScene s;
  s.meshes = {{testing::Box({0, 0, 0}, {1, 1, 1})}};
  s.nodes = {{"box", 0}};
  s.roots = {0};
  testing::WriteGlb(dir + "/r.glb", s);
  s.meshes = {{testing::Box({0, 0, 0}, {1, 1, 1}, colour, true)}};
  testing::WriteGlb(dir + "/r.semantic.glb", s);
  std::ofstream(dir + "/r.semantic.txt") << txt;
}

TEST(SceneInfoCliTest, BadSemanticTxtLineExitsNonZero) {
  const std::string dir = testing::TmpDir("cli_txt");
  WriteOneBoxHm3dScene(dir, {255, 0, 0}, "HM3D Semantic Annotations\n1,FF0000,\"chair\",0\nnot a record\n");
  RunResult r = RunSceneInfo(dir + "/r.glb");
  EXPECT_NE(r.exit_code, 0);
  ExpectOutputHas(r, {dir + "/r.semantic.txt:3:"});
}

TEST(SceneInfoCliTest, ColourMissingFromTableExitsNonZero) {
  const std::string dir = testing::TmpDir("cli_colour");
  WriteOneBoxHm3dScene(dir, {0, 0, 255}, "HM3D Semantic Annotations\n1,FF0000,\"chair\",0\n");
  RunResult r = RunSceneInfo(dir + "/r.glb");
  EXPECT_NE(r.exit_code, 0);
  ExpectOutputHas(r, {dir + "/r.semantic.glb", "#0000FF"});
}

TEST(SceneInfoCliTest, InvalidRegexExitsNonZero) {
  const std::string dir = testing::TmpDir("cli_regex");
  std::ofstream(dir + "/m.yaml") << "- pattern: '(unclosed'\n  category: chair\n";
  RunResult r = RunSceneInfo(kScenes + "simple_room.glb --semantics " + dir + "/m.yaml");
  EXPECT_NE(r.exit_code, 0);
  ExpectOutputHas(r, {dir + "/m.yaml", "entry 1"});
}

}  // namespace
}  // namespace bn
