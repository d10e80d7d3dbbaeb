// batchnav report RUN... [--out FILE] [--baseline RUN] [--title T] [...]
// The report is built on the Python side (matplotlib, pandas): this command runs
// `python3 -m batchnav.report` with every argument as given, so the options live in one place
// (bindings/batchnav/report.py; `batchnav report --help` prints them). The interpreter is the one the Python
// module was built for, or $BATCHNAV_PYTHON.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "src/cli/command.h"

#ifndef BN_PYTHON_EXECUTABLE
#define BN_PYTHON_EXECUTABLE "python3"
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

// The build tree's package folder beside this executable (build/bin/batchnav -> build/python), "" when there
// is none (an installed batchnav: the package is then in the interpreter's site-packages).
std::string PackageDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path dir = exe.parent_path().parent_path() / "python";
  return IsBuiltPackage(dir / "batchnav") ? dir.string() : "";
}

// "" when `python -c "import batchnav.report"` works, else the last line it printed (the missing module).
std::string ImportProblem(const std::string& python) {
  std::string quoted = "'";
  for (char c : python) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  FILE* pipe = popen((quoted + " -c 'import batchnav.report' 2>&1").c_str(), "r");
  if (!pipe) return std::string("cannot run ") + python;
  std::string output, last;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), pipe)) output += buf;
  const int status = pclose(pipe);
  if (status == 0) return "";
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? python + " exited with status " + std::to_string(status) : last;
}

int Run(const std::vector<std::string>& args) {
  // BATCHNAV_PYTHON: another interpreter (one with the package installed, say); default the build's.
  const char* env_python = std::getenv("BATCHNAV_PYTHON");
  const std::string python = env_python && *env_python ? env_python : BN_PYTHON_EXECUTABLE;
  const std::string package_dir = PackageDir();
  if (!package_dir.empty()) {
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = package_dir + (old && *old ? ":" + std::string(old) : "");
    setenv("PYTHONPATH", path.c_str(), 1);
  } else if (const std::string problem = ImportProblem(python); !problem.empty()) {
    return FatalInput("report", "the Python module batchnav.report is not built or not importable (" + problem +
                                    "): there is no build/python/batchnav beside this executable and " + python +
                                    " cannot import it; build the Python package (tools/setup.sh; it needs "
                                    "pybind11-dev and python3-dev) or install it (cmake --install build --component "
                                    "python)");
  }
  std::vector<std::string> argv_storage = {python, "-m", "batchnav.report"};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  execvp(python.c_str(), argv.data());
  return FatalInput("report", "cannot run " + python + ": " + std::strerror(errno));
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
