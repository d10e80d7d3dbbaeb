#pragma once
// Small helpers shared by the fuzz targets (tests/fuzz/fuzz_*.cpp).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace bn::fuzz {

inline std::string_view Bytes(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

// The input split at its first NUL byte: the part before it, and the lines after it.
struct SplitInput {
  std::string_view head;
  std::vector<std::string> lines;
};
inline SplitInput SplitAtNul(std::string_view in) {
  SplitInput s;
  const size_t nul = in.find('\0');
  s.head = in.substr(0, nul);
  if (nul == std::string_view::npos) return s;
  std::string_view rest = in.substr(nul + 1);
  while (!rest.empty()) {
    const size_t eol = rest.find('\n');
    s.lines.emplace_back(rest.substr(0, eol));
    if (eol == std::string_view::npos) break;
    rest = rest.substr(eol + 1);
  }
  return s;
}

// A private scratch folder for the process (removed at exit), for targets whose parser reads files beside its
// input (config includes).
inline const std::string& ScratchDir() {
  // Never freed: the atexit handler runs after static destructors would have run.
  static const std::string* dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/batchnav-fuzz-XXXXXX";
    const char* made = mkdtemp(pattern.data());
    auto* d = new std::string(made ? made : ".");
    std::atexit([] {
      std::error_code ec;
      if (*dir != ".") std::filesystem::remove_all(*dir, ec);
    });
    return d;
  }();
  return *dir;
}

}  // namespace bn::fuzz
