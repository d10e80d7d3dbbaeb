#include "src/gen/house_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "src/core/rng.h"
#include "src/gen/house_builder.h"

namespace bn {

const char kHouseGeneratorVersion[] = "housegen-1";

namespace house {

namespace {

constexpr float kZoneSide = 0.10f;   // door clearance zones extend this far beyond the opening
constexpr int kMaxFurnishings = 12;  // furnished layouts tried before one is kept with gaps

// ------------------------------------------------------------------------------------------------
// Structure

const Rgb kWallPaints[] = {{236, 232, 224}, {228, 222, 210}, {214, 222, 228}, {222, 228, 214},
                           {238, 226, 214}, {210, 204, 196}, {240, 240, 236}, {226, 214, 200}};
const Rgb kWoodFloors[] = {{170, 124, 82}, {150, 104, 64}, {196, 160, 118}, {122, 88, 60}, {186, 150, 110}};
const Rgb kTileFloors[] = {{210, 210, 206}, {190, 186, 178}, {170, 160, 150}, {225, 220, 210}, {150, 150, 155}};
const Rgb kCarpets[] = {{160, 150, 140}, {120, 126, 140}, {190, 180, 165}, {140, 120, 110}};
const Rgb kCeiling{246, 246, 244};

template <size_t N>
Rgb Pick(const Rgb (&palette)[N], CounterRng& rng) {
  return palette[rng.UniformInt(static_cast<uint32_t>(N))];
}

Rgb FloorColor(const std::string& type, CounterRng& rng) {
  if (type.find("bath") != std::string::npos || type.find("kitchen") != std::string::npos) {
    return house::Jitter(Pick(kTileFloors, rng), rng, 0.04f);
  }
  if (type.find("bed") != std::string::npos && rng.Uniform() < 0.5)
    return house::Jitter(Pick(kCarpets, rng), rng, 0.05f);
  return house::Jitter(Pick(kWoodFloors, rng), rng, 0.05f);
}

// A box given by along-wall [a0, a1], across [c0, c1] and height [y0, y1] on a wall running along x or z.
void WallBox(MeshBuilder& b, bool along_x, float a0, float a1, float c0, float c1, float y0, float y1,
             const Rgb& color) {
  if (a1 - a0 < 1e-4f || y1 - y0 < 1e-4f) return;
  const float lo_c = std::min(c0, c1), hi_c = std::max(c0, c1);
  if (along_x) {
    b.Box({a0, y0, lo_c}, {a1, y1, hi_c}, color, MeshBuilder::kNegY);
  } else {
    b.Box({lo_c, y0, a0}, {hi_c, y1, a1}, color, MeshBuilder::kNegY);
  }
}

}  // namespace

void HouseBuilder::BuildStructure() {
  CounterRng rng = MakeRng(seed_, index_, "housegen/structure", 0);
  const float t = h_.wall_thickness_m, H = h_.wall_height_m;
  for (size_t ri = 0; ri < h_.rooms.size(); ++ri) {
    HouseRoom& room = h_.rooms[ri];
    const int region = static_cast<int>(ri);
    room.wall_object_id = NewObject("wall", region);
    room.floor_object_id = NewObject("floor", region);
    room.ceiling_object_id = NewObject("ceiling", region);
    const Rgb paint = house::Jitter(Pick(kWallPaints, rng), rng, 0.03f);
    const Rgb floor = FloorColor(room.type, rng);
    const HouseRect& R = room.rect;
    mb_.SetFrame({});
    mb_.SetObject(room.wall_object_id);
    for (int s = 0; s < 4; ++s) {
      const SideGeom g = SideOf(R, s);
      const bool along_x = SideAlongX(s);
      const bool exterior = IsExterior(R, s);
      float a0 = g.lo, a1 = g.hi;
      float c0 = g.face, c1 = g.face + g.inward * t / 2;
      if (exterior) {
        c0 = g.face - g.inward * t / 2;
        // Close the outer corners of the house.
        const float half = along_x ? h_.size_x_m / 2 : h_.size_z_m / 2;
        if (std::fabs(a0 + half) < kEps) a0 -= t / 2;
        if (std::fabs(a1 - half) < kEps) a1 += t / 2;
      }
      std::vector<const HouseDoor*> open;
      for (int di : room.doors) {
        const HouseDoor& d = h_.doors[di];
        if (d.room_b < 0 || d.wall_along_x != along_x || std::fabs(d.wall_coord - g.face) > kEps) continue;
        open.push_back(&d);
      }
      std::sort(open.begin(), open.end(), [](const HouseDoor* x, const HouseDoor* y) { return x->start < y->start; });
      float cursor = a0;
      for (const HouseDoor* d : open) {
        WallBox(mb_, along_x, cursor, d->start, c0, c1, 0, H, paint);
        if (d->height_m < H - 1e-3f) WallBox(mb_, along_x, d->start, d->end, c0, c1, d->height_m, H, paint);
        cursor = d->end;
      }
      WallBox(mb_, along_x, cursor, a1, c0, c1, 0, H, paint);
    }
    mb_.SetObject(room.floor_object_id);
    mb_.Quad({R.min_x, 0, R.min_z}, {R.max_x, 0, R.min_z}, {R.max_x, 0, R.max_z}, {R.min_x, 0, R.max_z}, {0, 1, 0},
             floor);
    mb_.SetObject(room.ceiling_object_id);
    mb_.Quad({R.min_x, H, R.min_z}, {R.max_x, H, R.min_z}, {R.max_x, H, R.max_z}, {R.min_x, H, R.max_z}, {0, -1, 0},
             house::Jitter(kCeiling, rng, 0.01f));
  }
}

void HouseBuilder::PlaceFrontDoor(CounterRng& rng) {
  // Candidate rooms: the hallway, then public rooms by size, then any non-leaf room.
  std::vector<int> order(h_.rooms.size());
  std::iota(order.begin(), order.end(), 0);
  auto rank = [&](int i) {
    const RoomTypeSpec* s = c_.FindRoomType(h_.rooms[i].type);
    if (s->zone == RoomZone::kHall) return 0;
    if (s->zone == RoomZone::kPublic) return 1;
    return s->leaf ? 3 : 2;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    return h_.rooms[a].rect.Area() > h_.rooms[b].rect.Area();
  });
  const ModelInfo* door = house::FindModel("door");
  for (int ri : order) {
    if (rank(ri) == 3) break;
    const HouseRoom& room = h_.rooms[ri];
    std::vector<int> sides;
    for (int s = 0; s < 4; ++s) {
      const SideGeom g = SideOf(room.interior, s);
      if (IsExterior(room.rect, s) && g.hi - g.lo >= door->width_m.hi + 2 * (kCornerMargin + kZoneSide))
        sides.push_back(s);
    }
    if (sides.empty()) continue;
    const int s = sides[rng.UniformInt(static_cast<uint32_t>(sides.size()))];
    const SideGeom g = SideOf(room.interior, s);
    const SideGeom line = SideOf(room.rect, s);
    CounterRng size_rng = MakeRng(seed_, index_, "housegen/front_door", 0);
    const ModelSize sz = house::SampleModelSize(*door, size_rng, 0);
    const float lo = g.lo + kCornerMargin + sz.w / 2, hi = g.hi - kCornerMargin - sz.w / 2;
    const float a = U(rng, lo, hi);
    HouseDoor d;
    d.room_a = ri;
    d.room_b = -1;
    d.open_passage = false;
    d.wall_along_x = SideAlongX(s);
    d.wall_coord = line.face;
    d.start = a - sz.w / 2;
    d.end = a + sz.w / 2;
    d.height_m = sz.h;
    h_.doors.push_back(d);
    h_.rooms[ri].doors.push_back(static_cast<int>(h_.doors.size()) - 1);
    return;
  }
}

void HouseBuilder::EnsureGoals(std::vector<RoomPlacer>& placers) {
  for (const std::string& goal : GoalCategories()) {
    auto present = [&]() {
      for (const HouseItem& it : h_.items) {
        if (it.category == goal) return true;
      }
      return false;
    };
    if (present()) continue;
    // Rules of the table that could place it, most likely first.
    struct Candidate {
      double p;
      int room;
      const ObjectRule* rule;
    };
    std::vector<Candidate> cands;
    for (size_t ri = 0; ri < h_.rooms.size(); ++ri) {
      const RoomTypeSpec* spec = c_.FindRoomType(h_.rooms[ri].type);
      for (const ObjectRule& r : spec->objects) {
        if (r.category == goal) cands.push_back({r.probability, static_cast<int>(ri), &r});
      }
    }
    std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.p > b.p; });
    bool done = false;
    for (const Candidate& cand : cands) {
      if (placers[cand.room].Apply(*cand.rule, true, 4) > 0) {
        done = true;
        break;
      }
    }
    // Last resort: the default model against a wall (or on a wall for screens) in any suitable room.
    for (size_t ri = 0; ri < h_.rooms.size() && !done; ++ri) {
      const RoomTypeSpec* spec = c_.FindRoomType(h_.rooms[ri].type);
      if (goal == "toilet" && !spec->leaf) continue;
      if (goal != "toilet" && goal != "plant" && (spec->leaf || spec->zone == RoomZone::kHall)) continue;
      ObjectRule r;
      r.category = goal;
      r.model = goal == "tv_monitor" ? "wall_tv" : goal;
      r.place = goal == "tv_monitor" ? PlaceMode::kHang : goal == "plant" ? PlaceMode::kCorner : PlaceMode::kWall;
      if (!house::FindModel(r.model)) break;
      done = placers[ri].Apply(r, true, 4) > 0;
    }
    if (!done) h_.missing_goal_categories.push_back(goal);
  }
}

void HouseBuilder::Furnish() {
  std::vector<RoomPlacer> placers;
  placers.reserve(h_.rooms.size());
  for (size_t ri = 0; ri < h_.rooms.size(); ++ri) placers.emplace_back(this, static_cast<int>(ri));
  for (size_t ri = 0; ri < h_.rooms.size(); ++ri) {
    const RoomTypeSpec* spec = c_.FindRoomType(h_.rooms[ri].type);
    for (const ObjectRule& rule : spec->objects) {
      const int placed = placers[ri].Apply(rule, false, 1);
      // Required: a certain free-standing rule (the bed of a bedroom, the toilet of a bathroom).
      const bool required =
          rule.probability >= 1.0 &&
          (rule.place == PlaceMode::kWall || rule.place == PlaceMode::kCorner || rule.place == PlaceMode::kCenter);
      if (required && placed == 0 && placers[ri].Apply(rule, true, 4) == 0) ++required_failures_;
    }
  }
  EnsureGoals(placers);
}

void HouseBuilder::Assemble(const std::vector<PlannedRoom>& rooms, const std::vector<HouseDoor>& doors, float size_x,
                            float size_z, int attempt) {
  h_.rooms.clear();
  h_.doors.clear();
  h_.door_clearance.clear();
  h_.items.clear();
  h_.missing_goal_categories.clear();
  h_.mesh = SceneMesh{};
  required_failures_ = 0;
  attempt_ = attempt;
  h_.size_x_m = size_x;
  h_.size_z_m = size_z;
  const float half_t = h_.wall_thickness_m / 2;
  for (const PlannedRoom& p : rooms) {
    HouseRoom r;
    r.type = c_.room_types[p.type].name;
    r.rect = p.rect;
    r.interior = {p.rect.min_x + half_t, p.rect.min_z + half_t, p.rect.max_x - half_t, p.rect.max_z - half_t};
    h_.rooms.push_back(r);
  }
  h_.doors = doors;
  for (size_t di = 0; di < h_.doors.size(); ++di) {
    h_.rooms[h_.doors[di].room_a].doors.push_back(static_cast<int>(di));
    h_.rooms[h_.doors[di].room_b].doors.push_back(static_cast<int>(di));
  }
  CounterRng door_rng = MakeRng(seed_, index_, "housegen/doors", static_cast<uint64_t>(attempt));
  PlaceFrontDoor(door_rng);
  const float across = half_t + c_.door_clearance_m;
  for (const HouseDoor& d : h_.doors) {
    HouseRect z;
    if (d.wall_along_x)
      z = {d.start - kZoneSide, d.wall_coord - across, d.end + kZoneSide, d.wall_coord + across};
    else
      z = {d.wall_coord - across, d.start - kZoneSide, d.wall_coord + across, d.end + kZoneSide};
    h_.door_clearance.push_back(z);
  }
  BuildStructure();
  // The front door leaf: a closed door on the inside face of its exterior wall.
  for (const HouseDoor& d : h_.doors) {
    if (d.room_b >= 0) continue;
    const HouseRoom& room = h_.rooms[d.room_a];
    for (int s = 0; s < 4; ++s) {
      const SideGeom line = SideOf(room.rect, s);
      if (SideAlongX(s) != d.wall_along_x || std::fabs(line.face - d.wall_coord) > kEps) continue;
      const SideGeom g = SideOf(room.interior, s);
      const ModelInfo* m = house::FindModel("door");
      const ModelSize sz{d.Width(), m->depth_m.lo, d.height_m};
      const float mid = 0.5f * (d.start + d.end), c = g.face + g.inward * (0.002f + sz.d / 2);
      const Vec3f origin = d.wall_along_x ? Vec3f{mid, 0, c} : Vec3f{c, 0, mid};
      const int32_t id = NewObject("door", d.room_a);
      HouseItem it;
      it.object_id = id;
      it.category = "door";
      it.model = "door";
      it.room = d.room_a;
      it.place = PlaceMode::kHang;
      it.footprint = d.wall_along_x ? HouseRect{d.start, c - sz.d / 2, d.end, c + sz.d / 2}
                                    : HouseRect{c - sz.d / 2, d.start, c + sz.d / 2, d.end};
      it.base_y = 0;
      it.top_y = sz.h;
      h_.items.push_back(it);
      Emit(id, *m, sz, origin, s);
    }
  }
  Furnish();
}

Result<GeneratedHouse> HouseBuilder::Build() {
  h_.id = HouseSceneId(seed_, index_);
  h_.seed = seed_;
  h_.house_index = index_;
  h_.generator_version = kHouseGeneratorVersion;
  CounterRng global = MakeRng(seed_, index_, "housegen/global", 0);
  h_.wall_thickness_m = U(global, c_.wall_thickness_m.lo, c_.wall_thickness_m.hi);
  h_.wall_height_m = U(global, c_.wall_height_m.lo, c_.wall_height_m.hi);
  CounterRng compose_rng = MakeRng(seed_, index_, "housegen/compose", 0);
  const std::vector<PlannedRoom> composed = Compose(c_, compose_rng);
  // A layout is kept when its rooms and doors are valid and every required object (prob-1 floor rules:
  // beds, toilets, sofas, ...) and every goal category found a place; otherwise the next layout is tried.
  // After kMaxFurnishings furnished layouts the last one is kept as it is.
  int furnished = 0;
  bool done = false;
  for (int attempt = 0; attempt < kLayoutAttempts && !done; ++attempt) {
    CounterRng rng = MakeRng(seed_, index_, "housegen/layout", static_cast<uint64_t>(attempt));
    std::vector<PlannedRoom> rooms = composed;
    // After a third of the attempts without success, drop the hallway.
    if (attempt >= kLayoutAttempts / 3) {
      rooms.erase(std::remove_if(rooms.begin(), rooms.end(),
                                 [&](const PlannedRoom& p) { return c_.room_types[p.type].zone == RoomZone::kHall; }),
                  rooms.end());
    }
    float size_x = 0, size_z = 0;
    if (!LayoutRooms(c_, rng, rooms, attempt, &size_x, &size_z)) continue;
    std::vector<HouseDoor> doors;
    if (!ConnectRooms(c_, rooms, h_.wall_thickness_m, h_.wall_height_m, rng, &doors)) continue;
    h_.layout_attempts = attempt + 1;
    Assemble(rooms, doors, size_x, size_z, attempt);
    ++furnished;
    done = required_failures_ == 0 && h_.missing_goal_categories.empty();
    if (furnished >= kMaxFurnishings) break;
  }
  if (furnished == 0) {
    return Internal("house generator: no valid layout for seed " + std::to_string(seed_) + " house " +
                    std::to_string(index_) + " after " + std::to_string(kLayoutAttempts) + " attempts (config " +
                    c_.source + ")");
  }
  house::FinalizeObjectGeometry(&h_.mesh);
  h_.mesh.source_path = "generated:" + h_.id;
  return std::move(h_);
}

}  // namespace house

std::string HouseSceneId(uint64_t seed, int house_index) {
  const std::string key =
      std::string(kHouseGeneratorVersion) + "/" + std::to_string(seed) + "/" + std::to_string(house_index);
  // FNV-1a of strings that differ in the last digit differ in few bits; a splitmix64 finaliser spreads them.
  uint64_t h = HashString(key);
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  char buf[32];
  std::snprintf(buf, sizeof(buf), "proc-%05d-%08x", house_index, static_cast<unsigned>(h >> 32));
  return buf;
}

Result<GeneratedHouse> GenerateHouse(const HouseConfig& config, uint64_t seed, int house_index) {
  if (house_index < 0) return InvalidArgument("house index must be >= 0, got " + std::to_string(house_index));
  BN_RETURN_IF_ERROR(ValidateHouseConfig(config));
  house::HouseBuilder builder(config, seed, house_index);
  return builder.Build();
}

HouseConfig WithFixedFootprint(const HouseConfig& config, float size_x_m, float size_z_m) {
  HouseConfig c = config;
  c.fixed_footprint_x_m = size_x_m;
  c.fixed_footprint_z_m = size_z_m;
  return c;
}

}  // namespace bn
