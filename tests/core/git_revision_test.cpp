#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "src/core/log.h"

namespace bn {
namespace {

// What `git` says of the source tree now, or "" when git cannot answer (no checkout, another owner).
std::string Git(const std::string& args) {
  const std::string cmd = "git -C '" BN_SOURCE_DIR "' " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "";
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof(buf), p)) out += buf;
  if (pclose(p) != 0) return "";
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

// The revision in run.json and summary.json is the tree the binary was built from (tools/test.sh builds before it
// tests), not the one CMake was configured at: a commit or a local edit after configuring shows.
TEST(GitRevision, IsTheTreeTheBinaryWasBuiltFrom) {
  const std::string head = Git("rev-parse --short=12 HEAD");
  if (head.empty()) GTEST_SKIP() << "git cannot read " << BN_SOURCE_DIR;
  const std::string changes = Git("--no-optional-locks status --porcelain --untracked-files=no");
  EXPECT_EQ(GitRevision(), changes.empty() ? head : head + "-dirty");
}

}  // namespace
}  // namespace bn
