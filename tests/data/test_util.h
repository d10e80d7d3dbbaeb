#pragma once
// Scratch folders for the data tests: BN_TEST_TMP/data/<name>, emptied on each call.
#include <filesystem>
#include <string>

namespace bn::testing {

inline std::string FreshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(BN_TEST_TMP) / "data" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace bn::testing
