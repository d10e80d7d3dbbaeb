#include "src/scene/scene_record.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace bn {

namespace fs = std::filesystem;

namespace {

// YAML single-quoted scalar: always safe for paths and regexes.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string QuotedList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + Quote(items[i]);
  return out + "]";
}

std::string Where(const std::string& path, const YAML::Node& node) {
  return path + ":" + std::to_string(node.Mark().line + 1);
}

Result<std::vector<std::string>> StringList(const YAML::Node& node, const std::string& where, const char* key) {
  if (!node.IsSequence()) return InvalidArgument(where + ": '" + key + "' must be a list of strings");
  std::vector<std::string> out;
  for (const auto& e : node) {
    if (!e.IsScalar()) return InvalidArgument(where + ": '" + key + "' must be a list of strings");
    out.push_back(e.Scalar());
  }
  return out;
}

}  // namespace

std::string SceneRecordPathFor(const std::string& split_file) {
  fs::path p(split_file);
  std::string name = p.filename().string();
  for (const char* ext : {".json.gz", ".json"}) {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      name.resize(name.size() - e.size());
      break;
    }
  }
  return (p.parent_path() / (name + ".scenes.yaml")).string();
}

std::string SceneRecordsToYaml(const std::vector<SceneRecord>& records) {
  std::ostringstream out;
  out << "# Written by batchnav gen-episodes: how each scene of this split was loaded when its episodes were made.\n"
         "# batchnav eval applies it (scene.up, scene.scale, scene.remove, navmesh.non_walkable set in an eval\n"
         "# config replace it). Up axis and scale are also in <stem>.stage_config.json beside each scene, and the\n"
         "# semantics are linked beside it under the names Habitat looks for.\n"
         "scenes:\n";
  char scale[32];
  for (const SceneRecord& r : records) {
    std::snprintf(scale, sizeof(scale), "%.9g", static_cast<double>(r.options.scale));
    out << "  - scene_id: " << Quote(r.scene_id) << "\n"
        << "    source: " << Quote(r.source) << "\n"
        << "    semantics: " << Quote(r.semantics) << "\n"
        << "    semantics_source: " << Quote(r.semantics_source) << "\n"
        << "    up: " << UpAxisName(r.options.up_axis) << "\n"
        << "    up_source: " << Quote(r.up_source) << "\n"
        << "    scale: " << scale << "   # 0 = the stage config's\n"
        << "    scale_source: " << Quote(r.scale_source) << "\n"
        << "    remove: " << QuotedList(r.options.remove) << "\n"
        << "    non_walkable: " << QuotedList(r.options.non_walkable) << "\n"
        << "    files: " << QuotedList(r.files) << "\n";
  }
  return out.str();
}

Status WriteSceneRecords(const std::string& path, const std::vector<SceneRecord>& records) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << SceneRecordsToYaml(records);
  if (!out.good()) return IoError(path + ": cannot write");
  return Status::Ok();
}

Result<std::vector<SceneRecord>> ReadSceneRecords(const std::string& path) {
  std::vector<SceneRecord> records;
  std::error_code ec;
  if (!fs::exists(path, ec)) return records;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML does not parse: " + e.msg);
  }
  if (root.IsNull()) return records;
  if (!root.IsMap() || !root["scenes"] || !root["scenes"].IsSequence()) {
    return InvalidArgument(path + ": expected a map with a list 'scenes'");
  }
  std::set<std::string> seen;
  for (const auto& entry : root["scenes"]) {
    const std::string where = Where(path, entry);
    if (!entry.IsMap()) return InvalidArgument(where + ": each scene is a map");
    SceneRecord r;
    try {
      for (auto it = entry.begin(); it != entry.end(); ++it) {
        const std::string key = it->first.Scalar();
        const YAML::Node v = it->second;  // a copy: it->second lives in a proxy that dies with the statement
        const std::string at = Where(path, it->first);
        if (key == "remove" || key == "non_walkable" || key == "files") {
          BN_ASSIGN_OR_RETURN(std::vector<std::string> list, StringList(v, at, key.c_str()));
          (key == "remove" ? r.options.remove : key == "files" ? r.files : r.options.non_walkable) = std::move(list);
          continue;
        }
        if (!v.IsScalar()) return InvalidArgument(at + ": '" + key + "' must be a single value");
        const std::pair<const char*, std::string*> texts[] = {
            {"scene_id", &r.scene_id},   {"source", &r.source},
            {"semantics", &r.semantics}, {"semantics_source", &r.semantics_source},
            {"up_source", &r.up_source}, {"scale_source", &r.scale_source}};
        std::string* text = nullptr;
        for (const auto& [name, field] : texts) {
          if (key == name) text = field;
        }
        if (text != nullptr) {
          *text = v.Scalar();
        } else if (key == "up") {
          auto up = ParseUpAxis(v.Scalar());
          if (!up.ok()) return InvalidArgument(at + ": " + up.status().message());
          r.options.up_axis = *up;
        } else if (key == "scale") {
          r.options.scale = v.as<float>();
          if (!(r.options.scale >= 0)) return InvalidArgument(at + ": 'scale' must be >= 0");
        } else {
          return InvalidArgument(at + ": unknown key '" + key + "'");
        }
      }
    } catch (const YAML::Exception& e) {
      return InvalidArgument(where + ": " + e.msg);
    }
    if (r.scene_id.empty()) return InvalidArgument(where + ": a scene needs 'scene_id'");
    if (!seen.insert(r.scene_id).second)
      return InvalidArgument(where + ": scene_id '" + r.scene_id + "' is listed twice");
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace bn
