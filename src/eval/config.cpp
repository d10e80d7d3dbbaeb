#include "src/eval/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "src/data/gzip.h"
#include "src/data/json_writer.h"
#include "src/eval/instructnav_setup.h"
#include "src/eval/perception_setup.h"
#include "src/eval/shf_setup.h"

namespace bn {

namespace fs = std::filesystem;

// =========================================================================================================
// Schema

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

namespace {

std::string NumberText(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s;
  if (!AppendPythonFloat(&s, v)) return "nan";
  // Integral values read better without ".0" in ranges and messages: "[1, 100000]".
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

std::string ValueToText(const ConfigValue& v) {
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

// "" when the value satisfies the key's range / allowed list, else what is wrong ("is out of range ...").
std::string CheckValue(const ConfigKey& key, const ConfigValue& v) {
  auto out_of_range = [&](double x) {
    return "= " + NumberText(x) + " is out of range: must be in " + key.range.ToString();
  };
  if (auto* i = std::get_if<int64_t>(&v)) {
    if (!key.range.Contains(static_cast<double>(*i))) return out_of_range(static_cast<double>(*i));
  } else if (auto* d = std::get_if<double>(&v)) {
    if (!key.range.Contains(*d)) return out_of_range(*d);
  } else if (auto* l = std::get_if<std::vector<double>>(&v)) {
    for (double x : *l) {
      if (!key.range.Contains(x)) return "has an element " + NumberText(x) + " out of range: each must be in " + key.range.ToString();
    }
  } else if (auto* s = std::get_if<std::string>(&v)) {
    if (!key.allowed.empty() && std::find(key.allowed.begin(), key.allowed.end(), *s) == key.allowed.end()) {
      std::string list;
      for (size_t k = 0; k < key.allowed.size(); ++k) list += (k ? ", " : "") + key.allowed[k];
      return "= '" + *s + "' is not allowed: expected one of " + list;
    }
  }
  return "";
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

bool ConfigRange::Contains(double v) const {
  if (std::isnan(v)) return false;
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string ConfigRange::ToString() const {
  std::string s = (min && !min_open) ? "[" : "(";
  s += min ? NumberText(*min) : "-inf";
  s += ", ";
  s += max ? NumberText(*max) : "inf";
  s += (max && !max_open) ? "]" : ")";
  return s;
}

void ConfigSchema::Fail(const std::string& message) {
  if (status_.ok()) status_ = Internal("config schema: " + message);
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
  if (std::string why = CheckValue(key, key.default_value); !why.empty()) {
    Fail("key '" + key.path + "': the default " + why);
    return *this;
  }
  index_[key.path] = keys_.size();
  keys_.push_back(std::move(key));
  return *this;
}

ConfigSchema& ConfigSchema::Bool(const std::string& path, bool default_value, const std::string& doc) {
  return Add({path, ConfigType::kBool, default_value, doc, {}, {}});
}
ConfigSchema& ConfigSchema::Int(const std::string& path, int64_t default_value, ConfigRange range, const std::string& doc) {
  return Add({path, ConfigType::kInt, default_value, doc, range, {}});
}
ConfigSchema& ConfigSchema::Double(const std::string& path, double default_value, ConfigRange range,
                                   const std::string& doc) {
  return Add({path, ConfigType::kDouble, default_value, doc, range, {}});
}
ConfigSchema& ConfigSchema::String(const std::string& path, const std::string& default_value, const std::string& doc) {
  return Add({path, ConfigType::kString, default_value, doc, {}, {}});
}
ConfigSchema& ConfigSchema::Enum(const std::string& path, const std::string& default_value,
                                 std::vector<std::string> allowed, const std::string& doc) {
  if (allowed.empty()) {
    Fail("key '" + path + "': an enum needs allowed values");
    return *this;
  }
  return Add({path, ConfigType::kString, default_value, doc, {}, std::move(allowed)});
}
ConfigSchema& ConfigSchema::StringList(const std::string& path, std::vector<std::string> default_value,
                                       const std::string& doc) {
  return Add({path, ConfigType::kStringList, std::move(default_value), doc, {}, {}});
}
ConfigSchema& ConfigSchema::DoubleList(const std::string& path, std::vector<double> default_value,
                                       ConfigRange element_range, const std::string& doc) {
  return Add({path, ConfigType::kDoubleList, std::move(default_value), doc, element_range, {}});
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

std::string ConfigSchema::MarkdownTable() const {
  std::string s = "| key | type | default | allowed | description |\n|---|---|---|---|---|\n";
  for (const auto& k : keys_) {
    std::string allowed;
    if (!k.allowed.empty()) {
      for (size_t i = 0; i < k.allowed.size(); ++i) allowed += (i ? ", " : "") + k.allowed[i];
    } else if (k.type == ConfigType::kInt || k.type == ConfigType::kDouble || k.type == ConfigType::kDoubleList) {
      if (k.range.min || k.range.max) allowed = k.range.ToString();
    }
    const char* type = k.type == ConfigType::kBool     ? "bool"
                       : k.type == ConfigType::kInt    ? "int"
                       : k.type == ConfigType::kDouble ? "double"
                       : k.type == ConfigType::kString ? (k.allowed.empty() ? "string" : "enum")
                       : k.type == ConfigType::kStringList ? "string list"
                                                            : "number list";
    s += "| `" + k.path + "` | " + type + " | `" + ValueToText(k.default_value) + "` | " + allowed + " | " + k.doc + " |\n";
  }
  return s;
}

// =========================================================================================================
// The keys of the modules that exist so far.

void AddDatasetConfigKeys(ConfigSchema& s) {
  s.String("dataset.path", "data/proc-val",
           "our layout's root: scenes/<id>/<id>.glb and episodes/<split>/<split>.json.gz (relative paths are "
           "relative to the working folder)");
  s.String("dataset.split", "val", "split name: episodes/<split>/<split>.json.gz; replaces {split} in dataset.episodes");
  s.String("dataset.scenes_dir", "",
           "habitat scenes folder that scene_id is joined onto (a leading data/scene_datasets/ is stripped); "
           "empty: <dataset.path>/scenes, or scene_id as is when dataset.episodes is set");
  s.String("dataset.episodes", "",
           "split file of a habitat install, e.g. data/datasets/objectnav/hm3d/v1/{split}/{split}.json.gz; "
           "empty: use dataset.path");
  s.Int("dataset.episodes_per_scene", 0, ConfigRange::Closed(0, 1000000000),
        "only the first N episodes of each scene, in file order (the paper's reduced splits: 10 per HM3D scene); "
        "--episodes then takes the first of those; 0 = all");
  s.Bool("dataset.allow_outside_paths", false,
         "read scene and content files whose paths (scene_id, content_scenes_path) resolve outside the dataset's "
         "folders; off: such an episode is an error row, such a content file a load error");
  s.Check([](const ConfigTree& c) -> std::string {
    if (c.get<std::string>("dataset.split").empty()) return "dataset.split (" + c.Origin("dataset.split") + ") must not be empty";
    if (c.get<std::string>("dataset.path").empty() && c.get<std::string>("dataset.episodes").empty()) {
      return "dataset.path and dataset.episodes are both empty: set one of them";
    }
    return "";
  });
}

void AddSimConfigKeys(ConfigSchema& s) {
  s.Int("sim.max_steps", 500, ConfigRange::Closed(1, 1000000), "actions per episode, STOP included (habitat: 500)");
  s.Double("sim.forward_step_m", 0.25, ConfigRange::OpenClosed(0, 10), "MOVE_FORWARD distance (the paper's text says 0.20; the code uses 0.25)");
  s.Double("sim.turn_angle_deg", 30, ConfigRange::OpenClosed(0, 180), "TURN_LEFT / TURN_RIGHT angle");
  s.Double("sim.success_distance_m", 0.25, ConfigRange::OpenClosed(0, 100),
           "success: STOP with geodesic distance to a goal view point below this (habitat's ObjectNav: 0.1)");
  s.Int("sim.seed", 0, ConfigRange::Closed(0, 9007199254740992.0), "run seed for every CounterRng stream");
}

void AddCameraConfigKeys(ConfigSchema& s) {
  s.Int("camera.width", 640, ConfigRange::Closed(1, 8192), "image width, pixels");
  s.Int("camera.height", 480, ConfigRange::Closed(1, 8192), "image height, pixels");
  s.Double("camera.hfov_deg", 79, ConfigRange::Open(0, 180), "horizontal field of view");
  s.Double("camera.height_m", 0.88, ConfigRange::Closed(0, 10), "camera height above the agent base");
  s.Double("camera.min_depth_m", 0.5, ConfigRange::ClosedOpen(0, 1000), "depth is clipped to [min, max]");
  s.Double("camera.max_depth_m", 5.0, ConfigRange::OpenClosed(0, 1000), "depth is clipped to [min, max]");
  s.Check([](const ConfigTree& c) -> std::string {
    if (c.get<double>("camera.min_depth_m") < c.get<double>("camera.max_depth_m")) return "";
    return "camera.min_depth_m (" + c.ValueText("camera.min_depth_m") + ", " + c.Origin("camera.min_depth_m") +
           ") must be less than camera.max_depth_m (" + c.ValueText("camera.max_depth_m") + ", " +
           c.Origin("camera.max_depth_m") + ")";
  });
}

void AddNavmeshConfigKeys(ConfigSchema& s) {
  s.Double("navmesh.cell_size_m", 0.05, ConfigRange::OpenClosed(0, 1), "Recast cell size (habitat default 0.05)");
  s.Double("navmesh.cell_height_m", 0.2, ConfigRange::OpenClosed(0, 1), "Recast cell height (habitat default 0.2; HM3D v2 episodes used 0.05)");
  s.Double("navmesh.agent_radius_m", 0.18, ConfigRange::Closed(0, 5), "agent radius (ObjectNav: 0.18)");
  s.Double("navmesh.agent_height_m", 0.88, ConfigRange::OpenClosed(0, 10), "agent height (ObjectNav: 0.88)");
  s.Double("navmesh.agent_max_climb_m", 0.2, ConfigRange::Closed(0, 5), "highest step the agent climbs");
  s.Double("navmesh.agent_max_slope_deg", 45, ConfigRange::ClosedOpen(0, 90), "steepest walkable slope");
}

void AddPolicyConfigKeys(ConfigSchema& s) {
  s.Enum("policy.name", "fpe", {"fpe", "shf", "lfg", "instructnav_gt", "oracle", "random"},
         "which policy drives the agent");
}

void AddEvalConfigKeys(ConfigSchema& s) {
  s.Int("eval.batch", 32, ConfigRange::Closed(1, 65536), "episodes in flight at once");
  s.Int("eval.threads", 0, ConfigRange::Closed(0, 4096), "worker threads; 0 = all hardware threads");
}

void AddFpeConfigKeys(ConfigSchema& s) {
  // map.*: the per-episode map (seed-code-facts §2-§4).
  s.Double("map.resolution_m", 0.05, ConfigRange::OpenClosed(0, 1),
           "fine map cell and per-frame voxel size (the seed's --mapper_resolution)");
  s.Double("map.grid_resolution_m", 0.2, ConfigRange::OpenClosed(0, 5),
           "frontier/planning grid cell and per-frame navigable voxel (the seed's --path_resolution)");
  s.Double("map.margin_m", 0.5, ConfigRange::Closed(0, 100), "fine grid margin around the scene's mesh bounds");
  s.Double("map.max_extent_m", 50, ConfigRange::Closed(1, 10000),
           "largest fine grid side; a bigger scene gets a window of this size around the start");
  s.Int("map.pixel_stride", 1, ConfigRange::Closed(1, 64), "back-project every n-th row and column (1 = every pixel, the seed)");
  s.Enum("map.height_bands", "scrutinized", {"scrutinized", "instructnav"},
         "navigable height thresholds: the paper's code (seeds < floor+0.4, band < floor+0.3) or original InstructNav");
  s.Double("map.object_min_area_fraction", 0.001, ConfigRange::Closed(0, 1),
           "a GT instance counts in a frame above this fraction of the image ...");
  s.Int("map.object_min_points", 10, ConfigRange::Closed(1, 100000000), "... and with at least this many valid-depth pixels");
  s.Bool("map.track_target_only", false,
         "only goal-class instances enter the object memory (the seed's --track_target_only; FPE acts the same either way)");
  s.StringList("map.ignored_categories", {"unknown", "wall", "ceiling", "floor", "stairs", "beam", "book"},
               "GT categories the perception ignores");
  // policy.*: the FPE plan, state machine and controller (seed-code-facts §5-§7).
  s.Enum("policy.frontier", "code", {"code", "paper"},
         "frontiers: outer contour of the navigable blobs minus dilated obstacles (code) or explored/unknown boundary (paper)");
  s.Enum("policy.normalization", "code", {"code", "paper"}, "distance normalisation: (d-min)/(max-min+1e-6) (code) or d/max (paper)");
  s.Enum("policy.fusion", "code", {"code", "paper"},
         "value fusion: (S+A+H)/3 clipped to [0.1, 1] and masked (code) or the sum A+H, masked (paper)");
  s.Bool("policy.value_maps.semantic", true, "normal plans fuse the semantic map S (off: S contributes nothing)");
  s.Bool("policy.value_maps.action", true, "normal plans fuse the action map A (off: no action preference, an empty AVM)");
  s.Bool("policy.value_maps.trajectory", true,
         "normal plans fuse the trajectory map H (off with policy.name: shf = LFG as the paper describes it)");
  s.Bool("policy.value_maps.intuition", true, "InstructNav-GT's normal plans fuse the intuition map I");
  s.Bool("policy.value_maps.obstacle_mask", true, "normal plans zero V where the obstacle mask is set");
  s.Bool("policy.value_maps.clip", true, "normal plans clip V to [0.1, 1] (policy.fusion: code)");
  s.Enum("policy.value_maps.divisor", "code", {"code", "active"},
         "V = sum / 3 (4 with the intuition map), as the code, or / the number of maps switched on");
  s.Double("policy.r_fpe_m", 0.2, ConfigRange::OpenClosed(0, 100), "FPE action map radius r_FPE");
  s.Double("policy.semantic_radius_m", 1.5, ConfigRange::OpenClosed(0, 100), "semantic map radius of a normal plan");
  s.Double("policy.approach_radius_m", 0.1, ConfigRange::OpenClosed(0, 100), "semantic map radius of the approach plan");
  s.Double("policy.obstacle_clearance_m", 0.25, ConfigRange::OpenClosed(0, 10), "obstacle mask: 3-D clearance");
  s.Enum("policy.astar_heuristic", "octile_min_weight", {"octile_min_weight", "octile_node_weight", "octile", "zero"},
         "A* heuristic (python-pathfinding 1.0.x: octile x min walkable weight)");
  s.Int("policy.scan_turns", 12, ConfigRange::Closed(0, 1000), "right turns before the first plan (a replan turns one more)");
  s.Double("policy.replan_distance_m", 3.0, ConfigRange::OpenClosed(0, 1000), "replan after moving this far from the last plan");
  s.Double("policy.waypoint_advance_m", 0.6, ConfigRange::OpenClosed(0, 100), "advance the waypoint inside this distance");
  s.Double("policy.goal_radius_m", 0.5, ConfigRange::OpenClosed(0, 100), "the controller's STOP radius around the waypoint");
  s.Enum("policy.controller", "gt_follower", {"gt_follower", "map"},
         "low-level control: habitat's greedy follower on the GT navmesh (the code; privileged) or A* on the own map");
  s.Double("policy.heading_tolerance_deg", 15, ConfigRange::Open(0, 180), "map controller: move forward within this heading error");
  s.Int("policy.max_collisions_per_plan", 8, ConfigRange::Closed(0, 1000000), "map controller: more collisions since a plan = failure");
  s.Double("policy.bump_radius_m", 0.1, ConfigRange::Closed(0, 5), "map controller: obstacle disc marked at a collision");
  s.Check([](const ConfigTree& c) -> std::string {
    if (c.get<double>("map.grid_resolution_m") >= c.get<double>("map.resolution_m")) return "";
    return "map.grid_resolution_m (" + c.ValueText("map.grid_resolution_m") + ", " + c.Origin("map.grid_resolution_m") +
           ") must be >= map.resolution_m (" + c.ValueText("map.resolution_m") + ", " + c.Origin("map.resolution_m") + ")";
  });
}

ConfigSchema DefaultSchema() {
  ConfigSchema s;
  AddDatasetConfigKeys(s);
  AddSimConfigKeys(s);
  AddCameraConfigKeys(s);
  AddNavmeshConfigKeys(s);
  AddPolicyConfigKeys(s);
  AddEvalConfigKeys(s);
  AddFpeConfigKeys(s);
  AddShfConfigKeys(s);
  AddInstructNavConfigKeys(s);
  AddPerceptionConfigKeys(s);
  // Other modules: add one line per module here, e.g. AddLlmConfigKeys(s);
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
  return v ? ValueToText(*v) : "";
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

void ConfigTree::Misuse(const std::string& path, const char* wanted) const {
  std::fprintf(stderr, "ConfigTree::get(\"%s\"): programming error: %s (expected %s)\n", path.c_str(),
               Find(path) ? "the key has another type" : "the key is not declared in the schema", wanted);
  std::abort();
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
  return root.dump(indent);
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
    case fs::file_type::character: return "config file " + path + " is a character device (such as /dev/null), not a file";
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

// Converts a YAML node to the key's type and checks its range. `where` is "<file>:<line>" or "--set <arg>".
Result<ConfigValue> ConvertNode(const YAML::Node& node, const ConfigKey& key, const std::string& where) {
  auto wrong = [&](const std::string& got) {
    return InvalidArgument(where + ": " + key.path + " = " + got + " has the wrong type: expected " + ConfigTypeName(key.type));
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
      value = node.Scalar();
      break;
    case ConfigType::kStringList: {
      if (!node.IsSequence()) return wrong(NodeKind(node));
      std::vector<std::string> list;
      for (const auto& e : node) {
        if (!e.IsScalar()) return wrong("a list holding " + NodeKind(e));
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
  if (std::string why = CheckValue(key, value); !why.empty()) return InvalidArgument(where + ": " + key.path + " " + why);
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
    if (k.path.compare(0, section.size() + 1, section + ".") == 0 && n++ < 3) list += (list.empty() ? "" : ", ") + k.path;
  }
  return list + (n > 3 ? ", ..." : "");
}

struct Loader {
  const ConfigSchema& schema;
  ConfigTree tree;
  std::vector<std::string> files;   // applied, in order
  std::vector<std::string> chain;   // canonical paths of the includes being read (cycle check)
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
      const YAML::Node& v = it->second;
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
        return InvalidArgument(where + ": '" + path + "' is a section; set one of its keys (" + SectionKeys(schema, path) + ")");
      }
      return InvalidArgument(where + ": " + UnknownKeyMessage(schema, path));
    }
    YAML::Node node;
    const std::string value = Trim(text);
    const bool quoted = value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front();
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

}  // namespace

Result<ConfigTree> LoadConfigFromString(const std::string& yaml_text, const std::string& virtual_path,
                                        const std::vector<std::string>& overrides, const ConfigSchema& schema) {
  if (!schema.status().ok()) return schema.status();
  Loader loader{schema, {}, {}, {}, {}, {}};
  for (const auto& key : schema.keys()) loader.tree.SetValue(key.path, key.default_value, "default");
  if (!virtual_path.empty() || !yaml_text.empty()) {
    BN_RETURN_IF_ERROR(loader.ApplyText(yaml_text, virtual_path.empty() ? "<config>" : virtual_path));
  }
  for (const auto& arg : overrides) BN_RETURN_IF_ERROR(loader.ApplyOverride(arg));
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
  const std::string split = config.get<std::string>("dataset.split");
  const std::string scenes_dir = config.get<std::string>("dataset.scenes_dir");
  std::string episodes = config.get<std::string>("dataset.episodes");
  if (!episodes.empty()) {
    for (size_t pos = episodes.find("{split}"); pos != std::string::npos; pos = episodes.find("{split}", pos + split.size())) {
      episodes.replace(pos, 7, split);
    }
    return {episodes, scenes_dir};
  }
  DatasetPaths paths = LayoutPaths(config.get<std::string>("dataset.path"), split);
  if (!scenes_dir.empty()) paths.scenes_dir = scenes_dir;
  return paths;
}

}  // namespace bn
