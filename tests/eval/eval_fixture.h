#pragma once
// A small generated dataset shared by the evaluator tests (made once per test binary).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "src/core/repo_paths.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/gen/house_dataset.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn::testing {

inline std::string TmpDir(const std::string& name) { return ScratchDir("eval", name); }

// 2 houses x 10 episodes, seed 7.
inline const std::string& SmallDataset() {
  static const std::string path = CachedHouseDataset(2, 10, 7);
  return path;
}

// Runs `config_file` (relative to the repo) on the small dataset at a reduced camera for speed.
inline Result<EvalResult> RunSmall(const std::string& config_file, const std::string& out_dir, int threads, int batch,
                                   std::vector<std::string> overrides = {}, int64_t episodes = -1,
                                   bool resume = false) {
  // The caller's overrides come last, so they win.
  overrides.insert(overrides.begin(), {"dataset.path=" + SmallDataset(), "camera.width=160", "camera.height=120"});
  return RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/" + config_file, overrides), out_dir, threads, batch,
                       episodes, resume);
}

// Runs `batchnav ARGS` (a shell command line); returns its exit code, with stdout and stderr in *out and *err.
inline int RunCli(const std::string& args, std::string* out, std::string* err) {
  const std::string dir = TmpDir("cli-io");
  const int status =
      std::system((std::string(BN_BATCHNAV_BIN) + " " + args + " > " + dir + "/out 2> " + dir + "/err").c_str());
  std::stringstream o, e;
  o << std::ifstream(dir + "/out").rdbuf();
  e << std::ifstream(dir + "/err").rdbuf();
  *out = o.str();
  *err = e.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace bn::testing
