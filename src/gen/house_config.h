#pragma once
// Configuration of the procedural house generator: global house parameters plus the room-type table
// (size ranges, counts per house, and per room type which object categories appear with which likelihood).
// Read once from YAML (configs/house_rooms.yaml); immutable afterwards.
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn {

struct RangeF {
  float lo = 0, hi = 0;
};
struct RangeI {
  int lo = 0, hi = 0;
};

// How an object is positioned in its room.
enum class PlaceMode {
  kWall,    // back against a wall, facing into the room
  kCorner,  // against two walls at a room corner
  kCenter,  // free-standing, away from the walls (dining table, coffee table)
  kOn,      // on top of a parent object (tv on a cabinet, plant on a table, sink on a counter)
  kBeside,  // next to a parent along the same wall (nightstands beside a bed)
  kFront,   // in front of a parent, facing it (desk chair, coffee table in front of the sofa)
  kAround,  // around a parent table, facing it (dining chairs)
  kHang,    // on a wall above the floor (picture, wall-mounted tv, mirror); never a floor obstacle
  kWindow,  // on an exterior wall
  kCeiling  // hanging from the ceiling (lamp)
};

const char* PlaceModeName(PlaceMode mode);

// One row of a room type's object list.
struct ObjectRule {
  std::string category;      // semantic category written to semantic.txt (e.g. "chair")
  std::string model;         // geometry builder (e.g. "armchair", "coffee_table"); defaults to category
  double probability = 1.0;  // per room (or per parent instance for beside/front/around)
  RangeI count{1, 1};        // instances when the rule fires
  PlaceMode place = PlaceMode::kWall;
  std::vector<std::string> parents;  // parent categories for on/beside/front/around
  float clearance_m = -1;            // keep-free depth in front (wall) or all round (center); < 0: model default
};

enum class RoomZone { kPublic, kPrivate, kHall };

struct RoomTypeSpec {
  std::string name;  // "living_room", "kitchen", "bedroom", "bathroom", "dining_room", "office", "hallway"
  RoomZone zone = RoomZone::kPublic;
  RangeF area_m2{9, 16};            // target floor area
  float min_side_m = 2.0f;          // a layout with a shorter side for this room is rejected
  RangeI count{0, 1};               // rooms of this type per house
  double weight = 1.0;              // likelihood when filling a house beyond the minimum counts
  bool leaf = false;                // reached through exactly one door (bathrooms), never a pass-through room
  std::vector<ObjectRule> objects;  // placed in this order
};

struct HouseConfig {
  std::string source;              // file the config came from ("<built-in>" otherwise)
  RangeI rooms{4, 10};             // rooms per house, hallway included
  RangeF footprint_min_m{6, 6};    // smallest footprint: lo = x extent, hi = z extent (metres)
  RangeF footprint_max_m{20, 15};  // largest footprint: lo = x extent, hi = z extent (metres)
  // When both are > 0, every house gets exactly this footprint (x by z, metres) and rooms are scaled to
  // fill it; used by benchmarks and memory tests that want a large house.
  float fixed_footprint_x_m = 0, fixed_footprint_z_m = 0;
  // When > 0 (gen-houses --detail-edge-m), the mesh is built with MeshBuilder::SetDetail(detail_edge_m): the
  // same houses, objects and ids, with every face split into cells of at most this size (HM3D-sized meshes
  // of 0.5-1.5M triangles at 0.05 m). Not a YAML key: it changes the mesh, not the house.
  float detail_edge_m = 0;
  RangeF wall_thickness_m{0.10f, 0.15f};
  RangeF wall_height_m{2.5f, 2.8f};
  RangeF door_width_m{0.8f, 1.0f};
  float door_height_m = 2.05f;
  RangeF open_passage_width_m{1.2f, 2.4f};  // open-plan passages between public rooms
  double open_plan_probability = 0.6;       // a public-public door becomes a wide opening
  double extra_door_probability = 0.3;      // each eligible non-tree adjacency becomes a loop door
  int max_extra_doors = 2;
  double hallway_probability = 0.8;  // houses with >= 6 rooms get a hallway with this chance
  float agent_radius_m = 0.18f;      // navigability is checked for this agent
  float door_clearance_m = 0.75f;    // furniture-free depth on each side of a door
  std::vector<RoomTypeSpec> room_types;

  const RoomTypeSpec* FindRoomType(const std::string& name) const;
};

// The six HM3D ObjectNav goal categories.
const std::vector<std::string>& GoalCategories();

// Parses YAML text; `source` names the file in error messages. Unknown keys, unknown categories/models,
// out-of-range values and rules whose parent is not placed earlier in the same room are errors naming
// the file, line and field.
Result<HouseConfig> ParseHouseConfig(const std::string& yaml_text, const std::string& source);
Result<HouseConfig> LoadHouseConfig(const std::string& path);

// Checks ranges and cross references (also run by the parsers).
Status ValidateHouseConfig(const HouseConfig& config);

}  // namespace bn
