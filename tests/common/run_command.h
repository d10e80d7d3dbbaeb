#pragma once
// Runs a shell command for the CLI tests and captures its stdout and exit code.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace bn::testing {

struct CommandResult {
  int exit_code = -1;  // -1: it did not start or did not exit normally
  std::string out;     // stdout (redirect stderr in the command to capture it too)
};

inline CommandResult RunCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace bn::testing
