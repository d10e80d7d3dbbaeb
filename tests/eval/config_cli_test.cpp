// `batchnav config keys` prints the schema's key table (the one the docs hold); `config show` every resolved
// value with where it came from.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "src/eval/config.h"

namespace bn {
namespace {

// stdout of a shell command and its exit status.
std::string Shell(const std::string& cmd, int* status) {
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  *status = pclose(pipe);
  return out;
}

TEST(ConfigCli, KeysMarkdownIsTheSchemasTable) {
  int status = -1;
  const std::string out = Shell(std::string(BN_BATCHNAV_BIN) + " config keys --markdown", &status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(out, DefaultSchema().MarkdownTable());
}

TEST(ConfigCli, KeysOfOneSection) {
  int status = -1;
  const std::string out = Shell(std::string(BN_BATCHNAV_BIN) + " config keys --section camera", &status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(out.find("\ncamera.width "), std::string::npos) << out;
  EXPECT_EQ(out.find("sim."), std::string::npos) << out;
  Shell(std::string(BN_BATCHNAV_BIN) + " config keys --section nope 2>/dev/null", &status);
  EXPECT_NE(status, 0);
}

TEST(ConfigCli, ShowNamesWhereEachValueCameFrom) {
  int status = -1;
  const std::string out = Shell(
      std::string(BN_BATCHNAV_BIN) + " config show --config " + BN_SOURCE_DIR + "/configs/shf.yaml --set sim.seed=3",
      &status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(out.find("3  (--set sim.seed=3)"), std::string::npos) << out;
  EXPECT_NE(out.find("shf  (" + std::string(BN_SOURCE_DIR) + "/configs/shf.yaml:"), std::string::npos) << out;
  EXPECT_NE(out.find("640  (default)"), std::string::npos) << out;
  Shell(std::string(BN_BATCHNAV_BIN) + " config show --set sim.max_steps=0 2>/dev/null", &status);
  EXPECT_NE(status, 0);
}

}  // namespace
}  // namespace bn
