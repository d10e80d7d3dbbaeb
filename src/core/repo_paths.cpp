#include "src/core/repo_paths.h"

#include <filesystem>

namespace bn {

std::string FindRepoFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(relative, ec)) return relative;
  const fs::path source = fs::path(BN_REPO_DIR) / relative;
  if (fs::exists(source, ec)) return source.string();
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path().parent_path() / relative;
    if (fs::exists(beside, ec)) return beside.string();
  }
  return relative;
}

}  // namespace bn
