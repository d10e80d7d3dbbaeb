#include "src/nav/navmesh_settings.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "src/core/config_keys.h"

namespace bn {

namespace {

// One row per field: both spellings and where it lives. Floats and bools are separate member pointers.
struct FieldInfo {
  const char* snake;
  const char* camel;
  float NavMeshSettings::*f = nullptr;
  bool NavMeshSettings::*b = nullptr;
};

const FieldInfo kFields[] = {
    {"cell_size_m", "cellSize", &NavMeshSettings::cell_size_m},
    {"cell_height_m", "cellHeight", &NavMeshSettings::cell_height_m},
    {"agent_height_m", "agentHeight", &NavMeshSettings::agent_height_m},
    {"agent_radius_m", "agentRadius", &NavMeshSettings::agent_radius_m},
    {"agent_max_climb_m", "agentMaxClimb", &NavMeshSettings::agent_max_climb_m},
    {"agent_max_slope_deg", "agentMaxSlope", &NavMeshSettings::agent_max_slope_deg},
    {"region_min_size", "regionMinSize", &NavMeshSettings::region_min_size},
    {"region_merge_size", "regionMergeSize", &NavMeshSettings::region_merge_size},
    {"edge_max_len", "edgeMaxLen", &NavMeshSettings::edge_max_len},
    {"edge_max_error", "edgeMaxError", &NavMeshSettings::edge_max_error},
    {"verts_per_poly", "vertsPerPoly", &NavMeshSettings::verts_per_poly},
    {"detail_sample_dist", "detailSampleDist", &NavMeshSettings::detail_sample_dist},
    {"detail_sample_max_error", "detailSampleMaxError", &NavMeshSettings::detail_sample_max_error},
    {"filter_low_hanging_obstacles", "filterLowHangingObstacles", nullptr,
     &NavMeshSettings::filter_low_hanging_obstacles},
    {"filter_ledge_spans", "filterLedgeSpans", nullptr, &NavMeshSettings::filter_ledge_spans},
    {"filter_walkable_low_height_spans", "filterWalkableLowHeightSpans", nullptr,
     &NavMeshSettings::filter_walkable_low_height_spans},
    {"include_static_objects", "includeStaticObjects", nullptr, &NavMeshSettings::include_static_objects},
};

const FieldInfo* FindField(const std::string& key, bool camel) {
  for (const FieldInfo& f : kFields) {
    if (key == (camel ? f.camel : f.snake)) return &f;
  }
  return nullptr;
}

std::string KnownKeys(bool camel) {
  std::string s;
  for (const FieldInfo& f : kFields) {
    if (!s.empty()) s += ", ";
    s += camel ? f.camel : f.snake;
  }
  return s;
}

// The shortest decimal that reads back as the same float (0.05, not 0.0500000007).
std::string FormatFloat(float v) {
  for (int digits = 6; digits <= 9; ++digits) {
    std::ostringstream os;
    os << std::setprecision(digits) << v;
    if (std::strtof(os.str().c_str(), nullptr) == v || digits == 9) return os.str();
  }
  return std::to_string(v);
}

Status RangeError(const std::string& source, const char* key, float v, const char* rule) {
  return InvalidArgument(source + ": navmesh setting '" + key + "' = " + FormatFloat(v) + " is out of range (" + rule +
                         ")");
}

}  // namespace

NavMeshSettings HabitatDefaultNavMeshSettings() {
  NavMeshSettings s;
  s.agent_height_m = 1.5f;
  s.agent_radius_m = 0.1f;
  return s;
}

bool SettingsMatch(const NavMeshSettings& a, const NavMeshSettings& b) {
  for (const FieldInfo& f : kFields) {
    if (f.f && !(std::fabs(a.*(f.f) - b.*(f.f)) < 1e-5f)) return false;
    if (f.b && a.*(f.b) != b.*(f.b)) return false;
  }
  return true;
}

const KeyTable<NavMeshSettings>& NavMeshSettingsKeys() {
  static const KeyTable<NavMeshSettings> keys =
      KeyTable<NavMeshSettings>("NavMeshSettings")
          .Number("navmesh.cell_size_m", &NavMeshSettings::cell_size_m, ConfigRange::OpenClosed(0, 1),
                  "Recast cell size (habitat default 0.05)")
          .Number("navmesh.cell_height_m", &NavMeshSettings::cell_height_m, ConfigRange::OpenClosed(0, 1),
                  "Recast cell height (habitat default 0.2; HM3D v2 episodes used 0.05)")
          .Number("navmesh.agent_radius_m", &NavMeshSettings::agent_radius_m, ConfigRange::Closed(0, 5),
                  "agent radius (ObjectNav: 0.18)")
          .Number("navmesh.agent_height_m", &NavMeshSettings::agent_height_m, ConfigRange::OpenClosed(0, 10),
                  "agent height (ObjectNav: 0.88)")
          .Number("navmesh.agent_max_climb_m", &NavMeshSettings::agent_max_climb_m, ConfigRange::Closed(0, 5),
                  "highest step the agent climbs")
          .Number("navmesh.agent_max_slope_deg", &NavMeshSettings::agent_max_slope_deg, ConfigRange::ClosedOpen(0, 90),
                  "steepest walkable slope");
  return keys;
}

Status ValidateNavMeshSettings(const NavMeshSettings& s, const std::string& source) {
  for (const FieldInfo& f : kFields) {
    if (f.f && !std::isfinite(s.*(f.f))) return RangeError(source, f.snake, s.*(f.f), "must be finite");
  }
  // navmesh.cell_size_m ... navmesh.agent_max_slope_deg; the Recast fields below have no config key.
  BN_RETURN_IF_ERROR(NavMeshSettingsKeys().Validate(s, source));
  if (!(s.region_min_size >= 0)) return RangeError(source, "region_min_size", s.region_min_size, ">= 0");
  if (!(s.region_merge_size >= 0)) return RangeError(source, "region_merge_size", s.region_merge_size, ">= 0");
  if (!(s.edge_max_len >= 0)) return RangeError(source, "edge_max_len", s.edge_max_len, ">= 0");
  if (!(s.edge_max_error >= 0)) return RangeError(source, "edge_max_error", s.edge_max_error, ">= 0");
  if (!(s.verts_per_poly >= 3 && s.verts_per_poly == std::floor(s.verts_per_poly)))
    return RangeError(source, "verts_per_poly", s.verts_per_poly, "an integer >= 3");
  if (!(s.detail_sample_dist >= 0)) return RangeError(source, "detail_sample_dist", s.detail_sample_dist, ">= 0");
  if (!(s.detail_sample_max_error >= 0))
    return RangeError(source, "detail_sample_max_error", s.detail_sample_max_error, ">= 0");
  // Recast stores heights and radii in cell counts of int; absurd ratios would overflow them.
  if (s.agent_height_m / s.cell_height_m > 1e6f || s.agent_radius_m / s.cell_size_m > 1e6f)
    return InvalidArgument(source + ": navmesh agent size is more than 1e6 cells (check cell_size_m/cell_height_m)");
  return Status::Ok();
}

Result<NavMeshSettings> ParseNavMeshSettingsYaml(const std::string& text, const std::string& source) {
  NavMeshSettings s;
  try {
    const YAML::Node root = YAML::Load(text);
    if (root.IsNull()) return s;  // an empty file keeps every default
    if (!root.IsMap()) return ParseError(source + ": navmesh settings must be a YAML mapping");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      const std::string where = source + ":" + std::to_string(kv.first.Mark().line + 1);
      const FieldInfo* f = FindField(key, /*camel=*/false);
      if (!f) {
        return InvalidArgument(where + ": unknown navmesh setting '" + key + "' (known: " + KnownKeys(false) + ")");
      }
      if (!kv.second.IsScalar()) return ParseError(where + ": navmesh setting '" + key + "' must be a scalar");
      try {
        if (f->f) s.*(f->f) = kv.second.as<float>();
        if (f->b) s.*(f->b) = kv.second.as<bool>();
      } catch (const YAML::Exception&) {
        return ParseError(where + ": navmesh setting '" + key + "' has value '" + kv.second.Scalar() + "', expected " +
                          (f->f ? "a number" : "true or false"));
      }
    }
  } catch (const YAML::Exception& e) {
    return ParseError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(s, source));
  return s;
}

Result<NavMeshSettings> ParseNavMeshSettingsJson(const std::string& text, const std::string& source) {
  NavMeshSettings s;
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return ParseError(source + ": " + e.what());
  }
  if (!root.is_object()) return ParseError(source + ": navmesh settings must be a JSON object");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const FieldInfo* f = FindField(it.key(), /*camel=*/true);
    if (!f) {
      return InvalidArgument(source + ": unknown navmesh setting '" + it.key() + "' (known: " + KnownKeys(true) + ")");
    }
    if (f->f) {
      if (!it.value().is_number())
        return ParseError(source + ": navmesh setting '" + it.key() + "' must be a number, got " + it.value().dump());
      s.*(f->f) = it.value().get<float>();
    } else {
      if (!it.value().is_boolean())
        return ParseError(source + ": navmesh setting '" + it.key() + "' must be true or false, got " +
                          it.value().dump());
      s.*(f->b) = it.value().get<bool>();
    }
  }
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(s, source));
  return s;
}

Status SetNavMeshSetting(NavMeshSettings* s, const std::string& key, const std::string& value,
                         const std::string& where) {
  const FieldInfo* f = FindField(key, /*camel=*/false);
  if (!f) return InvalidArgument(where + ": unknown navmesh setting '" + key + "' (known: " + KnownKeys(false) + ")");
  if (f->f) {
    char* end = nullptr;
    const float v = std::strtof(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size())
      return ParseError(where + ": navmesh setting '" + key + "' has value '" + value + "', expected a number");
    s->*(f->f) = v;
  } else if (value == "true" || value == "false") {
    s->*(f->b) = value == "true";
  } else {
    return ParseError(where + ": navmesh setting '" + key + "' has value '" + value + "', expected true or false");
  }
  return Status::Ok();
}

std::vector<std::string> NavMeshSettingKeys() {
  std::vector<std::string> keys;
  for (const FieldInfo& f : kFields) keys.push_back(f.snake);
  return keys;
}

Result<NavMeshSettings> LoadNavMeshSettings(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot open navmesh settings file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const bool is_json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  return is_json ? ParseNavMeshSettingsJson(buffer.str(), path) : ParseNavMeshSettingsYaml(buffer.str(), path);
}

std::string NavMeshSettingsToYaml(const NavMeshSettings& s) {
  std::string out;
  for (const FieldInfo& f : kFields) {
    out += std::string(f.snake) + ": " + (f.f ? FormatFloat(s.*(f.f)) : (s.*(f.b) ? "true" : "false")) + "\n";
  }
  return out;
}

std::string NavMeshSettingsToJson(const NavMeshSettings& s) {
  nlohmann::ordered_json j;
  for (const FieldInfo& f : kFields) {
    if (f.f) {
      j[f.camel] = std::stod(FormatFloat(s.*(f.f)));
    } else {
      j[f.camel] = s.*(f.b);
    }
  }
  return j.dump(4);
}

}  // namespace bn
