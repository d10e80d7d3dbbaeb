#pragma once
// Regular expressions over scene node names (semantic maps, scene.remove, navmesh.non_walkable).
#include <regex>
#include <string>

#include "src/core/status.h"

namespace bn {

// Compiles an ECMAScript pattern for std::regex_search over node names. The pattern runs on libstdc++'s
// breadth-first (Thompson) executor, whose work grows with name length times pattern size, instead of the default
// backtracking one, which needs exponential time on patterns such as "G***" or "(a+)+b". The price is that
// back-references (\1) are refused. On error the message says why, without the pattern (callers name it).
Result<std::regex> CompileNamePattern(const std::string& pattern, bool ignore_case);

}  // namespace bn
