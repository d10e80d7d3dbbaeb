// The command line of the bring-your-own-building path: gen-episodes' per-category report, exit codes and the
// eval command it prints (run from another folder), and scene-info's orientation, patterns, islands, storeys.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/common/building_scenes.h"
#include "tests/common/run_command.h"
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
  const testing::CommandResult c = testing::RunCommand(full);
  CliRun r;
  r.exit_code = c.exit_code;
  r.out = c.out;
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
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
  CliRun e = Shell(Exe() + " " + command +
                       " --set policy.name=oracle --set camera.width=64 --set camera.height=48 --quiet --out '" +
                       results + "'",
                   "/");
  ASSERT_EQ(e.exit_code, 0) << command << "\n" << e.out << e.err;
  EXPECT_EQ(testing::ReadLines(results + "/episodes.jsonl").size(), 6u);

  // --strict: the sofa category fell short.
  CliRun strict = Shell(
      Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "gen-strict")) + " --categories chair,sofa --strict", h.dir);
  EXPECT_NE(strict.exit_code, 0);
  EXPECT_NE(strict.err.find("--strict"), std::string::npos) << strict.err;
}

TEST(EvalCli, UpAndScaleFlagsOverrideTheScenesOrientation) {
  // A dataset of y-up scenes without batchnav's record or a stage config: eval reads them z-up (Habitat's rule)
  // unless told --up y.
  const House h = WriteHouse("eval-up");
  const std::string out = testing::ScratchDir("scene_cli", "eval-up-out");
  CliRun gen = Shell(Exe() + GenArgs(h, out) + " --categories chair", h.dir);
  ASSERT_EQ(gen.exit_code, 0) << gen.out << gen.err;
  fs::remove(out + "/episodes/val/val.scenes.yaml");
  fs::remove(out + "/scenes/house/house.stage_config.json");
  const std::string eval = Exe() + " eval --config '" + BN_SOURCE_DIR + "/configs/oracle.yaml' --set dataset.path='" +
                           out +
                           "' --set scene.remove=[^Door] --set camera.width=64 --set camera.height=48 --quiet --out ";
  const std::string wrong_dir = testing::ScratchDir("scene_cli", "eval-up-z");
  CliRun wrong = Shell(eval + "'" + wrong_dir + "'", "/");
  EXPECT_NE(wrong.err.find("--up y (scene.up: y)"), std::string::npos) << wrong.out << wrong.err;
  const auto wrong_summary = nlohmann::json::parse(ReadText(wrong_dir + "/summary.json"), nullptr, false);
  // Read z-up, the episodes fail or are error rows (then no episode has a metric: success_rate is null).
  const nlohmann::json wrong_sr = wrong_summary.is_object() ? wrong_summary["success_rate"] : nlohmann::json();
  EXPECT_TRUE(wrong_sr.is_null() || wrong_sr.get<double>() < 1.0) << wrong.out << wrong.err;
  const std::string right_dir = testing::ScratchDir("scene_cli", "eval-up-y");
  CliRun right = Shell(eval + "'" + right_dir + "' --up y --scale 1", "/");
  ASSERT_EQ(right.exit_code, 0) << right.out << right.err;
  EXPECT_EQ(right.err.find("--up y (scene.up: y)"), std::string::npos) << right.err;
  const auto summary = nlohmann::json::parse(ReadText(right_dir + "/summary.json"), nullptr, false);
  EXPECT_EQ(summary.value("success_rate", 0.0), 1.0) << right.out << right.err;
  EXPECT_NE(Shell(eval + "'" + right_dir + "-x' --up x", "/").exit_code, 0);
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(GenEpisodesCli, OneLogLinePerNavmeshBuildSayingWhy) {
  const House h = WriteHouse("log");
  const std::string cache = testing::ScratchDir("scene_cli", "log-cache");
  const std::string flags = " --categories chair --cache-dir '" + cache + "'";
  CliRun first = Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "log-out1")) + flags, h.dir);
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_EQ(Count(first.err, "navmesh: built "), 1u) << first.err;
  EXPECT_NE(first.err.find("no navmesh beside the scene"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("cached as " + cache + "/navmesh/"), std::string::npos) << first.err;
  // The same scene and settings again: the cache entry, no build and no line.
  CliRun second = Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "log-out2")) + flags, h.dir);
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  EXPECT_EQ(Count(second.err, "navmesh: built "), 0u) << second.err;
  // Other settings: one rebuild.
  const std::string settings = h.dir + "/nav.yaml";
  std::ofstream(settings) << "agent_radius_m: 0.15\n";
  CliRun third = Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "log-out3")) + flags +
                           " --navmesh-settings '" + settings + "'",
                       h.dir);
  ASSERT_EQ(third.exit_code, 0) << third.out << third.err;
  EXPECT_EQ(Count(third.err, "navmesh: built "), 1u) << third.err;
}

TEST(GenEpisodesCli, NoEpisodeAtAllIsAnErrorNamingTheRule) {
  const House h = WriteHouse("none");
  CliRun r =
      Shell(Exe() + GenArgs(h, testing::ScratchDir("scene_cli", "none-out")) + " --categories chair --min-geodesic 40",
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
