#pragma once
// Experiment configs: YAML files checked against a schema declared in C++, with `--set a.b=v` overrides.
//
//   Result<ConfigTree> cfg = LoadConfig("configs/shf.yaml", {"sim.max_steps=200"});
//   double r = cfg->get<double>("policy.r_fpe_m");
//
// File format (details and rules in the README section "Experiment configs"):
//   base: fpe.yaml            # optional include(s), a string or a list, relative to this file; applied first
//   sim:
//     max_steps: 500          # nested maps ...
//   camera.width: 320         # ... or dotted keys, both name the key "camera.width"
// Every key must be declared in the schema: unknown keys, values of the wrong type and values out of range are
// errors naming the key and the file:line (or the `--set` argument). Later sources win: bases in list order,
// then the file itself, then the overrides in command-line order.
//
// Keys are declared once, next to the settings struct they fill, as a KeyTable (src/core/config_keys.h);
// DefaultSchema() is the union of the tables listed in config.cpp, and KeyTable::Read fills a struct from a
// loaded ConfigTree. `batchnav config keys` prints the table (src/data/README.md's key reference is generated
// from it). A new key is one entry in its struct's table; a new struct with keys adds its table to DefaultSchema().
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "src/core/config_keys.h"
#include "src/core/status.h"
#include "src/data/episode.h"

namespace bn {

class ConfigTree;

class ConfigSchema {
 public:
  // Every key and rule of a table. A key reached again through another table's Include (same declaring table)
  // is taken once; the same path declared by two tables is an error. Also-entries are checked by status():
  // their key must be declared (by any table) with the same type and names.
  template <class S>
  ConfigSchema& Add(const KeyTable<S>& table);

  // Declarations. A bad one (duplicate path, malformed path, a key that is also a section, a default of the
  // wrong type / out of range / not allowed) is recorded: status() reports the first, and LoadConfig fails
  // with it, so a schema bug shows up in the first test that loads a config.
  ConfigSchema& Add(ConfigKey key);
  ConfigSchema& Bool(const std::string& path, bool default_value, const std::string& doc);
  ConfigSchema& Int(const std::string& path, int64_t default_value, ConfigRange range, const std::string& doc);
  ConfigSchema& Double(const std::string& path, double default_value, ConfigRange range, const std::string& doc);
  ConfigSchema& String(const std::string& path, const std::string& default_value, const std::string& doc);
  ConfigSchema& Enum(const std::string& path, const std::string& default_value, std::vector<std::string> allowed,
                     const std::string& doc);
  ConfigSchema& StringList(const std::string& path, std::vector<std::string> default_value, const std::string& doc);
  ConfigSchema& DoubleList(const std::string& path, std::vector<double> default_value, ConfigRange element_range,
                           const std::string& doc);
  // A rule over several keys, run after all sources are applied. Returns "" when fine, else the message
  // (name the keys; ConfigTree::Origin says where each value came from).
  ConfigSchema& Check(std::function<std::string(const ConfigTree&)> check);

  const ConfigKey* Find(const std::string& path) const;
  // True when `path` is a proper prefix section of some key ("sim" for "sim.max_steps").
  bool IsSection(const std::string& path) const;
  const std::vector<ConfigKey>& keys() const { return keys_; }
  const std::vector<std::function<std::string(const ConfigTree&)>>& checks() const { return checks_; }
  Status status() const;
  // The declared key closest to `path` by edit distance (for "did you mean"), or "" when none is close.
  std::string Suggest(const std::string& path) const;
  // Every key as text columns, in schema order: the key reference of the docs and of `batchnav config keys`.
  struct KeyRow {
    std::string key, type, default_value, allowed, description;  // type: bool, int, double, string, enum, ...
  };
  std::vector<KeyRow> KeyRows() const;
  // A Markdown table: key | type | default | allowed | description (src/data/README.md holds it).
  std::string MarkdownTable() const;
  // The same as aligned plain-text columns, one key per line.
  std::string TextTable() const;

 private:
  void Fail(const std::string& message);
  void AddTableKey(const ConfigKey& key);
  void AddTableRule(const std::string& owner, int index, std::function<std::string(const ConfigTree&)> check);

  std::vector<ConfigKey> keys_;
  std::vector<ConfigKey> uses_;                        // Also-entries: keys a table reads but another declares
  std::vector<std::pair<std::string, int>> rule_ids_;  // (owner, index) of the table rules added
  std::map<std::string, size_t> index_;
  std::vector<std::function<std::string(const ConfigTree&)>> checks_;
  Status status_;
};

// Every key batchnav knows: the union of the settings structs' key tables.
ConfigSchema DefaultSchema();

// A fully resolved config: every schema key has a value (its default unless a source set it). get<T>(path) reads
// one (ConfigValues); a KeyTable reads a whole struct.
class ConfigTree : public ConfigValues {
 public:
  bool Has(const std::string& path) const { return values_.count(path) > 0; }
  const ConfigValue* Find(const std::string& path) const override;
  std::string Origin(const std::string& path) const override;
  std::string ValueText(const std::string& path) const override;

  // The resolved config as nested JSON objects in schema order, e.g. {"dataset": {"path": "..."}, ...};
  // indent < 0 gives one line. For summary.json.
  std::string ToJson(int indent = 2) const;

  // The config file given to LoadConfig ("" when none) and every file read, in the order they were applied.
  const std::string& source_file() const { return source_file_; }
  const std::vector<std::string>& files() const { return files_; }
  // The config's name: the source file's name without folders and extension ("shf"), or "default".
  std::string name() const;

  // Used by the loader (values are not checked here). The first SetValue of a key fixes its ToJson position.
  void SetValue(const std::string& path, ConfigValue value, std::string origin);
  void SetSources(std::string source_file, std::vector<std::string> files);

 private:
  struct Entry {
    ConfigValue value;
    std::string origin;
  };
  std::map<std::string, Entry> values_;
  std::vector<std::string> order_;  // schema order, for ToJson
  std::string source_file_;
  std::vector<std::string> files_;
};

// Loads `path` (with its bases), applies `overrides` ("a.b=v", as given to --set), checks the schema rules.
// An empty path loads the defaults plus the overrides. Errors (InvalidArgument, or ParseError for YAML that
// does not parse, NotFound for a missing file) name the key and the file:line or the --set argument.
Result<ConfigTree> LoadConfig(const std::string& path, const std::vector<std::string>& overrides = {},
                              const ConfigSchema& schema = DefaultSchema());
// The same from YAML text; `virtual_path` names it in messages and anchors relative base: includes.
Result<ConfigTree> LoadConfigFromString(const std::string& yaml_text, const std::string& virtual_path,
                                        const std::vector<std::string>& overrides = {},
                                        const ConfigSchema& schema = DefaultSchema());

// Where the episodes and scenes are, from dataset.*: dataset.episodes (the split file; "{split}" is replaced
// by dataset.split) with dataset.scenes_dir, as for a habitat install; otherwise our own layout under
// dataset.path (LayoutPaths), with dataset.scenes_dir overriding the scenes folder when set.
DatasetPaths ResolveDatasetPaths(const ConfigTree& config);

// ---- template implementation ----
template <class S>
ConfigSchema& ConfigSchema::Add(const KeyTable<S>& table) {
  if (!table.error().empty()) Fail(table.error());
  for (const auto& e : table.entries()) {
    if (e.declares)
      AddTableKey(e.key);
    else
      uses_.push_back(e.key);
  }
  for (const auto& r : table.rules()) {
    AddTableRule(r.owner, r.index, [check = r.check](const ConfigTree& c) { return check(c); });
  }
  return *this;
}

}  // namespace bn
