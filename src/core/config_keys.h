#pragma once
// Config keys, each declared once next to the settings struct it fills.
//
//   struct SimConfig { int max_steps = 500; DynamicsConfig dynamics; ... };       // src/sim/batch_simulator.h
//   const KeyTable<SimConfig>& SimConfigKeys() {                                 // src/sim/batch_simulator.cpp
//     static const KeyTable<SimConfig> keys = KeyTable<SimConfig>("SimConfig")
//         .Number("sim.max_steps", &SimConfig::max_steps, ConfigRange::Closed(1, 1000000), "actions per episode")
//         .Include(&SimConfig::dynamics, DynamicsConfigKeys());
//     return keys;
//   }
//
// An entry is {key, member, range or allowed names, help}; its type follows the member's type (bool, integers,
// float/double, std::string, std::vector<std::string>, std::vector<double>, or any type through Choice) and its
// default is the member's value in S{} (Default() overrides it where the config's default differs on purpose).
// src/eval's ConfigSchema is the union of the tables DefaultSchema() lists: the YAML checks, `batchnav config
// keys` and the key reference in the docs all come from these entries, and KeyTable::Read fills the struct from a
// loaded config. KeyTable::Check holds a struct built in code (bindings, benchmarks, tests) to the same
// declarations, so each Validate*Config has one source of truth for its ranges. Bad declarations (a range that
// does not fit the member, a default that is no allowed name) are recorded in error() and fail every config
// load, so they show in the first test.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "src/core/status.h"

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
  std::string owner;                 // the table that declares it ("" when added to a schema directly)
};

// Config values and numbers as messages and docs show them: 0.25, 500, true, fpe, [a, b], "" (an empty string);
// ConfigNumberText drops a trailing ".0" (ranges read "[1, 100000]").
std::string ConfigValueText(const ConfigValue& value);
std::string ConfigNumberText(double v);
// A key's allowed names as messages list them: "code, paper".
std::string ConfigNamesText(const std::vector<std::string>& names);

// "" when `value` satisfies the key's range (each element's, for a list) and allowed names, else what is wrong,
// to follow the key's name: "= 0 is out of range: must be in [1, 1000000]". The YAML loader and KeyTable::Check
// both use it, so a value reads the same wherever it was set.
std::string CheckConfigValue(const ConfigKey& key, const ConfigValue& value);

// A program that reads a key no loaded schema declares, or with a type it does not have: prints and aborts.
[[noreturn]] void ConfigKeyMisuse(const std::string& path, const char* problem);

// Resolved values by key, as a loaded config holds them (ConfigTree).
class ConfigValues {
 public:
  virtual ~ConfigValues() = default;
  virtual const ConfigValue* Find(const std::string& path) const = 0;
  // Where the value came from: "default", "<file>:<line>" or "--set <argument>".
  virtual std::string Origin(const std::string& path) const = 0;
  // The value as text: 0.25, 500, true, fpe, [a, b].
  virtual std::string ValueText(const std::string& path) const = 0;

  // Typed access. T: bool, int, int64_t, double, float, std::string, std::vector<std::string>,
  // std::vector<double>; an integer key may be read as double/float. Keys and types are checked at load, so a
  // call with an undeclared key or an incompatible T is a programming error: it prints the key and aborts.
  template <class T>
  T get(const std::string& path) const;
};

// The shortest decimal that reads back as `v`, as a double (0.2f -> 0.2, not 0.20000000298023224): a float
// member's default as the config shows it and reads it back.
double FloatAsShortestDouble(float v);

// A member inside a member: Nested(&FpePlanParams::obstacle, &kernels::ObstacleMaskParams::clearance_m).
template <class A, class B>
auto Nested(A outer, B inner) {
  return [ outer, inner ](auto& s) -> auto& { return std::invoke(inner, std::invoke(outer, s)); };
}
template <class A, class B, class C, class... Rest>
auto Nested(A a, B b, C c, Rest... rest) {
  return Nested(Nested(a, b), c, rest...);
}

template <class S>
class KeyTable {
 public:
  using RuleCheck = std::function<std::string(const ConfigValues&)>;
  struct Entry {
    ConfigKey key;         // for a use (declares = false): path, type and allowed (Also with the declaring
                           // table: its range and default too)
    bool declares = true;  // false: Also, a member filled from a key another table declares
    std::function<void(const ConfigValue&, S&)> read;  // config value -> member
    std::function<ConfigValue(const S&)> value;        // member -> config value (how S{} gives the default)
    std::function<bool(const S&)> named;               // a choice: the member's value is one of the names
  };
  struct Rule {
    std::string owner;  // the declaring table, so a table reached through two includes runs its rules once
    int index = 0;
    RuleCheck check;  // "" when fine, else the message (name the keys; ConfigValues::Origin says where)
  };

  // A member's type (what Choice's names stand for).
  template <class F>
  using MemberOf = std::remove_cv_t<std::remove_reference_t<std::invoke_result_t<F&, S&>>>;
  template <class F>
  using Names = std::vector<std::pair<std::string, MemberOf<F>>>;

  explicit KeyTable(std::string name) : name_(std::move(name)) {}

  // int/int64_t/uint64_t/float/double members. An integer member needs a closed range inside its type.
  template <class F>
  KeyTable& Number(std::string path, F field, ConfigRange range, std::string help);
  template <class F>
  KeyTable& Flag(std::string path, F field, std::string help);
  template <class F>
  KeyTable& Text(std::string path, F field, std::string help);
  template <class F>
  KeyTable& TextList(std::string path, F field, std::string help);
  template <class F>
  KeyTable& NumberList(std::string path, F field, ConfigRange element_range, std::string help);
  // A string key with a fixed set of names, each standing for one value of the member (an enum, a bool, a
  // preset struct with operator==, or a string): {{"code", Rule::kCode}, {"paper", Rule::kPaper}}. The default
  // is the name of S{}'s value.
  template <class F>
  KeyTable& Choice(std::string path, F field, Names<F> names, std::string help);
  // A string member that takes one of `names` as it is.
  template <class F>
  KeyTable& OneOf(std::string path, F field, std::vector<std::string> names, std::string help);
  // The last key's default, where the config's default differs from the struct's on purpose.
  KeyTable& Default(ConfigValue value);

  // Fills `field` from a key another table declares (one key feeding two structs). The schema checks the key
  // exists with this type (and, for a choice, the same names).
  template <class F>
  KeyTable& Also(std::string path, F field);
  template <class F>
  KeyTable& Also(std::string path, F field, Names<F> names);
  // The same, taking the key's range, names and default from the table that declares it, so Check holds the
  // member to that declaration too.
  template <class F, class T>
  KeyTable& Also(std::string path, F field, const KeyTable<T>& declared_by);

  // Every key and rule of `sub`, filling the member `field` (a struct of type T).
  template <class F, class T>
  KeyTable& Include(F field, const KeyTable<T>& sub);

  // A rule over several keys, checked after every source is applied.
  KeyTable& Require(RuleCheck check);

  // Fills `out` from a loaded config; every key must be in it (a table missing from DefaultSchema() is a
  // programming error and aborts).
  void Read(const ConfigValues& values, S* out) const;

  // A struct built in code against the declarations: each member's range and names, one value for members one
  // key fills, then the table's rules over the struct's values (StructValues). "" when it passes, else the first
  // problem naming the key: "sim.max_steps = 0 is out of range: must be in [1, 1000000]". A struct Read from a
  // loaded config passes (the loader checked the same declarations).
  std::string Check(const S& s) const;
  // Check as a Status: InvalidArgument with the message, prefixed by "<context>: " when context is not empty.
  Status Validate(const S& s, const std::string& context = "") const;

  const std::string& name() const { return name_; }
  const std::vector<Entry>& entries() const { return entries_; }
  const std::vector<Rule>& rules() const { return rules_; }
  const std::string& error() const { return error_; }  // the first bad declaration, "" when none

 private:
  using Reader = std::function<void(const ConfigValue&, S&)>;
  using Writer = std::function<ConfigValue(const S&)>;

  KeyTable& Add(ConfigType type, std::string path, ConfigRange range, std::vector<std::string> allowed,
                std::string help, bool declares, Reader read, Writer value);
  void Fail(const std::string& message) {
    if (error_.empty()) error_ = name_ + ": " + message;
  }
  template <class F>
  static Reader ValueReader(F field);
  template <class F>
  static Writer ValueWriter(F field);
  template <class F>
  static Reader ChoiceReader(F field, Names<F> names);
  template <class F>
  static Writer ChoiceWriter(F field, Names<F> names);
  template <class F>
  static std::function<bool(const S&)> ChoiceNamed(F field, Names<F> names);
  template <class F>
  static constexpr ConfigType TypeOf();

  std::string name_;
  std::vector<Entry> entries_;
  std::vector<Rule> rules_;
  int own_rules_ = 0;
  std::string error_;
};

// A struct's values by key, as its table maps them: the ConfigValues a table's rules read when KeyTable::Check
// runs them on a struct built in code. Origin is "default" for a value equal to the key's default, else
// "set in code". A key the table does not map is a programming error in the rule (get() aborts naming it).
template <class S>
class StructValues : public ConfigValues {
 public:
  StructValues(const KeyTable<S>& table, const S& s);
  const ConfigValue* Find(const std::string& path) const override;
  std::string Origin(const std::string& path) const override;
  std::string ValueText(const std::string& path) const override;

 private:
  struct Value {
    ConfigValue value;
    const ConfigKey* key = nullptr;  // the entry the value came from (a declaring one when the table has it)
    bool declares = false;
  };
  std::map<std::string, Value> values_;
};

// ---- template implementation ----

template <class T>
T ConfigValues::get(const std::string& path) const {
  const ConfigValue* v = Find(path);
  if (!v) ConfigKeyMisuse(path, "the key is not declared in the schema");
  if constexpr (std::is_same_v<T, bool>) {
    if (auto* b = std::get_if<bool>(v)) return *b;
    ConfigKeyMisuse(path, "the key has another type (expected bool)");
  } else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
    if (auto* d = std::get_if<double>(v)) return static_cast<T>(*d);
    if (auto* i = std::get_if<int64_t>(v)) return static_cast<T>(*i);
    ConfigKeyMisuse(path, "the key has another type (expected double)");
  } else if constexpr (std::is_integral_v<T>) {
    if (auto* i = std::get_if<int64_t>(v)) {
      if (static_cast<int64_t>(static_cast<T>(*i)) != *i)
        ConfigKeyMisuse(path, "the value does not fit the integer type");
      return static_cast<T>(*i);
    }
    ConfigKeyMisuse(path, "the key has another type (expected integer)");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (auto* s = std::get_if<std::string>(v)) return *s;
    ConfigKeyMisuse(path, "the key has another type (expected string)");
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (auto* s = std::get_if<std::vector<std::string>>(v)) return *s;
    ConfigKeyMisuse(path, "the key has another type (expected string list)");
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (auto* s = std::get_if<std::vector<double>>(v)) return *s;
    ConfigKeyMisuse(path, "the key has another type (expected double list)");
  } else {
    static_assert(sizeof(T) == 0, "ConfigValues::get: unsupported type");
  }
}

template <class S>
template <class F>
constexpr ConfigType KeyTable<S>::TypeOf() {
  using M = MemberOf<F>;
  if constexpr (std::is_same_v<M, bool>)
    return ConfigType::kBool;
  else if constexpr (std::is_integral_v<M>)
    return ConfigType::kInt;
  else if constexpr (std::is_floating_point_v<M>)
    return ConfigType::kDouble;
  else if constexpr (std::is_same_v<M, std::string>)
    return ConfigType::kString;
  else if constexpr (std::is_same_v<M, std::vector<std::string>>)
    return ConfigType::kStringList;
  else if constexpr (std::is_same_v<M, std::vector<double>>)
    return ConfigType::kDoubleList;
  else
    static_assert(sizeof(M) == 0, "KeyTable: no config type for this member (use Choice)");
}

template <class S>
template <class F>
typename KeyTable<S>::Reader KeyTable<S>::ValueReader(F field) {
  return [field](const ConfigValue& v, S& s) {
    using M = MemberOf<F>;
    M& m = std::invoke(field, s);
    if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::string> ||
                  std::is_same_v<M, std::vector<std::string>> || std::is_same_v<M, std::vector<double>>) {
      m = std::get<M>(v);
    } else if constexpr (std::is_integral_v<M>) {
      m = static_cast<M>(std::get<int64_t>(v));
    } else {
      m = static_cast<M>(std::holds_alternative<double>(v) ? std::get<double>(v)
                                                           : static_cast<double>(std::get<int64_t>(v)));
    }
  };
}

template <class S>
template <class F>
typename KeyTable<S>::Writer KeyTable<S>::ValueWriter(F field) {
  return [field](const S& s) -> ConfigValue {
    using M = MemberOf<F>;
    const M& m = std::invoke(field, s);
    if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::string> ||
                  std::is_same_v<M, std::vector<std::string>> || std::is_same_v<M, std::vector<double>>) {
      return m;
    } else if constexpr (std::is_integral_v<M>) {
      return static_cast<int64_t>(m);
    } else if constexpr (std::is_same_v<M, float>) {
      return FloatAsShortestDouble(m);
    } else {
      return static_cast<double>(m);
    }
  };
}

template <class S>
template <class F>
typename KeyTable<S>::Reader KeyTable<S>::ChoiceReader(F field, Names<F> names) {
  return [field, names = std::move(names)](const ConfigValue& v, S& s) {
    const std::string& text = std::get<std::string>(v);
    for (const auto& [name, value] : names) {
      if (name == text) {
        std::invoke(field, s) = value;
        return;
      }
    }
    ConfigKeyMisuse(text, "is none of the key's names");
  };
}

template <class S>
template <class F>
typename KeyTable<S>::Writer KeyTable<S>::ChoiceWriter(F field, Names<F> names) {
  // The first name standing for the member's value; "" when none does.
  return [field, names = std::move(names)](const S& s) -> ConfigValue {
    const auto& m = std::invoke(field, s);
    for (const auto& [name, value] : names) {
      if (value == m) return name;
    }
    return std::string();
  };
}

template <class S>
template <class F>
std::function<bool(const S&)> KeyTable<S>::ChoiceNamed(F field, Names<F> names) {
  return [field, names = std::move(names)](const S& s) {
    const auto& m = std::invoke(field, s);
    for (const auto& n : names) {
      if (n.second == m) return true;
    }
    return false;
  };
}

template <class S>
KeyTable<S>& KeyTable<S>::Add(ConfigType type, std::string path, ConfigRange range, std::vector<std::string> allowed,
                              std::string help, bool declares, Reader read, Writer value) {
  Entry e;
  e.key.path = std::move(path);
  e.key.type = type;
  if (declares) e.key.default_value = value(S{});
  e.key.doc = std::move(help);
  e.key.range = range;
  e.key.allowed = std::move(allowed);
  e.key.owner = name_;
  e.declares = declares;
  e.read = std::move(read);
  e.value = std::move(value);
  entries_.push_back(std::move(e));
  return *this;
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Number(std::string path, F field, ConfigRange range, std::string help) {
  using M = MemberOf<F>;
  static_assert(std::is_arithmetic_v<M> && !std::is_same_v<M, bool>, "Number: int, int64_t, uint64_t, float or double");
  if constexpr (std::is_integral_v<M>) {
    constexpr double lo = static_cast<double>(std::numeric_limits<M>::lowest());
    constexpr double hi = static_cast<double>(std::numeric_limits<M>::max());
    if (!range.min || !range.max || *range.min < lo || *range.max > hi ||
        *range.max > static_cast<double>(std::numeric_limits<int64_t>::max())) {
      Fail("key '" + path + "': an integer member needs a closed range inside its type");
    }
  }
  return Add(TypeOf<F>(), std::move(path), range, {}, std::move(help), true, ValueReader(field), ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Flag(std::string path, F field, std::string help) {
  static_assert(std::is_same_v<MemberOf<F>, bool>, "Flag: a bool member");
  return Add(ConfigType::kBool, std::move(path), {}, {}, std::move(help), true, ValueReader(field), ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Text(std::string path, F field, std::string help) {
  static_assert(std::is_same_v<MemberOf<F>, std::string>, "Text: a std::string member");
  return Add(ConfigType::kString, std::move(path), {}, {}, std::move(help), true, ValueReader(field),
             ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::TextList(std::string path, F field, std::string help) {
  static_assert(std::is_same_v<MemberOf<F>, std::vector<std::string>>, "TextList: a std::vector<std::string> member");
  return Add(ConfigType::kStringList, std::move(path), {}, {}, std::move(help), true, ValueReader(field),
             ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::NumberList(std::string path, F field, ConfigRange element_range, std::string help) {
  static_assert(std::is_same_v<MemberOf<F>, std::vector<double>>, "NumberList: a std::vector<double> member");
  return Add(ConfigType::kDoubleList, std::move(path), element_range, {}, std::move(help), true, ValueReader(field),
             ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Choice(std::string path, F field, Names<F> names, std::string help) {
  std::vector<std::string> allowed;
  for (const auto& n : names) allowed.push_back(n.first);
  Writer value = ChoiceWriter(field, names);
  std::function<bool(const S&)> named = ChoiceNamed(field, names);
  // By value, not by the writer's text: "" may be one of the names (dataset.preset).
  if (!named(S{})) Fail("key '" + path + "': the member's default is none of the names");
  Add(ConfigType::kString, std::move(path), {}, std::move(allowed), std::move(help), true,
      ChoiceReader(field, std::move(names)), std::move(value));
  entries_.back().named = std::move(named);
  return *this;
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::OneOf(std::string path, F field, std::vector<std::string> names, std::string help) {
  static_assert(std::is_same_v<MemberOf<F>, std::string>, "OneOf: a std::string member");
  Names<F> same;
  for (auto& n : names) same.emplace_back(n, n);
  return Choice(std::move(path), field, std::move(same), std::move(help));
}

template <class S>
KeyTable<S>& KeyTable<S>::Default(ConfigValue value) {
  if (entries_.empty() || !entries_.back().declares) {
    Fail("Default() must follow a key the table declares");
  } else {
    entries_.back().key.default_value = std::move(value);
  }
  return *this;
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Also(std::string path, F field) {
  return Add(TypeOf<F>(), std::move(path), {}, {}, "", false, ValueReader(field), ValueWriter(field));
}

template <class S>
template <class F>
KeyTable<S>& KeyTable<S>::Also(std::string path, F field, Names<F> names) {
  std::vector<std::string> allowed;
  for (const auto& n : names) allowed.push_back(n.first);
  Add(ConfigType::kString, std::move(path), {}, std::move(allowed), "", false, ChoiceReader(field, names),
      ChoiceWriter(field, names));
  entries_.back().named = ChoiceNamed(field, std::move(names));
  return *this;
}

template <class S>
template <class F, class T>
KeyTable<S>& KeyTable<S>::Also(std::string path, F field, const KeyTable<T>& declared_by) {
  const typename KeyTable<T>::Entry* declared = nullptr;
  for (const auto& e : declared_by.entries()) {
    if (e.declares && e.key.path == path) declared = &e;
  }
  if (!declared) Fail("key '" + path + "': " + declared_by.name() + " does not declare it");
  Also(std::move(path), field);
  if (declared) {
    ConfigKey& key = entries_.back().key;
    key.range = declared->key.range;
    key.allowed = declared->key.allowed;
    key.default_value = declared->key.default_value;
  }
  return *this;
}

template <class S>
template <class F, class T>
KeyTable<S>& KeyTable<S>::Include(F field, const KeyTable<T>& sub) {
  static_assert(std::is_same_v<MemberOf<F>, T>, "Include: the member must be the sub-table's struct");
  if (!sub.error().empty() && error_.empty()) error_ = sub.error();
  for (const auto& e : sub.entries()) {
    Entry copy;
    copy.key = e.key;
    copy.declares = e.declares;
    copy.read = [field, read = e.read](const ConfigValue& v, S& s) { read(v, std::invoke(field, s)); };
    copy.value = [field, value = e.value](const S& s) { return value(std::invoke(field, s)); };
    if (e.named) copy.named = [field, named = e.named](const S& s) { return named(std::invoke(field, s)); };
    entries_.push_back(std::move(copy));
  }
  for (const auto& r : sub.rules()) rules_.push_back({r.owner, r.index, r.check});
  return *this;
}

template <class S>
KeyTable<S>& KeyTable<S>::Require(RuleCheck check) {
  rules_.push_back({name_, own_rules_++, std::move(check)});
  return *this;
}

template <class S>
void KeyTable<S>::Read(const ConfigValues& values, S* out) const {
  for (const auto& e : entries_) {
    const ConfigValue* v = values.Find(e.key.path);
    if (!v)
      ConfigKeyMisuse(e.key.path, ("is not in the schema: add the table " + name_ + " to DefaultSchema()").c_str());
    e.read(*v, *out);
  }
}

template <class S>
std::string KeyTable<S>::Check(const S& s) const {
  const StructValues<S> values(*this, s);
  for (const auto& e : entries_) {
    const std::string& path = e.key.path;
    if (e.named && !e.named(s)) {
      return path + " holds a value none of its names stands for: expected one of " + ConfigNamesText(e.key.allowed);
    }
    const ConfigValue v = e.value(s);
    if (std::string why = CheckConfigValue(e.key, v); !why.empty()) return path + " " + why;
    // One key filling two members (Also): a struct built in code must give both the same value.
    const ConfigValue* first = values.Find(path);
    if (first && *first != v) {
      return path + " = " + ConfigValueText(v) + " in " + e.key.owner + " differs from " + ConfigValueText(*first) +
             " elsewhere in " + name_ + ": one key fills both, they must be equal";
    }
  }
  std::vector<std::pair<std::string, int>> seen;  // a sub-table reached through two includes runs its rules once
  for (const auto& r : rules_) {
    const std::pair<std::string, int> id{r.owner, r.index};
    if (std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
    seen.push_back(id);
    if (std::string why = r.check(values); !why.empty()) return why;
  }
  return "";
}

template <class S>
Status KeyTable<S>::Validate(const S& s, const std::string& context) const {
  std::string why = Check(s);
  if (why.empty()) return Status::Ok();
  return InvalidArgument(context.empty() ? why : context + ": " + why);
}

template <class S>
StructValues<S>::StructValues(const KeyTable<S>& table, const S& s) {
  for (const auto& e : table.entries()) {
    auto it = values_.find(e.key.path);
    if (it == values_.end()) {
      values_.emplace(e.key.path, Value{e.value(s), &e.key, e.declares});
    } else if (e.declares && !it->second.declares) {
      it->second = Value{e.value(s), &e.key, true};  // a declaring entry speaks for the key over an Also of it
    }
  }
}

template <class S>
const ConfigValue* StructValues<S>::Find(const std::string& path) const {
  auto it = values_.find(path);
  return it == values_.end() ? nullptr : &it->second.value;
}

template <class S>
std::string StructValues<S>::Origin(const std::string& path) const {
  auto it = values_.find(path);
  if (it == values_.end()) return "";
  return it->second.value == it->second.key->default_value ? "default" : "set in code";
}

template <class S>
std::string StructValues<S>::ValueText(const std::string& path) const {
  const ConfigValue* v = Find(path);
  return v ? ConfigValueText(*v) : "";
}

}  // namespace bn
