#pragma once
// One bound on JSON nesting for every place JSON enters batchnav (episode files, results, LLM replies, the
// serve-llm request handler, glTF chunks handed to assimp). Recursive walks over parsed values (dump, copy,
// our own writers) and recursive parsers (assimp's rapidjson) overflow the stack on deeply nested input, so
// the text is checked first. The check scans bytes only (no JSON library), so every JSON library agrees on it.
#include <cstddef>
#include <string>
#include <string_view>

#include "src/core/status.h"

namespace bn {

// Nesting far beyond any real file (ObjectNav episodes: 7, chat completions: 5, glTF: ~10), far below what
// overflows a thread's stack even under AddressSanitizer.
constexpr int kMaxJsonDepth = 64;

// The deepest nesting of arrays/objects in `text`, counting brackets outside strings (a string's escapes are
// skipped). For valid JSON this is the value's depth; for invalid JSON it bounds every prefix a parser builds.
int JsonNestingDepth(std::string_view text);

// Ok, or a ParseError "<what>: JSON nested deeper than <max_depth> levels (at byte <offset>)".
Status CheckJsonNesting(std::string_view text, const std::string& what, int max_depth = kMaxJsonDepth);

}  // namespace bn
