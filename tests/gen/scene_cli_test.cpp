// The command line of the bring-your-own-building path: gen-episodes' per-category report, exit codes and the
// eval command it prints (run from another folder), and scene-info's orientation, patterns, islands, storeys.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/common/building_scenes.h"
#include "tests/common/test_datasets.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs `command` in `cwd` (sh -c), capturing stdout and stderr separately.
CliRun Shell(const std::string& command, const std::string& cwd) {
  const std::string err_file = testing::ScratchDir("scene_cli", "stderr") + "/err.txt";
  const std::string full = "cd '" + cwd + "' && " + command + " 2>'" + err_file + "'";
  CliRun r;
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

std::string Exe() { return std::string("'") + BN_BATCHNAV_EXE + "'"; }

struct House {
  std::string dir, scene, map;
};

House WriteHouse(const std::string& name) {
  House h;
  h.dir = testing::ScratchDir("scene_cli", name);
  h.scene = h.dir + "/house.glb";
  h.map = h.dir + "/map.yaml";
  const testing::Building b = testing::TwoRoomHouse();
  EXPECT_TRUE(b.WriteGlb(h.scene, true).ok());
  b.WriteSemanticsMap(h.map);
  return h;
}

std::string GenArgs(const House& h, const std::string& out) {
  return " gen-episodes --scene '" + h.scene + "' --semantics '" + h.map + "' --out '" + out +
         "' --episodes 6 --seed 1 --up y --remove '^Door'";
}

TEST(GenEpisodesCli, ReportsEachCategoryAndPrintsAnEvalCommandThatWorksAnywhere) {
  const House h = WriteHouse("gen");
  const std::string out = testing::ScratchDir("scene_cli", "gen-out");
  CliRun r = Shell(Exe() + GenArgs(h, out) + " --categories chair,plant,sofa,bed", h.dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("gen-episodes: chair: 3 episodes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gen-episodes: plant: 3 episodes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gen-episodes: sofa: 1 object, none with a view point"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gen-episodes: bed: no object in the scene"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("sofa: 1 object"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out + "/episodes/val/val.report.txt"));

  // The printed command, run from the file system root with a quick policy and camera.
  const std::string marker = "evaluate with:\n  batchnav ";
  const size_t at = r.out.find(marker);
  ASSERT_NE(at, std::string::npos) << r.out;
  std::string command = r.out.substr(at + marker.size());
  command = command.substr(0, command.find('\n'));
  const std::string results = testing::ScratchDir("scene_cli", "eval-out");
  CliRun e = Shell(Exe() + " " + command + " --set policy.name=oracle --set camera.width=64 --set camera.height=48 --quiet --out '" +
                    results + "'",
                "/");
  ASSERT_EQ(e.exit_code, 0) << command << "\n" << e.out << e.err;
  EXPECT_EQ(testing::ReadLines(results + "/episodes.jsonl").size(), 6u);

  // --strict: the sofa category fell short.
  CliRun strict = Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "gen-strict")) + " --categories chair,sofa --strict",
                     h.dir);
  EXPECT_NE(strict.exit_code, 0);
  EXPECT_NE(strict.err.find("--strict"), std::string::npos) << strict.err;
}

TEST(GenEpisodesCli, NoEpisodeAtAllIsAnErrorNamingTheRule) {
  const House h = WriteHouse("none");
  CliRun r = Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "none-out")) + " --categories chair --min-geodesic 40",
                h.dir);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("nearer than 40 m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--min-geodesic"), std::string::npos) << r.err;
}

TEST(SceneInfoCli, UpAxisScalePatternsIslandsAndStoreys) {
  const House h = WriteHouse("info");
  CliRun r = Shell(Exe() + " scene-info '" + h.scene + "' --semantics '" + h.map +
                    "' --up y --remove '^Door' --remove '^Nothing' --non-walkable Terrain --navmesh",
                h.dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("up axis:    y (override (--up / scene.up))"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unit scale: 1 m per unit (default)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'^Door'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 nodes, 0 objects, 0 triangles  (matches nothing)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("scene.remove pattern '^Nothing' matches no node name or object category"), std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("island 0:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("storeys:    1 storey: floor y"), std::string::npos) << r.out;

  CliRun j = Shell(Exe() + " scene-info '" + h.scene + "' --json", h.dir);
  ASSERT_EQ(j.exit_code, 0) << j.out << j.err;
  auto info = nlohmann::json::parse(j.out);
  EXPECT_EQ(info["up"]["axis"], "z");
  EXPECT_EQ(info["up"]["suggested"], "y");
  EXPECT_EQ(info["scale"]["source"], "default");
  EXPECT_GE(info["nodes"].get<int>(), 19);
  EXPECT_FALSE(info["warnings"].empty());
}

}  // namespace
}  // namespace bn
