#pragma once
// Locating the repository's data files (configs/...) from any working folder.
#include <string>

namespace bn {

// `relative` (e.g. "configs/house_rooms.yaml") if it exists relative to the working folder, else relative to
// the source tree the binary was built from, else relative to the executable's ../../ (build/bin/..).
// Returns `relative` unchanged when none exists, so the caller's error names it.
std::string FindRepoFile(const std::string& relative);

}  // namespace bn
