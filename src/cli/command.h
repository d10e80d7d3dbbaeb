#pragma once
// Each `batchnav` subcommand lives in its own cmd_*.cpp and registers itself here at static-init time:
//   static const bool kRegistered = bn::cli::RegisterCommand({"scene-info", "…", &Setup});
// Setup adds the subcommand's options and returns the function to run after parsing (its exit code).
#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace bn::cli {

using RunFn = std::function<int()>;

struct Command {
  std::string name;
  std::string description;
  std::function<RunFn(CLI::App& sub)> setup;
};

bool RegisterCommand(Command command);
const std::vector<Command>& Commands();

// Prints "batchnav <command>: error: <message>" to stderr; returns the exit code for fatal input (2).
int FatalInput(const std::string& command, const std::string& message);

}  // namespace bn::cli
