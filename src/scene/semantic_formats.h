#pragma once
// Parsers for the semantic side files: HM3D `.semantic.txt`, MP3D `.house`, and our YAML node-name map.
// Used once at scene load; errors name the file and the line (or YAML entry). Thread-safe.
#include <cstdint>
#include <regex>
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn {

// One line of an HM3D `<id>.semantic.txt`: `<id>,<RRGGBB>,"<raw category>",<region>`.
struct Hm3dSemanticEntry {
  int32_t id = 0;        // instance id (>= 1; 0 is HM3D's implicit "Unknown")
  uint32_t color = 0;    // R << 16 | G << 8 | B, never 0 (black means unlabeled)
  std::string category;  // raw category, may contain commas
  int32_t region_id = -1;
};

// Ids (in [1, kMaxObjectId]) and colours are unique. The first line must contain "HM3D Semantic Annotations";
// blank lines are skipped.
Result<std::vector<Hm3dSemanticEntry>> ParseHm3dSemanticTxt(const std::string& path);
// The same from the file's text; `path` names it in messages (as for each *Text parser below).
Result<std::vector<Hm3dSemanticEntry>> ParseHm3dSemanticText(const std::string& text, const std::string& path);

// The parts of an MP3D `.house` file (ASCII 1.1) that semantics need.
struct Mp3dHouse {
  struct Category {
    int32_t index = -1;
    std::string raw_name;  // '#' replaced by ' '
    int32_t mpcat40_index = -1;
    std::string mpcat40_name;
  };
  struct Object {
    int32_t index = -1;
    int32_t region_id = -1;
    int32_t category_index = -1;  // -1: no category
  };
  std::vector<Category> categories;  // C records, in file order
  std::vector<Object> objects;       // O records, in file order
  // mpcat40 name of an object's category, "unknown" when it has none.
  std::string CategoryOf(const Object& object) const;
};

// Reads C and O records (others are skipped). Object indices (in [0, kMaxObjectId]) are unique and every
// category index refers to a C record.
Result<Mp3dHouse> ParseHouseFile(const std::string& path);
Result<Mp3dHouse> ParseHouseText(const std::string& text, const std::string& path);

// One entry of a YAML semantic map. The file is a list of maps:
//   - pattern: "^Chair"     # ECMAScript regex, searched in the node name (anchor with ^...$)
//     category: chair
//     region: 2             # [opt] region id, default -1
//     ignore_case: true     # [opt] default false
struct SemanticMapRule {
  std::string pattern;
  std::string category;
  int32_t region_id = -1;
  std::regex regex;
};

// Unknown keys, missing pattern/category, invalid regexes and patterns longer than kMaxPatternLength are errors
// naming the entry (1-based) and line.
constexpr size_t kMaxPatternLength = 512;
constexpr size_t kMaxMatchedNameLength = 1024;
Result<std::vector<SemanticMapRule>> ParseSemanticMapYaml(const std::string& path);
Result<std::vector<SemanticMapRule>> ParseSemanticMapYamlText(const std::string& text, const std::string& path);

// Index of the first rule whose pattern occurs in `node_name` (its first kMaxMatchedNameLength characters), or -1.
int FirstMatchingRule(const std::vector<SemanticMapRule>& rules, const std::string& node_name);

}  // namespace bn
