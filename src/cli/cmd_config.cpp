// batchnav config keys [--markdown] [--section S]
// batchnav config show --config FILE [--set k=v]...
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "src/cli/command.h"
#include "src/eval/config.h"

namespace bn::cli {
namespace {

struct ConfigArgs {
  bool markdown = false;
  std::string section;
  std::string config_path;
  std::vector<std::string> overrides;
};

int RunKeys(const ConfigArgs& args) {
  ConfigSchema schema = DefaultSchema();
  if (Status status = schema.status(); !status.ok()) return FatalInput("config keys", status.message());
  if (!args.section.empty()) {
    if (!schema.IsSection(args.section)) {
      return FatalInput("config keys", "no key lies in section '" + args.section + "'");
    }
    ConfigSchema part;
    for (const ConfigKey& key : schema.keys()) {
      if (key.path.compare(0, args.section.size() + 1, args.section + ".") == 0) part.Add(key);
    }
    schema = part;
  }
  std::fputs((args.markdown ? schema.MarkdownTable() : schema.TextTable()).c_str(), stdout);
  return 0;
}

// Every key with its resolved value and where the value came from.
int RunShow(const ConfigArgs& args) {
  auto config = LoadConfig(args.config_path, args.overrides);
  if (!config.ok()) return FatalInput("config show", config.status().message());
  const ConfigSchema schema = DefaultSchema();
  size_t width = 0;
  for (const ConfigKey& key : schema.keys()) width = std::max(width, key.path.size());
  for (const ConfigKey& key : schema.keys()) {
    std::printf("%-*s  %s  (%s)\n", static_cast<int>(width), key.path.c_str(), config->ValueText(key.path).c_str(),
                config->Origin(key.path).c_str());
  }
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<ConfigArgs>();
  sub.require_subcommand(1);
  CLI::App* keys = sub.add_subcommand("keys", "every config key: type, default, allowed values, description");
  keys->add_flag("--markdown", args->markdown, "a Markdown table (the key reference in src/data/README.md)");
  keys->add_option("--section", args->section, "only the keys of one section, e.g. sim or policy");
  CLI::App* show = sub.add_subcommand("show", "a config's resolved keys, each with where its value came from");
  show->add_option("--config", args->config_path, "experiment config (YAML); without it the defaults");
  show->add_option("--set", args->overrides, "override a config key: --set a.b=v (repeatable)");
  return [args, keys] { return keys->parsed() ? RunKeys(*args) : RunShow(*args); };
}

const bool kRegistered =
    RegisterCommand({"config", "list the config keys, or show a config's resolved values", &Setup});

}  // namespace
}  // namespace bn::cli
