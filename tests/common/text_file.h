#pragma once
// A test's input files (configs, study specs) written into its scratch folder.
#include <filesystem>
#include <fstream>
#include <string>

namespace bn::testing {

// Writes `text` to dir/name, making the folders `name` holds, and returns that path.
inline std::string WriteTextFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::filesystem::path path = std::filesystem::path(dir) / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace bn::testing
