#pragma once
// Recast navmesh build settings: habitat-sim's NavMeshSettings with the ObjectNav agent as defaults.
// The field order is the order of habitat's struct, which is also the order of the settings block in a
// version-2 `.navmesh` file (13 floats, then 4 bools).
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn {

struct NavMeshSettings {
  // Voxel size of the Recast heightfield in the xz plane. [Units: m] [Limit: > 0]
  float cell_size_m = 0.05f;
  // Voxel size along y. [Units: m] [Limit: > 0]
  float cell_height_m = 0.2f;
  // Minimum clearance above the floor; rounded up to whole cells. [Units: m] [Limit: > 0]
  float agent_height_m = 0.88f;
  // Walkable area is eroded by this much; rounded up to whole cells. [Units: m] [Limit: >= 0]
  float agent_radius_m = 0.18f;
  // Largest step the agent climbs; rounded down to whole cells. [Units: m] [Limit: >= 0]
  float agent_max_climb_m = 0.2f;
  // Steepest walkable triangle. [Units: degrees] [Limit: 0 <= x < 90]
  float agent_max_slope_deg = 45.f;
  // Regions smaller than size^2 cells are dropped (islands of clutter). [Units: cells] [Limit: >= 0]
  float region_min_size = 20.f;
  // Regions smaller than size^2 cells are merged into neighbours. [Units: cells] [Limit: >= 0]
  float region_merge_size = 20.f;
  // Longest contour edge along the mesh border. [Units: m] [Limit: >= 0; 0 = unlimited]
  float edge_max_len = 12.f;
  // How far a simplified contour may deviate from the raw one. [Units: cells] [Limit: >= 0]
  float edge_max_error = 1.3f;
  // Vertices per polygon. Detour supports at most 6; Build rejects more. [Limit: integer >= 3]
  float verts_per_poly = 6.f;
  // Detail-mesh sample spacing; values < 0.9 disable sampling. [Units: cells] [Limit: >= 0]
  float detail_sample_dist = 6.f;
  // Largest height error of the detail mesh. [Units: cell heights] [Limit: >= 0]
  float detail_sample_max_error = 1.f;
  // Recast's three span filters (habitat turns all on).
  bool filter_low_hanging_obstacles = true;
  bool filter_ledge_spans = true;
  bool filter_walkable_low_height_spans = true;
  // habitat-sim: also rasterise static rigid objects. We build from one SceneMesh, so this is only
  // carried through the `.navmesh` settings block.
  bool include_static_objects = false;
};

// habitat-sim's own NavMeshSettings::setDefaults() (agent radius 0.1 m, height 1.5 m); used for
// version-1 `.navmesh` files, which carry no settings, exactly as habitat-sim assumes.
NavMeshSettings HabitatDefaultNavMeshSettings();

// Field-wise equality with habitat's tolerance (|a-b| < 1e-5 for floats): decides navmesh cache reuse.
bool SettingsMatch(const NavMeshSettings& a, const NavMeshSettings& b);

// Every float finite, the navmesh.* keys' ranges (NavMeshSettingsKeys().Check), then the Recast fields no key
// sets; errors name `source` and the key.
Status ValidateNavMeshSettings(const NavMeshSettings& s, const std::string& source);

template <class S>
class KeyTable;
// The navmesh.* config keys (the agent's size and the voxel size; the other fields keep their defaults).
const KeyTable<NavMeshSettings>& NavMeshSettingsKeys();

// A YAML mapping with snake_case keys (the field names above). Missing keys keep their defaults;
// unknown keys, non-numeric values and out-of-range values are errors naming the key, line and source.
Result<NavMeshSettings> ParseNavMeshSettingsYaml(const std::string& text, const std::string& source);
// habitat-sim's JSON form with camelCase keys (cellSize, agentMaxSlope, filterLedgeSpans, ...).
Result<NavMeshSettings> ParseNavMeshSettingsJson(const std::string& text, const std::string& source);
// Sets one field from text, e.g. a `--set navmesh.agent_radius_m=0.2` override: key is a snake_case field
// name, value a number or true/false. Does not re-validate the whole struct (call ValidateNavMeshSettings).
// Errors name the key and `where`.
Status SetNavMeshSetting(NavMeshSettings* s, const std::string& key, const std::string& value,
                         const std::string& where);
// The snake_case field names in struct order.
std::vector<std::string> NavMeshSettingKeys();
// Reads `path`: `.json` → habitat JSON, anything else → YAML.
Result<NavMeshSettings> LoadNavMeshSettings(const std::string& path);

// Writers (the YAML form parses back with ParseNavMeshSettingsYaml, the JSON form is habitat's).
std::string NavMeshSettingsToYaml(const NavMeshSettings& s);
std::string NavMeshSettingsToJson(const NavMeshSettings& s);

}  // namespace bn
