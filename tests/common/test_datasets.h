#pragma once
// Per-process scratch folders and small generated house datasets shared by the test binaries. ctest runs tests as separate processes in
// parallel, so a dataset is generated into a private folder and renamed into place: whoever renames first
// wins and everyone else uses that copy (never a half-written one).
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

// <BN_TEST_TMP>/datasets/houses-<scenes>x<episodes>-seed<seed>, generated on first use.
inline std::string CachedHouseDataset(int scenes, int episodes_per_scene, uint64_t seed) {
  namespace fs = std::filesystem;
  const std::string name = "houses-" + std::to_string(scenes) + "x" + std::to_string(episodes_per_scene) + "-seed" +
                           std::to_string(seed);
  const fs::path dir = fs::path(BN_TEST_TMP) / "datasets" / name;
  if (fs::exists(dir / "episodes/val/val.json.gz")) return dir.string();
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
  std::error_code ec;
  fs::rename(staging, dir, ec);  // fails when another process got there first: use theirs
  fs::remove_all(staging, ec);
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
