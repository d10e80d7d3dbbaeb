#include "src/scene/name_pattern.h"

namespace bn {

Result<std::regex> CompileNamePattern(const std::string& pattern, bool ignore_case) {
  auto flags = std::regex::ECMAScript | std::regex::optimize | std::regex_constants::__polynomial;
  if (ignore_case) flags |= std::regex::icase;
  try {
    return std::regex(pattern, flags);
  } catch (const std::regex_error& e) {
    if (e.code() == std::regex_constants::error_complexity) {  // the polynomial executor's only refusal
      return InvalidArgument("back-references such as \\1 are not supported in name patterns");
    }
    return InvalidArgument(e.what());
  }
}

}  // namespace bn
