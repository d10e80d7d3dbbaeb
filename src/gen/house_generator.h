#pragma once
// Procedural single-floor houses for ObjectNav (the embedded default dataset).
//
// A house is 4-10 typed rooms (living room, kitchen, dining room, bedrooms, bathrooms, office, hallway)
// tiling a rectangular footprint, with walls of real thickness and height, door openings joining the
// rooms as a spanning tree plus a few loops, floors and ceilings, and multi-part furniture at real sizes
// placed by the room-type likelihood table (configs/house_rooms.yaml). Everything is a deterministic
// function of (config, seed, house index): randomness comes from CounterRng streams keyed by
// (seed, purpose, house index); there is no global state, so houses can be generated in parallel.
//
// World frame: Habitat's (metres, y up); the footprint is centred on the origin, the floor is y = 0.
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/gen/house_config.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// Bumped whenever the same (config, seed, index) would give a different house.
extern const char kHouseGeneratorVersion[];

// Axis-aligned rectangle on the floor plane (x, z), metres.
struct HouseRect {
  float min_x = 0, min_z = 0, max_x = 0, max_z = 0;
  float SizeX() const { return max_x - min_x; }
  float SizeZ() const { return max_z - min_z; }
  float Area() const { return SizeX() * SizeZ(); }
  // Interiors intersect by more than `eps` on both axes.
  bool Overlaps(const HouseRect& o, float eps = 0) const {
    return min_x < o.max_x - eps && o.min_x < max_x - eps && min_z < o.max_z - eps && o.min_z < max_z - eps;
  }
  bool Contains(const HouseRect& o, float eps = 1e-4f) const {
    return o.min_x >= min_x - eps && o.max_x <= max_x + eps && o.min_z >= min_z - eps && o.max_z <= max_z + eps;
  }
  HouseRect Expanded(float d) const { return {min_x - d, min_z - d, max_x + d, max_z + d}; }
};

// An opening in the wall between two rooms, or the (closed) front door in an exterior wall.
struct HouseDoor {
  int room_a = -1;
  int room_b = -1;            // -1: front door (a closed door leaf in room_a's exterior wall)
  bool open_passage = false;  // wide open-plan opening without a lintel
  bool wall_along_x = true;   // the wall runs along x (the door is crossed along z), else along z
  float wall_coord = 0;       // z of that wall's centre line if wall_along_x, else its x
  float start = 0, end = 0;   // the opening along the wall (x or z), metres
  float height_m = 0;
  float Width() const { return end - start; }
};

struct HouseRoom {
  std::string type;        // room type name from the config
  HouseRect rect;          // at the walls' centre lines
  HouseRect interior;      // inside the wall faces (rect shrunk by half the wall thickness)
  std::vector<int> doors;  // indices into GeneratedHouse::doors
  int32_t wall_object_id = -1, floor_object_id = -1, ceiling_object_id = -1;
};

// One placed object that is not structure (furniture, plants, pictures, windows, the front door).
struct HouseItem {
  int32_t object_id = -1;
  std::string category;  // semantic category
  std::string model;     // geometry model
  int room = -1;
  PlaceMode place = PlaceMode::kWall;
  int32_t parent_id = -1;  // the object it stands on or belongs to (table for its chairs), -1 none
  HouseRect footprint;     // floor-plane extent, metres
  float base_y = 0, top_y = 0;
  bool floor_obstacle = false;  // stands on the floor (blocks the agent)
};

struct GeneratedHouse {
  std::string id;  // scene id, see HouseSceneId
  uint64_t seed = 0;
  int house_index = 0;
  std::string generator_version;
  float size_x_m = 0, size_z_m = 0;  // footprint at the exterior walls' centre lines
  float wall_height_m = 0, wall_thickness_m = 0;
  std::vector<HouseRoom> rooms;  // region id = index
  std::vector<HouseDoor> doors;
  // Furniture-free zones on both sides of every interior opening and inside the front door:
  // along the wall the opening +-0.1 m, across it the wall thickness plus door_clearance_m per side.
  std::vector<HouseRect> door_clearance;
  std::vector<HouseItem> items;
  // Goal categories (GoalCategories()) this house could not hold; normally empty.
  std::vector<std::string> missing_goal_categories;
  int layout_attempts = 0;  // layouts tried before one passed every check
  // Render geometry and semantics. Object ids are 1..N in creation order (HM3D style; id 0 is unused).
  // Each room contributes a "wall", a "floor" and a "ceiling" object with region id = room index; every
  // item is one object (all its parts). Triangle colours are sRGB material colours.
  SceneMesh mesh;
};

// Scene id "proc-<index, 5 digits>-<8 hex digits of a hash of (version, seed, index)>", e.g. proc-00003-5a1c9e07.
std::string HouseSceneId(uint64_t seed, int house_index);

// Generates house `house_index` of the run with `seed`.
// Layouts are tried in turn (up to 120) until one has valid room shapes and doors and, once furnished,
// every required object (each room type's probability-1 free-standing rules: the bed of every bedroom,
// the toilet and sink of every bathroom, the living room's sofa, ...) and every goal category found a
// place. After 12 furnished layouts without that, the last one is kept as it is: goal categories it lacks
// are listed in missing_goal_categories (and in <id>.rooms.json). Over 1000 houses of the shipped config
// that never happened. Fails (Internal) only if no layout at all passes, or InvalidArgument for a bad
// config or a negative index.
Result<GeneratedHouse> GenerateHouse(const HouseConfig& config, uint64_t seed, int house_index);

// A copy of `config` whose houses all have the given footprint (e.g. 20 x 15 m for benchmarks). Rooms
// are scaled to fill it; the room count is capped at about one room per 11 m^2 of footprint.
HouseConfig WithFixedFootprint(const HouseConfig& config, float size_x_m, float size_z_m);

}  // namespace bn
