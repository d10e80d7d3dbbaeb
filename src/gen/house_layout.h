#pragma once
// The house generator's first stages (internal to src/gen): which rooms a house has (Compose), their
// rectangles tiling the footprint (LayoutRooms) and the openings joining them (ConnectRooms).
// house_generator.cpp builds walls and furniture on the result.
#include <cstdint>
#include <vector>

#include "src/core/rng.h"
#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"

namespace bn::house {

constexpr float kEps = 1e-4f;
constexpr float kCornerMargin = 0.15f;  // an opening keeps this far from the perpendicular wall's face
constexpr int kLayoutAttempts = 120;

// Every draw of a house comes from a stream keyed by (seed, purpose, sub, house index).
inline CounterRng MakeRng(uint64_t seed, int house_index, const char* purpose, uint64_t sub) {
  return CounterRng(seed, HashString(purpose) ^ (sub * 0x9E3779B97F4A7C15ull), static_cast<uint64_t>(house_index));
}

inline float U(CounterRng& rng, float lo, float hi) { return static_cast<float>(rng.Uniform(lo, hi)); }

struct PlannedRoom {
  int type = -1;
  float area = 0;  // target m^2 (0 for the hallway)
  HouseRect rect;
};

// The room count and each room's type and target area.
std::vector<PlannedRoom> Compose(const HouseConfig& c, CounterRng& rng);

// Gives every room its rectangle (layout attempt `attempt`; the later half relaxes the shape limits a little) and
// centres the footprint, size_x by size_z metres, on the origin. False when the room shapes break the limits.
bool LayoutRooms(const HouseConfig& c, CounterRng& rng, std::vector<PlannedRoom>& rooms, int attempt, float* size_x,
                 float* size_z);

// Appends the openings between the rooms (walls `t` thick, `wall_h` high). False when the rooms cannot all be
// connected.
bool ConnectRooms(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, float t, float wall_h, CounterRng& rng,
                  std::vector<HouseDoor>* doors);

}  // namespace bn::house
