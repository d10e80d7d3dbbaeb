// Config paths that are not files get a message saying what they are.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "src/eval/config.h"

namespace bn {
namespace {

std::string Scratch(const std::string& name) {
  const std::string dir = std::string(BN_TEST_TMP) + "/eval_config/" + std::to_string(getpid()) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void ExpectError(const std::string& path, StatusCode code, const std::string& what) {
  auto config = LoadConfig(path);
  ASSERT_FALSE(config.ok()) << path;
  EXPECT_EQ(config.status().code(), code) << config.status().ToString();
  EXPECT_NE(config.status().message().find(path), std::string::npos) << config.status().message();
  EXPECT_NE(config.status().message().find(what), std::string::npos) << config.status().message();
}

// Regression: /dev/null or a pipe as --config said "not found".
TEST(ConfigFiles, ANonFileSaysWhatItIs) {
  const std::string dir = Scratch("non-files");
  ExpectError("/dev/null", StatusCode::kInvalidArgument, "is a character device");
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  ExpectError(fifo, StatusCode::kInvalidArgument, "is a pipe");
  ExpectError(dir, StatusCode::kInvalidArgument, "is a folder");
  ExpectError(dir + "/missing.yaml", StatusCode::kNotFound, "not found");
  // The same for an include.
  std::ofstream(dir + "/main.yaml") << "base: /dev/null\n";
  auto included = LoadConfig(dir + "/main.yaml");
  ASSERT_FALSE(included.ok());
  EXPECT_NE(included.status().message().find("main.yaml:1: config file /dev/null is a character device"),
            std::string::npos)
      << included.status().message();
}

}  // namespace
}  // namespace bn
