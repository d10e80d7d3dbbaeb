#include "src/core/json_depth.h"

namespace bn {

namespace {

// Offset of the first bracket that goes deeper than max_depth, or npos; *deepest gets the maximum depth seen.
size_t ScanJson(std::string_view text, int max_depth, int* deepest) {
  int depth = 0;
  *deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > *deepest) *deepest = depth;
      if (depth > max_depth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::string_view::npos;
}

}  // namespace

int JsonNestingDepth(std::string_view text) {
  int deepest = 0;
  ScanJson(text, 1 << 30, &deepest);
  return deepest;
}

Status CheckJsonNesting(std::string_view text, const std::string& what, int max_depth) {
  int deepest = 0;
  const size_t at = ScanJson(text, max_depth, &deepest);
  if (at == std::string_view::npos) return Status::Ok();
  return ParseError(what + ": JSON nested deeper than " + std::to_string(max_depth) + " levels (at byte " +
                    std::to_string(at) + ")");
}

}  // namespace bn
