#include "src/scene/semantic_formats.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unordered_map>

#include "src/scene/name_pattern.h"
#include "src/scene/scene_mesh.h"

namespace bn {

namespace {

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Strict integer parse: the whole (trimmed) string must be a base-10 integer that fits int32.
bool ParseInt32(const std::string& text, int32_t* out) {
  std::string s = Trim(text);
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || end != s.c_str() + s.size() || v < INT32_MIN || v > INT32_MAX) return false;
  *out = static_cast<int32_t>(v);
  return true;
}

bool ParseHexColor(const std::string& text, uint32_t* out) {
  std::string s = Trim(text);
  if (s.size() != 6) return false;
  uint32_t v = 0;
  for (char c : s) {
    int d;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      d = c - 'A' + 10;
    else
      return false;
    v = v << 4 | static_cast<uint32_t>(d);
  }
  *out = v;
  return true;
}

Result<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) {
    std::error_code ec;
    return std::filesystem::exists(path, ec) ? IoError(path + ": cannot read file")
                                             : NotFound(path + ": file not found");
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return IoError(path + ": read failed");
  return text;
}

}  // namespace

Result<std::vector<Hm3dSemanticEntry>> ParseHm3dSemanticTxt(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseHm3dSemanticText(text, path);
}

Result<std::vector<Hm3dSemanticEntry>> ParseHm3dSemanticText(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.find("HM3D Semantic Annotations") == std::string::npos) {
    return ParseError(path + ":1: first line must contain \"HM3D Semantic Annotations\"");
  }
  std::vector<Hm3dSemanticEntry> entries;
  std::unordered_map<int32_t, int> line_of_id;
  std::unordered_map<uint32_t, int> line_of_color;
  const std::string expected = " (expected <id>,<RRGGBB>,\"<category>\",<region>)";
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (Trim(line).empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    // The category may contain commas, so split on the quotes first.
    size_t q0 = line.find('"');
    size_t q1 = q0 == std::string::npos ? q0 : line.find('"', q0 + 1);
    if (q1 == std::string::npos || line.find('"', q1 + 1) != std::string::npos) {
      return ParseError(where + "category must be one quoted string" + expected);
    }
    std::string head = line.substr(0, q0);   // "<id>,<hex>,"
    std::string tail = line.substr(q1 + 1);  // ",<region>"
    Hm3dSemanticEntry e;
    e.category = line.substr(q0 + 1, q1 - q0 - 1);
    size_t c0 = head.find(',');
    size_t c1 = c0 == std::string::npos ? c0 : head.find(',', c0 + 1);
    if (c1 == std::string::npos || !Trim(head.substr(c1 + 1)).empty()) {
      return ParseError(where + "expected '<id>,<RRGGBB>,' before the category" + expected);
    }
    if (!ParseInt32(head.substr(0, c0), &e.id) || e.id < 1 || e.id > kMaxObjectId) {
      return ParseError(where + "instance id '" + Trim(head.substr(0, c0)) + "' is not an integer in [1, " +
                        std::to_string(kMaxObjectId) + "]");
    }
    if (!ParseHexColor(head.substr(c0 + 1, c1 - c0 - 1), &e.color)) {
      return ParseError(where + "colour '" + Trim(head.substr(c0 + 1, c1 - c0 - 1)) + "' is not 6 hex digits");
    }
    if (e.color == 0) return ParseError(where + "colour 000000 is reserved for unlabeled geometry");
    std::string region = Trim(tail);
    if (region.empty() || region[0] != ',' || !ParseInt32(region.substr(1), &e.region_id) || e.region_id < -1) {
      return ParseError(where + "region id '" + (region.empty() ? region : region.substr(1)) +
                        "' is not an integer >= -1" + expected);
    }
    auto [id_it, id_new] = line_of_id.emplace(e.id, line_no);
    if (!id_new) {
      return ParseError(where + "instance id " + std::to_string(e.id) + " already defined on line " +
                        std::to_string(id_it->second));
    }
    auto [color_it, color_new] = line_of_color.emplace(e.color, line_no);
    if (!color_new) {
      return ParseError(where + "colour " + Trim(head.substr(c0 + 1, c1 - c0 - 1)) + " already used on line " +
                        std::to_string(color_it->second));
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

std::string Mp3dHouse::CategoryOf(const Object& object) const {
  for (const Category& c : categories) {
    if (c.index == object.category_index) return c.mpcat40_name;
  }
  return "unknown";
}

Result<Mp3dHouse> ParseHouseFile(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseHouseText(text, path);
}

Result<Mp3dHouse> ParseHouseText(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || Trim(line).rfind("ASCII", 0) != 0) {
    return ParseError(path + ":1: first line must be 'ASCII 1.1' (an MP3D .house file)");
  }
  Mp3dHouse house;
  std::unordered_map<int32_t, int> object_line;
  std::vector<std::pair<int, int32_t>> category_refs;  // (line, category index) checked after all C records
  std::vector<std::string> tok;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    std::istringstream ss(line);
    tok.clear();
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.empty() || (tok[0] != "C" && tok[0] != "O")) continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (tok[0] == "C") {
      // C category_index category_mapping_index category_mapping_name mpcat40_index mpcat40_name ...
      Mp3dHouse::Category c;
      int32_t mapping = 0;
      if (tok.size() < 6 || !ParseInt32(tok[1], &c.index) || !ParseInt32(tok[2], &mapping) ||
          !ParseInt32(tok[4], &c.mpcat40_index)) {
        return ParseError(where + "C record must be 'C <index> <mapping index> <name> <mpcat40 index> <mpcat40 name>'");
      }
      c.raw_name = tok[3];
      for (char& ch : c.raw_name) {
        if (ch == '#') ch = ' ';
      }
      c.mpcat40_name = tok[5];
      house.categories.push_back(std::move(c));
    } else {
      // O object_index region_index category_index px py pz ...
      Mp3dHouse::Object o;
      if (tok.size() < 4 || !ParseInt32(tok[1], &o.index) || !ParseInt32(tok[2], &o.region_id) ||
          !ParseInt32(tok[3], &o.category_index) || o.index < 0 || o.index > kMaxObjectId) {
        return ParseError(where + "O record must be 'O <index in [0, " + std::to_string(kMaxObjectId) +
                          "]> <region index> <category index> ...'");
      }
      auto [it, fresh] = object_line.emplace(o.index, line_no);
      if (!fresh) {
        return ParseError(where + "object " + std::to_string(o.index) + " already defined on line " +
                          std::to_string(it->second));
      }
      if (o.category_index >= 0) category_refs.emplace_back(line_no, o.category_index);
      house.objects.push_back(o);
    }
  }
  std::unordered_map<int32_t, int> known;
  for (const auto& c : house.categories) known.emplace(c.index, 0);
  for (auto [line_no, cat] : category_refs) {
    if (!known.count(cat)) {
      return ParseError(path + ":" + std::to_string(line_no) + ": category index " + std::to_string(cat) +
                        " has no C record");
    }
  }
  return house;
}

Result<std::vector<SemanticMapRule>> ParseSemanticMapYaml(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseSemanticMapYamlText(text, path);
}

Result<std::vector<SemanticMapRule>> ParseSemanticMapYamlText(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsSequence()) {
    return ParseError(path + ": expected a list of {pattern: <regex>, category: <name>} entries");
  }
  std::vector<SemanticMapRule> rules;
  for (size_t i = 0; i < root.size(); ++i) {
    const YAML::Node entry = root[i];
    const std::string where =
        path + ":" + std::to_string(entry.Mark().line + 1) + ": entry " + std::to_string(i + 1) + ": ";
    if (!entry.IsMap()) return ParseError(where + "expected a map with 'pattern' and 'category'");
    SemanticMapRule rule;
    bool ignore_case = false, has_pattern = false, has_category = false;
    try {
      for (const auto& kv : entry) {
        const std::string key = kv.first.as<std::string>();
        if (key == "pattern") {
          rule.pattern = kv.second.as<std::string>();
          has_pattern = true;
        } else if (key == "category") {
          rule.category = kv.second.as<std::string>();
          has_category = true;
        } else if (key == "region") {
          rule.region_id = kv.second.as<int32_t>();
        } else if (key == "ignore_case") {
          ignore_case = kv.second.as<bool>();
        } else {
          return ParseError(where + "unknown key '" + key + "' (allowed: pattern, category, region, ignore_case)");
        }
      }
    } catch (const YAML::Exception& e) {
      return ParseError(where + "bad value: " + e.msg);
    }
    if (!has_pattern) return ParseError(where + "missing 'pattern'");
    // std::regex compiles recursively: a bounded pattern keeps it off the end of the stack.
    if (rule.pattern.size() > kMaxPatternLength) {
      return ParseError(where + "pattern is longer than " + std::to_string(kMaxPatternLength) + " characters");
    }
    if (!has_category || rule.category.empty()) return ParseError(where + "missing 'category'");
    Result<std::regex> regex = CompileNamePattern(rule.pattern, ignore_case);
    if (!regex.ok()) return ParseError(where + "invalid regex \"" + rule.pattern + "\": " + regex.status().message());
    rule.regex = std::move(*regex);
    rules.push_back(std::move(rule));
  }
  return rules;
}

int FirstMatchingRule(const std::vector<SemanticMapRule>& rules, const std::string& node_name) {
  // A node name comes from the scene file: only its first kMaxMatchedNameLength characters are matched.
  const std::string name =
      node_name.size() > kMaxMatchedNameLength ? node_name.substr(0, kMaxMatchedNameLength) : node_name;
  for (size_t i = 0; i < rules.size(); ++i) {
    if (std::regex_search(name, rules[i].regex)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace bn
