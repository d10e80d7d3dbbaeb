// batchnav report RUN... [--out FILE] [--baseline RUN] [--title T] [...]
// The report is built on the Python side (matplotlib, pandas): this command runs
// `python3 -m batchnav.report` with every argument as given, so the options live in one place
// (bindings/batchnav/report.py; `batchnav report --help` prints them).
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "src/cli/command.h"

#ifndef BN_PYTHON_EXECUTABLE
#define BN_PYTHON_EXECUTABLE "python3"
#endif
#ifndef BN_PYTHON_PACKAGE_DIR
#define BN_PYTHON_PACKAGE_DIR ""
#endif

namespace bn::cli {
namespace {

namespace fs = std::filesystem;

// The package batchnav/ holds report.py and the extension _batchnav*.so.
bool IsBuiltPackage(const fs::path& package) {
  std::error_code ec;
  if (!fs::is_regular_file(package / "report.py", ec)) return false;
  for (const auto& entry : fs::directory_iterator(package, ec)) {
    if (entry.path().filename().string().rfind("_batchnav", 0) == 0) return true;
  }
  return false;
}

// The folder holding the built package: beside this executable's bin/ (build/python), or the build tree it was
// configured in. "" when neither has it (an installed package may still be importable).
std::string PackageDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "python");
  if (std::strlen(BN_PYTHON_PACKAGE_DIR) > 0) candidates.emplace_back(BN_PYTHON_PACKAGE_DIR);
  for (const fs::path& dir : candidates) {
    if (IsBuiltPackage(dir / "batchnav")) return dir.string();
  }
  return "";
}

// Exit status of `python -c "import batchnav.report"` (quiet).
int ProbeImport(const char* python) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    execlp(python, python, "-c", "import batchnav.report", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int Run(const std::vector<std::string>& args) {
  const char* python = BN_PYTHON_EXECUTABLE;
  const std::string package_dir = PackageDir();
  if (!package_dir.empty()) {
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = package_dir + (old && *old ? ":" + std::string(old) : "");
    setenv("PYTHONPATH", path.c_str(), 1);
  } else if (ProbeImport(python) != 0) {
    return FatalInput("report", std::string("the Python module batchnav.report is not built (no build/python/batchnav/"
                                            "report.py beside this executable, and ") +
                                    python +
                                    " cannot import it): build the Python package (tools/setup.sh; it needs "
                                    "pybind11-dev and python3-dev) or install it (cmake --install build --component python)");
  }
  std::vector<std::string> argv_storage = {python, "-m", "batchnav.report"};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  execvp(python, argv.data());
  return FatalInput("report", std::string("cannot run ") + python + ": " + std::strerror(errno));
}

RunFn Setup(CLI::App& sub) {
  // Everything after `report` goes to the Python side as given, --help included.
  sub.prefix_command();
  sub.allow_extras();
  sub.set_help_flag();
  CLI::App* app = &sub;
  return [app] { return Run(app->remaining()); };
}

const bool kRegistered =
    RegisterCommand({"report", "HTML report with figures of run folders (python3 -m batchnav.report)", &Setup});

}  // namespace
}  // namespace bn::cli
