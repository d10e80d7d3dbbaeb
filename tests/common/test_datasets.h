#pragma once
// Per-process scratch folders and small generated house datasets shared by the test binaries. ctest runs tests as
// separate processes in parallel, so a dataset is generated into a private folder and renamed into place: whoever
// renames first wins and everyone else uses that copy (never a half-written one).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "src/gen/house_dataset.h"

namespace bn::testing {

// <BN_TEST_TMP>/<area>/<pid>/<name>, empty. Per process: ctest runs the tests of one binary as parallel
// processes.
inline std::string ScratchDir(const std::string& area, const std::string& name) {
  const std::string dir = std::string(BN_TEST_TMP) + "/" + area + "/" + std::to_string(getpid()) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A cached dataset is stale when another build of the generator made it (a rebuilt generator may write other
// files, and a test must not pass on data an older build made): each carries the build time of the generator
// library in a stamp file.
inline std::string GeneratorBuildStamp() {
  std::error_code ec;
  const auto built = std::filesystem::last_write_time(std::string(BN_BINARY_DIR) + "/lib/libbatchnav_gen.a", ec);
  return ec ? "unknown" : std::to_string(built.time_since_epoch().count());
}

inline bool FreshDataset(const std::filesystem::path& dir) {
  std::ifstream stamp(dir / ".generator-build");
  std::string text;
  std::getline(stamp, text);
  return std::filesystem::exists(dir / "episodes/val/val.json.gz") && text == GeneratorBuildStamp();
}

// Moves a complete dataset from `staging` to `dir` with this build's stamp. A stale `dir` is renamed aside
// first; when another process publishes first, its copy is used and `staging` removed.
inline void PublishDataset(const std::filesystem::path& staging, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::ofstream(staging / ".generator-build") << GeneratorBuildStamp() << "\n";
  std::error_code ec;
  if (fs::exists(dir) && !FreshDataset(dir)) {
    const fs::path aside = dir.string() + ".stale" + std::to_string(getpid());
    fs::rename(dir, aside, ec);
    fs::remove_all(aside, ec);
  }
  fs::rename(staging, dir, ec);
  fs::remove_all(staging, ec);
}

// <BN_TEST_TMP>/datasets/houses-<scenes>x<episodes>-seed<seed>, generated on first use by each build.
inline std::string CachedHouseDataset(int scenes, int episodes_per_scene, uint64_t seed) {
  namespace fs = std::filesystem;
  const std::string name =
      "houses-" + std::to_string(scenes) + "x" + std::to_string(episodes_per_scene) + "-seed" + std::to_string(seed);
  const fs::path dir = fs::path(BN_TEST_TMP) / "datasets" / name;
  if (FreshDataset(dir)) return dir.string();
  const fs::path staging = fs::path(BN_TEST_TMP) / "datasets" / (name + ".tmp" + std::to_string(getpid()));
  fs::remove_all(staging);
  HouseDatasetConfig config;
  config.out_dir = staging.string();
  config.scenes = scenes;
  config.episodes_per_scene = episodes_per_scene;
  config.seed = seed;
  config.house_config_path = std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml";
  const Status s = GenerateHouseDataset(config);
  EXPECT_TRUE(s.ok()) << s.ToString();
  PublishDataset(staging, dir);
  return dir.string();
}

// The whole file, byte for byte ("" when it cannot be read).
inline std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// episodes.jsonl lines without the timing field wall_s, sorted: what must not depend on threads or batch size.
inline std::vector<std::string> ComparableLines(const std::string& path) {
  std::vector<std::string> lines = ReadLines(path);
  for (auto& line : lines) {
    const size_t at = line.find("\"wall_s\":");
    if (at == std::string::npos) continue;
    const size_t end = line.find(',', at);
    line.erase(at, end - at + 1);
  }
  std::sort(lines.begin(), lines.end());
  return lines;
}

}  // namespace bn::testing
