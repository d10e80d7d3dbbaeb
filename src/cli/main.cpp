// The `batchnav` command: dispatches to the subcommands registered by the cmd_*.cpp files.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "src/cli/command.h"

namespace bn::cli {

namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool RegisterCommand(Command command) {
  Registry().push_back(std::move(command));
  return true;
}

const std::vector<Command>& Commands() { return Registry(); }

int FatalInput(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "batchnav %s: error: %s\n", command.c_str(), message.c_str());
  return 2;
}

}  // namespace bn::cli

int main(int argc, char** argv) {
  CLI::App app{"batchnav: a batched ObjectNav simulator and evaluator"};
  app.require_subcommand(1);
  std::vector<bn::cli::Command> commands = bn::cli::Commands();
  std::sort(commands.begin(), commands.end(), [](auto& a, auto& b) { return a.name < b.name; });
  std::map<CLI::App*, bn::cli::RunFn> runs;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    runs[sub] = command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (auto& [sub, run] : runs) {
    if (sub->parsed()) return run();
  }
  return 2;
}
