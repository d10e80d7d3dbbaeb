#include "src/eval/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "src/core/repo_paths.h"
#include "src/core/text.h"
#include "src/data/gzip.h"
#include "src/eval/eval_setup.h"
#include "src/eval/perception_setup.h"
#include "src/llm/client.h"
#include "src/sim/fpe_agent.h"
#include "src/sim/instructnav_policy.h"
#include "src/sim/shf_policy.h"

namespace bn {

namespace fs = std::filesystem;

// =========================================================================================================
// Schema

namespace {

bool ValueMatchesType(const ConfigValue& v, ConfigType t) {
  switch (t) {
    case ConfigType::kBool: return std::holds_alternative<bool>(v);
    case ConfigType::kInt: return std::holds_alternative<int64_t>(v);
    case ConfigType::kDouble: return std::holds_alternative<double>(v);
    case ConfigType::kString: return std::holds_alternative<std::string>(v);
    case ConfigType::kStringList: return std::holds_alternative<std::vector<std::string>>(v);
    case ConfigType::kDoubleList: return std::holds_alternative<std::vector<double>>(v);
  }
  return false;
}

bool ValidPath(const std::string& path) {
  if (path.empty() || path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos) return false;
  for (char c : path) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.')) return false;
  }
  return true;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string LastPart(const std::string& path) {
  const size_t dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

}  // namespace

void ConfigSchema::Fail(const std::string& message) {
  if (status_.ok()) status_ = Internal("config schema: " + message);
}

void ConfigSchema::AddTableKey(const ConfigKey& key) {
  if (const ConfigKey* known = Find(key.path)) {
    // The same declaration reached through a second Include (one table inside two others) is one key.
    if (!key.owner.empty() && known->owner == key.owner) return;
    Fail("key '" + key.path + "' is declared by " + (known->owner.empty() ? "the schema" : known->owner) + " and by " +
         (key.owner.empty() ? "the schema" : key.owner));
    return;
  }
  Add(key);
}

void ConfigSchema::AddTableRule(const std::string& owner, int index,
                                std::function<std::string(const ConfigTree&)> check) {
  const std::pair<std::string, int> id{owner, index};
  if (std::find(rule_ids_.begin(), rule_ids_.end(), id) != rule_ids_.end()) return;
  rule_ids_.push_back(id);
  Check(std::move(check));
}

Status ConfigSchema::status() const {
  if (!status_.ok()) return status_;
  for (const ConfigKey& use : uses_) {
    const ConfigKey* key = Find(use.path);
    if (!key) return Internal("config schema: " + use.owner + " reads key '" + use.path + "', which no table declares");
    if (key->type != use.type || key->allowed != use.allowed) {
      return Internal("config schema: " + use.owner + " reads key '" + use.path + "' as " + ConfigTypeName(use.type) +
                      (use.allowed.empty() ? "" : " with other names") + ", but " +
                      (key->owner.empty() ? "the schema" : key->owner) + " declares it as " +
                      ConfigTypeName(key->type));
    }
  }
  return Status::Ok();
}

ConfigSchema& ConfigSchema::Add(ConfigKey key) {
  if (!ValidPath(key.path)) {
    Fail("key '" + key.path + "' is not a valid path (dot-separated parts of [a-z0-9_])");
    return *this;
  }
  if (key.path == "base" || key.path.rfind("base.", 0) == 0) {
    Fail("key '" + key.path + "': 'base' is reserved for includes");
    return *this;
  }
  if (index_.count(key.path)) {
    Fail("key '" + key.path + "' is declared twice");
    return *this;
  }
  if (IsSection(key.path)) {
    Fail("key '" + key.path + "' is also a section of other keys");
    return *this;
  }
  for (size_t dot = key.path.find('.'); dot != std::string::npos; dot = key.path.find('.', dot + 1)) {
    if (index_.count(key.path.substr(0, dot))) {
      Fail("key '" + key.path + "' lies inside key '" + key.path.substr(0, dot) + "'");
      return *this;
    }
  }
  if (!ValueMatchesType(key.default_value, key.type)) {
    Fail("key '" + key.path + "': the default is not " + ConfigTypeName(key.type));
    return *this;
  }
  if (std::string why = CheckConfigValue(key, key.default_value); !why.empty()) {
    Fail("key '" + key.path + "': the default " + why);
    return *this;
  }
  index_[key.path] = keys_.size();
  keys_.push_back(std::move(key));
  return *this;
}

ConfigSchema& ConfigSchema::Bool(const std::string& path, bool default_value, const std::string& doc) {
  return Add({path, ConfigType::kBool, default_value, doc, {}, {}, {}});
}
ConfigSchema& ConfigSchema::Int(const std::string& path, int64_t default_value, ConfigRange range,
                                const std::string& doc) {
  return Add({path, ConfigType::kInt, default_value, doc, range, {}, {}});
}
ConfigSchema& ConfigSchema::Double(const std::string& path, double default_value, ConfigRange range,
                                   const std::string& doc) {
  return Add({path, ConfigType::kDouble, default_value, doc, range, {}, {}});
}
ConfigSchema& ConfigSchema::String(const std::string& path, const std::string& default_value, const std::string& doc) {
  return Add({path, ConfigType::kString, default_value, doc, {}, {}, {}});
}
ConfigSchema& ConfigSchema::Enum(const std::string& path, const std::string& default_value,
                                 std::vector<std::string> allowed, const std::string& doc) {
  if (allowed.empty()) {
    Fail("key '" + path + "': an enum needs allowed values");
    return *this;
  }
  return Add({path, ConfigType::kString, default_value, doc, {}, std::move(allowed), {}});
}
ConfigSchema& ConfigSchema::StringList(const std::string& path, std::vector<std::string> default_value,
                                       const std::string& doc) {
  return Add({path, ConfigType::kStringList, std::move(default_value), doc, {}, {}, {}});
}
ConfigSchema& ConfigSchema::DoubleList(const std::string& path, std::vector<double> default_value,
                                       ConfigRange element_range, const std::string& doc) {
  return Add({path, ConfigType::kDoubleList, std::move(default_value), doc, element_range, {}, {}});
}
ConfigSchema& ConfigSchema::Check(std::function<std::string(const ConfigTree&)> check) {
  checks_.push_back(std::move(check));
  return *this;
}

const ConfigKey* ConfigSchema::Find(const std::string& path) const {
  auto it = index_.find(path);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

bool ConfigSchema::IsSection(const std::string& path) const {
  const std::string prefix = path + ".";
  auto it = index_.lower_bound(prefix);
  return it != index_.end() && it->first.compare(0, prefix.size(), prefix) == 0;
}

std::string ConfigSchema::Suggest(const std::string& path) const {
  std::string best;
  size_t best_distance = std::numeric_limits<size_t>::max();
  for (const auto& k : keys_) {
    const size_t d = EditDistance(path, k.path);
    if (d < best_distance) {
      best_distance = d;
      best = k.path;
    }
  }
  if (!best.empty() && best_distance <= std::max<size_t>(2, path.size() / 4)) return best;
  // The right leaf name in the wrong section ("eval.max_steps" -> "sim.max_steps").
  for (const auto& k : keys_) {
    if (LastPart(k.path) == LastPart(path)) return k.path;
  }
  return "";
}

std::vector<ConfigSchema::KeyRow> ConfigSchema::KeyRows() const {
  std::vector<KeyRow> rows;
  for (const auto& k : keys_) {
    std::string allowed;
    if (!k.allowed.empty()) {
      allowed = ConfigNamesText(k.allowed);
    } else if (k.type == ConfigType::kInt || k.type == ConfigType::kDouble || k.type == ConfigType::kDoubleList) {
      if (k.range.min || k.range.max) allowed = k.range.ToString();
    }
    const char* type = k.type == ConfigType::kBool         ? "bool"
                       : k.type == ConfigType::kInt        ? "int"
                       : k.type == ConfigType::kDouble     ? "double"
                       : k.type == ConfigType::kString     ? (k.allowed.empty() ? "string" : "enum")
                       : k.type == ConfigType::kStringList ? "string list"
                                                           : "number list";
    rows.push_back({k.path, type, ConfigValueText(k.default_value), allowed, k.doc});
  }
  return rows;
}

std::string ConfigSchema::MarkdownTable() const {
  std::string s = "| key | type | default | allowed | description |\n|---|---|---|---|---|\n";
  for (const KeyRow& r : KeyRows()) {
    s += "| `" + r.key + "` | " + r.type + " | `" + r.default_value + "` | " + r.allowed + " | " + r.description +
         " |\n";
  }
  return s;
}

std::string ConfigSchema::TextTable() const {
  const std::vector<KeyRow> rows = KeyRows();
  size_t w[4] = {3, 4, 7, 7};  // "key", "type", "default", "allowed"
  for (const KeyRow& r : rows) {
    w[0] = std::max(w[0], r.key.size());
    w[1] = std::max(w[1], r.type.size());
    w[2] = std::max(w[2], r.default_value.size());
    w[3] = std::max(w[3], r.allowed.size());
  }
  auto line = [&](const std::string& a, const std::string& b, const std::string& c, const std::string& d,
                  const std::string& e) {
    std::string s = a + std::string(w[0] + 2 - a.size(), ' ') + b + std::string(w[1] + 2 - b.size(), ' ') + c +
                    std::string(w[2] + 2 - c.size(), ' ') + d + std::string(w[3] + 2 - d.size(), ' ') + e;
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s + "\n";
  };
  std::string s = line("key", "type", "default", "allowed", "description");
  for (const KeyRow& r : rows) s += line(r.key, r.type, r.default_value, r.allowed, r.description);
  return s;
}

ConfigSchema DefaultSchema() {
  ConfigSchema s;
  // EvalOptions includes dataset.*, sim.* (with camera.*) and navmesh.*; FpeConfig includes map.* and the plan's
  // policy.* keys. The order here is the order of `batchnav config keys` and of summary.json's config.
  s.Add(EvalOptionsKeys());
  s.Add(FpeConfigKeys());
  s.Add(ShfConfigKeys());
  s.Add(llm::LlmClientConfigKeys());
  s.Add(InstructNavConfigKeys());
  s.Add(PerceptionConfigKeys());
  return s;
}

// =========================================================================================================
// ConfigTree

const ConfigValue* ConfigTree::Find(const std::string& path) const {
  auto it = values_.find(path);
  return it == values_.end() ? nullptr : &it->second.value;
}

std::string ConfigTree::Origin(const std::string& path) const {
  auto it = values_.find(path);
  return it == values_.end() ? "" : it->second.origin;
}

std::string ConfigTree::ValueText(const std::string& path) const {
  const ConfigValue* v = Find(path);
  return v ? ConfigValueText(*v) : "";
}

void ConfigTree::SetValue(const std::string& path, ConfigValue value, std::string origin) {
  auto [it, inserted] = values_.insert_or_assign(path, Entry{std::move(value), std::move(origin)});
  if (inserted) order_.push_back(path);
}

void ConfigTree::SetSources(std::string source_file, std::vector<std::string> files) {
  source_file_ = std::move(source_file);
  files_ = std::move(files);
}

std::string ConfigTree::name() const {
  if (source_file_.empty()) return "default";
  return fs::path(source_file_).stem().string();
}

std::string ConfigTree::ToJson(int indent) const {
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  for (const auto& path : order_) {
    nlohmann::ordered_json* node = &root;
    size_t start = 0;
    for (size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', start)) {
      node = &(*node)[path.substr(start, dot - start)];
      start = dot + 1;
    }
    std::visit([&](const auto& v) { (*node)[path.substr(start)] = v; }, values_.at(path).value);
  }
  // Loading refuses non-UTF-8 strings; a value set from code is replaced, not thrown on, as a last line.
  return root.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// =========================================================================================================
// Loading

namespace {

constexpr int kMaxIncludeDepth = 16;

// Why `path` cannot be read as a config file, or "" when it is a regular file.
std::string NotARegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  switch (st.type()) {
    case fs::file_type::regular: return "";
    case fs::file_type::not_found: return "config file " + path + " not found";
    case fs::file_type::directory: return "config file " + path + " is a folder, not a file";
    case fs::file_type::character:
      return "config file " + path + " is a character device (such as /dev/null), not a file";
    case fs::file_type::block: return "config file " + path + " is a block device, not a file";
    case fs::file_type::fifo:
      return "config file " + path + " is a pipe (such as <(...)), not a file: write the config to a file (its " +
             "includes are found relative to it)";
    case fs::file_type::socket: return "config file " + path + " is a socket, not a file";
    default: return "config file " + path + " cannot be read" + (ec ? ": " + ec.message() : std::string());
  }
}

// Ok for a regular file; else NotFound (missing) or InvalidArgument (something else) saying what it is.
Status CheckConfigFile(const std::string& path, const std::string& from) {
  const std::string why = NotARegularFile(path);
  if (why.empty()) return Status::Ok();
  std::error_code ec;
  const std::string message = (from.empty() ? "" : from + ": ") + why;
  return fs::exists(path, ec) ? InvalidArgument(message) : NotFound(message);
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

bool ParseInt(const std::string& text, int64_t* out) {
  if (text.empty()) return false;
  size_t i = (text[0] == '+' || text[0] == '-') ? 1 : 0;
  if (i == text.size()) return false;
  for (size_t k = i; k < text.size(); ++k) {
    if (text[k] < '0' || text[k] > '9') return false;
  }
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (errno == ERANGE || *end != '\0') return false;
  *out = v;
  return true;
}

bool ParseDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  // Decimal only: strtod would also take "inf", "nan" and hex floats.
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E')) return false;
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseBool(const std::string& text, bool* out) {
  if (text == "true" || text == "True" || text == "TRUE") {
    *out = true;
    return true;
  }
  if (text == "false" || text == "False" || text == "FALSE") {
    *out = false;
    return true;
  }
  return false;
}

std::string NodeKind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "nothing";
    default: return "'" + n.Scalar() + "'";
  }
}

// The resolved config is written as JSON (run manifests, summaries), and JSON text is UTF-8: a string that is not
// is refused here, at load, rather than met by the writer.
Status CheckUtf8(const std::string& text, const ConfigKey& key, const std::string& where) {
  const size_t bad = FirstInvalidUtf8(text);
  if (bad == std::string::npos) return Status::Ok();
  char byte[8];
  std::snprintf(byte, sizeof(byte), "0x%02x", static_cast<unsigned char>(text[bad]));
  return InvalidArgument(where + ": " + key.path + " is not valid UTF-8 text (byte " + byte + " at offset " +
                         std::to_string(bad) + "); config files and --set values must be UTF-8");
}

// Converts a YAML node to the key's type and checks its range. `where` is "<file>:<line>" or "--set <arg>".
Result<ConfigValue> ConvertNode(const YAML::Node& node, const ConfigKey& key, const std::string& where) {
  auto wrong = [&](const std::string& got) {
    return InvalidArgument(where + ": " + key.path + " = " + got + " has the wrong type: expected " +
                           ConfigTypeName(key.type));
  };
  if (node.IsNull()) {
    return InvalidArgument(where + ": " + key.path + " has no value" +
                           (key.type == ConfigType::kString ? " (write \"\" for an empty string)" : ""));
  }
  ConfigValue value;
  switch (key.type) {
    case ConfigType::kBool: {
      bool b;
      if (!node.IsScalar() || !ParseBool(node.Scalar(), &b)) return wrong(NodeKind(node));
      value = b;
      break;
    }
    case ConfigType::kInt: {
      int64_t i;
      if (!node.IsScalar() || !ParseInt(node.Scalar(), &i)) return wrong(NodeKind(node));
      value = i;
      break;
    }
    case ConfigType::kDouble: {
      double d;
      if (!node.IsScalar() || !ParseDouble(node.Scalar(), &d)) return wrong(NodeKind(node));
      value = d;
      break;
    }
    case ConfigType::kString:
      if (!node.IsScalar()) return wrong(NodeKind(node));
      if (Status s = CheckUtf8(node.Scalar(), key, where); !s.ok()) return s;
      value = node.Scalar();
      break;
    case ConfigType::kStringList: {
      if (!node.IsSequence()) return wrong(NodeKind(node));
      std::vector<std::string> list;
      for (const auto& e : node) {
        if (!e.IsScalar()) return wrong("a list holding " + NodeKind(e));
        if (Status s = CheckUtf8(e.Scalar(), key, where); !s.ok()) return s;
        list.push_back(e.Scalar());
      }
      value = std::move(list);
      break;
    }
    case ConfigType::kDoubleList: {
      if (!node.IsSequence()) return wrong(NodeKind(node));
      std::vector<double> list;
      for (const auto& e : node) {
        double d;
        if (!e.IsScalar() || !ParseDouble(e.Scalar(), &d)) return wrong("a list holding " + NodeKind(e));
        list.push_back(d);
      }
      value = std::move(list);
      break;
    }
  }
  if (std::string why = CheckConfigValue(key, value); !why.empty())
    return InvalidArgument(where + ": " + key.path + " " + why);
  return value;
}

std::string UnknownKeyMessage(const ConfigSchema& schema, const std::string& path) {
  std::string msg = "unknown key '" + path + "'";
  if (path == "defaults") return msg + " (an include is written 'base: other.yaml')";
  const std::string hint = schema.Suggest(path);
  if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
  return msg;
}

std::string SectionKeys(const ConfigSchema& schema, const std::string& section) {
  std::string list;
  int n = 0;
  for (const auto& k : schema.keys()) {
    if (k.path.compare(0, section.size() + 1, section + ".") == 0 && n++ < 3)
      list += (list.empty() ? "" : ", ") + k.path;
  }
  return list + (n > 3 ? ", ..." : "");
}

struct Loader {
  const ConfigSchema& schema;
  ConfigTree tree;
  std::vector<std::string> files;  // applied, in order
  std::vector<std::string> chain;  // canonical paths of the includes being read (cycle check)
  std::vector<std::string> chain_names;
  std::map<std::string, std::string> set_in_file;  // key -> "<file>:<line>" for the file being walked

  Status Walk(const YAML::Node& map, const std::string& prefix, const std::string& file) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string where = file + ":" + std::to_string(it->first.Mark().line + 1);
      if (!it->first.IsScalar()) return InvalidArgument(where + ": a key must be a plain name");
      const std::string name = it->first.Scalar();
      if (prefix.empty() && name == "base") continue;  // handled by ApplyText
      const std::string path = prefix.empty() ? name : prefix + "." + name;
      if (const ConfigKey* key = schema.Find(path)) {
        BN_ASSIGN_OR_RETURN(ConfigValue v, ConvertNode(it->second, *key, where));
        // Within one file a key is set once (a nested and a dotted spelling of the same key is a typo waiting
        // to happen); across files and overrides the later source wins.
        auto [seen, fresh] = set_in_file.emplace(path, where);
        if (!fresh) return InvalidArgument(where + ": " + path + " is already set in this file at " + seen->second);
        tree.SetValue(path, std::move(v), where);
      } else if (schema.IsSection(path)) {
        if (it->second.IsNull()) continue;  // an empty section
        if (!it->second.IsMap()) {
          return InvalidArgument(where + ": '" + path + "' is a section (" + SectionKeys(schema, path) +
                                 "), it takes a map of keys, not " + NodeKind(it->second));
        }
        BN_RETURN_IF_ERROR(Walk(it->second, path, file));
      } else {
        return InvalidArgument(where + ": " + UnknownKeyMessage(schema, path));
      }
    }
    return Status::Ok();
  }

  // `name` is the path as shown in messages; `from` is "<file>:<line>" of the base: line that included it.
  Status ApplyFile(const std::string& name, const std::string& from) {
    BN_RETURN_IF_ERROR(CheckConfigFile(name, from));
    BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(name));
    return ApplyText(text, name);
  }

  Status ApplyText(const std::string& text, const std::string& name) {
    std::error_code ec;
    const std::string canonical = fs::weakly_canonical(fs::absolute(name, ec), ec).string();
    if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
      std::string cycle;
      for (const auto& n : chain_names) cycle += n + " -> ";
      return InvalidArgument("config include cycle: " + cycle + name);
    }
    if (static_cast<int>(chain.size()) >= kMaxIncludeDepth) {
      return InvalidArgument(name + ": includes nested deeper than " + std::to_string(kMaxIncludeDepth));
    }
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      return ParseError(name + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                        ": YAML does not parse: " + e.msg);
    }
    if (root.IsNull()) {
      files.push_back(name);
      return Status::Ok();
    }
    if (!root.IsMap()) return InvalidArgument(name + ": the top level must be a map of keys, not " + NodeKind(root));

    chain.push_back(canonical);
    chain_names.push_back(name);
    Status status = ApplyBases(root, name);
    if (status.ok()) {
      set_in_file.clear();
      status = Walk(root, "", name);
    }
    chain.pop_back();
    chain_names.pop_back();
    if (status.ok()) files.push_back(name);
    return status;
  }

  Status ApplyBases(const YAML::Node& root, const std::string& name) {
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (!it->first.IsScalar() || it->first.Scalar() != "base") continue;
      const std::string where = name + ":" + std::to_string(it->first.Mark().line + 1);
      std::vector<std::string> bases;
      const YAML::Node v = it->second;  // a copy: it-> is a proxy that dies with the statement
      if (v.IsScalar()) {
        bases.push_back(v.Scalar());
      } else if (v.IsSequence()) {
        for (const auto& e : v) {
          if (!e.IsScalar()) return InvalidArgument(where + ": base must be a file name or a list of file names");
          bases.push_back(e.Scalar());
        }
      } else {
        return InvalidArgument(where + ": base must be a file name or a list of file names");
      }
      for (const auto& b : bases) {
        if (b.empty()) return InvalidArgument(where + ": base names an empty file name");
        const fs::path p(b);
        const std::string resolved = p.is_absolute() ? b : (fs::path(name).parent_path() / p).string();
        BN_RETURN_IF_ERROR(ApplyFile(resolved, where));
      }
    }
    return Status::Ok();
  }

  Status ApplyOverride(const std::string& arg) {
    const std::string where = "--set " + arg;
    const size_t eq = arg.find('=');
    if (eq == std::string::npos) return InvalidArgument(where + ": expected key=value");
    const std::string path = Trim(arg.substr(0, eq));
    const std::string text = arg.substr(eq + 1);
    if (path == "base") return InvalidArgument(where + ": includes cannot be set from the command line");
    const ConfigKey* key = schema.Find(path);
    if (!key) {
      if (schema.IsSection(path)) {
        return InvalidArgument(where + ": '" + path + "' is a section; set one of its keys (" +
                               SectionKeys(schema, path) + ")");
      }
      return InvalidArgument(where + ": " + UnknownKeyMessage(schema, path));
    }
    YAML::Node node;
    const std::string value = Trim(text);
    const bool quoted =
        value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front();
    if (key->type == ConfigType::kString && !quoted) {
      node = YAML::Node(value);  // verbatim: "data/{split}.json.gz" or "a: b" are strings here
    } else {
      try {
        node = YAML::Load(value);
      } catch (const YAML::Exception& e) {
        return InvalidArgument(where + ": the value does not parse as YAML: " + e.msg);
      }
    }
    BN_ASSIGN_OR_RETURN(ConfigValue v, ConvertNode(node, *key, where));
    tree.SetValue(path, std::move(v), where);
    return Status::Ok();
  }
};

// dataset.preset: the preset file's values for every key no source set (so it acts like a first base).
Status ApplyPreset(const ConfigSchema& schema, Loader* loader) {
  if (schema.Find("dataset.preset") == nullptr) return Status::Ok();
  const std::string preset = loader->tree.get<std::string>("dataset.preset");
  if (preset.empty()) return Status::Ok();
  const std::string path = FindRepoFile("configs/datasets/" + preset + ".yaml");
  Loader preset_loader{schema, {}, {}, {}, {}, {}};
  for (const auto& key : schema.keys()) preset_loader.tree.SetValue(key.path, key.default_value, "default");
  Status status = preset_loader.ApplyFile(path, loader->tree.Origin("dataset.preset"));
  if (!status.ok()) return status.With("dataset.preset = " + preset);
  for (const auto& key : schema.keys()) {
    const std::string origin = preset_loader.tree.Origin(key.path);
    if (origin == "default" || loader->tree.Origin(key.path) != "default") continue;
    if (key.path == "dataset.preset") return InvalidArgument(origin + ": a preset cannot set dataset.preset");
    loader->tree.SetValue(key.path, *preset_loader.tree.Find(key.path), origin + " (dataset.preset)");
  }
  for (const auto& f : preset_loader.files) loader->files.push_back(f);
  return Status::Ok();
}

}  // namespace

Result<ConfigTree> LoadConfigFromString(const std::string& yaml_text, const std::string& virtual_path,
                                        const std::vector<std::string>& overrides, const ConfigSchema& schema) {
  if (Status status = schema.status(); !status.ok()) return status;
  Loader loader{schema, {}, {}, {}, {}, {}};
  for (const auto& key : schema.keys()) loader.tree.SetValue(key.path, key.default_value, "default");
  if (!virtual_path.empty() || !yaml_text.empty()) {
    BN_RETURN_IF_ERROR(loader.ApplyText(yaml_text, virtual_path.empty() ? "<config>" : virtual_path));
  }
  for (const auto& arg : overrides) BN_RETURN_IF_ERROR(loader.ApplyOverride(arg));
  BN_RETURN_IF_ERROR(ApplyPreset(schema, &loader));
  for (const auto& check : schema.checks()) {
    std::string why = check(loader.tree);
    if (!why.empty()) return InvalidArgument((virtual_path.empty() ? "config" : virtual_path) + ": " + why);
  }
  loader.tree.SetSources(virtual_path, loader.files);
  return std::move(loader.tree);
}

Result<ConfigTree> LoadConfig(const std::string& path, const std::vector<std::string>& overrides,
                              const ConfigSchema& schema) {
  if (path.empty()) return LoadConfigFromString("", "", overrides, schema);
  BN_RETURN_IF_ERROR(CheckConfigFile(path, ""));
  BN_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(path));
  return LoadConfigFromString(text, path, overrides, schema);
}

DatasetPaths ResolveDatasetPaths(const ConfigTree& config) {
  DatasetConfig dataset;
  DatasetConfigKeys().Read(config, &dataset);
  return ResolveDatasetPaths(dataset);
}

}  // namespace bn
