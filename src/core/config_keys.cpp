#include "src/core/config_keys.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "src/core/python_float.h"

namespace bn {

const char* ConfigTypeName(ConfigType type) {
  switch (type) {
    case ConfigType::kBool: return "a boolean (true/false)";
    case ConfigType::kInt: return "an integer";
    case ConfigType::kDouble: return "a number";
    case ConfigType::kString: return "a string";
    case ConfigType::kStringList: return "a list of strings";
    case ConfigType::kDoubleList: return "a list of numbers";
  }
  return "a value";
}

bool ConfigRange::Contains(double v) const {
  if (std::isnan(v)) return false;
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string ConfigNumberText(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s;
  if (!AppendPythonFloat(&s, v)) return "nan";
  // Integral values read better without ".0" in ranges and messages: "[1, 100000]".
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

std::string ConfigNamesText(const std::vector<std::string>& names) {
  std::string list;
  for (size_t k = 0; k < names.size(); ++k) list += (k ? ", " : "") + names[k];
  return list;
}

std::string ConfigRange::ToString() const {
  std::string s = (min && !min_open) ? "[" : "(";
  s += min ? ConfigNumberText(*min) : "-inf";
  s += ", ";
  s += max ? ConfigNumberText(*max) : "inf";
  s += (max && !max_open) ? "]" : ")";
  return s;
}

std::string ConfigValueText(const ConfigValue& v) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      std::string s;
      return AppendPythonFloat(&s, d) ? s : "nan";
    }
    std::string operator()(const std::string& s) const { return s.empty() ? "\"\"" : s; }
    std::string operator()(const std::vector<std::string>& l) const {
      std::string s = "[";
      for (size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + l[i];
      return s + "]";
    }
    std::string operator()(const std::vector<double>& l) const {
      std::string s = "[";
      for (size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + (*this)(l[i]);
      return s + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::string CheckConfigValue(const ConfigKey& key, const ConfigValue& v) {
  auto out_of_range = [&](double x) {
    return "= " + ConfigNumberText(x) + " is out of range: must be in " + key.range.ToString();
  };
  if (auto* i = std::get_if<int64_t>(&v)) {
    if (!key.range.Contains(static_cast<double>(*i))) return out_of_range(static_cast<double>(*i));
  } else if (auto* d = std::get_if<double>(&v)) {
    if (!key.range.Contains(*d)) return out_of_range(*d);
  } else if (auto* l = std::get_if<std::vector<double>>(&v)) {
    for (double x : *l) {
      if (!key.range.Contains(x))
        return "has an element " + ConfigNumberText(x) + " out of range: each must be in " + key.range.ToString();
    }
  } else if (auto* s = std::get_if<std::string>(&v)) {
    if (!key.allowed.empty() && std::find(key.allowed.begin(), key.allowed.end(), *s) == key.allowed.end()) {
      return "= '" + *s + "' is not allowed: expected one of " + ConfigNamesText(key.allowed);
    }
  }
  return "";
}

void ConfigKeyMisuse(const std::string& path, const char* problem) {
  std::fprintf(stderr, "config key '%s': programming error: %s\n", path.c_str(), problem);
  std::abort();
}

double FloatAsShortestDouble(float v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf) - 1, v);
  *res.ptr = '\0';
  return std::strtod(buf, nullptr);
}

}  // namespace bn
