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
// Adding keys: each module owns a function `void Add<Module>ConfigKeys(ConfigSchema&)` that declares its keys;
// DefaultSchema() (config.cpp) calls all of them. To add a module, declare its function and add one line there.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "src/core/status.h"
#include "src/data/episode.h"

namespace bn {

enum class ConfigType { kBool, kInt, kDouble, kString, kStringList, kDoubleList };
const char* ConfigTypeName(ConfigType type);  // "a boolean", "an integer", ...

using ConfigValue = std::variant<bool, int64_t, double, std::string, std::vector<std::string>, std::vector<double>>;

// A numeric range; each end may be open, closed or absent.
struct ConfigRange {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;

  static ConfigRange Any() { return {}; }
  static ConfigRange Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static ConfigRange OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  static ConfigRange Open(double lo, double hi) { return {lo, hi, true, true}; }
  static ConfigRange ClosedOpen(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
  static ConfigRange AtLeast(double lo) { return {lo, std::nullopt, false, false}; }
  static ConfigRange Positive() { return {0.0, std::nullopt, true, false}; }  // (0, inf)

  bool Contains(double v) const;
  std::string ToString() const;  // "(0, 10]", "[1, inf)"
};

struct ConfigKey {
  std::string path;  // "sim.max_steps": dot-separated, each part [a-z0-9_]+
  ConfigType type = ConfigType::kString;
  ConfigValue default_value;
  std::string doc;
  ConfigRange range;                 // kInt, kDouble, and each element of kDoubleList
  std::vector<std::string> allowed;  // kString: the allowed values (empty = any string)
};

class ConfigTree;

class ConfigSchema {
 public:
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
  const Status& status() const { return status_; }
  // The declared key closest to `path` by edit distance (for "did you mean"), or "" when none is close.
  std::string Suggest(const std::string& path) const;
  // A Markdown table: key | type | default | allowed | description.
  std::string MarkdownTable() const;

 private:
  void Fail(const std::string& message);

  std::vector<ConfigKey> keys_;
  std::map<std::string, size_t> index_;
  std::vector<std::function<std::string(const ConfigTree&)>> checks_;
  Status status_;
};

// The keys each module declares (this file owns these; other modules add their own Add*ConfigKeys).
void AddDatasetConfigKeys(ConfigSchema& schema);  // dataset.*
void AddSimConfigKeys(ConfigSchema& schema);      // sim.*
void AddCameraConfigKeys(ConfigSchema& schema);   // camera.*
void AddNavmeshConfigKeys(ConfigSchema& schema);  // navmesh.*
void AddSceneConfigKeys(ConfigSchema& schema);    // scene.*
void AddPolicyConfigKeys(ConfigSchema& schema);   // policy.name
void AddEvalConfigKeys(ConfigSchema& schema);     // eval.*
void AddFpeConfigKeys(ConfigSchema& schema);      // map.* and the FPE pipeline's policy.* (src/sim/fpe_policy.h)
// Every key batchnav knows: calls each module's Add*ConfigKeys.
ConfigSchema DefaultSchema();

// A fully resolved config: every schema key has a value (its default unless a source set it).
class ConfigTree {
 public:
  // Typed access. T: bool, int, int64_t, double, float, std::string, std::vector<std::string>,
  // std::vector<double>; an integer key may be read as double/float. Keys and types are checked at load, so a
  // call with an undeclared key or an incompatible T is a programming error: it prints the key and aborts.
  template <class T>
  T get(const std::string& path) const;

  bool Has(const std::string& path) const { return values_.count(path) > 0; }
  const ConfigValue* Find(const std::string& path) const;
  // Where the value came from: "default", "<file>:<line>" or "--set <argument>".
  std::string Origin(const std::string& path) const;
  // The value as text: 0.25, 500, true, fpe, [a, b].
  std::string ValueText(const std::string& path) const;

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
  [[noreturn]] void Misuse(const std::string& path, const char* wanted) const;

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
template <class T>
T ConfigTree::get(const std::string& path) const {
  const ConfigValue* v = Find(path);
  if (!v) Misuse(path, "a declared key");
  if constexpr (std::is_same_v<T, bool>) {
    if (auto* b = std::get_if<bool>(v)) return *b;
    Misuse(path, "bool");
  } else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
    if (auto* d = std::get_if<double>(v)) return static_cast<T>(*d);
    if (auto* i = std::get_if<int64_t>(v)) return static_cast<T>(*i);
    Misuse(path, "double");
  } else if constexpr (std::is_integral_v<T>) {
    if (auto* i = std::get_if<int64_t>(v)) {
      if (static_cast<int64_t>(static_cast<T>(*i)) != *i) Misuse(path, "an integer type wide enough");
      return static_cast<T>(*i);
    }
    Misuse(path, "integer");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (auto* s = std::get_if<std::string>(v)) return *s;
    Misuse(path, "string");
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (auto* s = std::get_if<std::vector<std::string>>(v)) return *s;
    Misuse(path, "string list");
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (auto* s = std::get_if<std::vector<double>>(v)) return *s;
    Misuse(path, "double list");
  } else {
    static_assert(sizeof(T) == 0, "ConfigTree::get: unsupported type");
  }
}

}  // namespace bn
