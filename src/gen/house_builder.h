#pragma once
// The house generator's builder (internal to src/gen). HouseBuilder (house_generator.cpp) turns a laid-out house
// into walls, floors, ceilings, the front door and furniture; RoomPlacer (house_placement.cpp) places one room's
// furniture by the room-type rules.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "src/gen/house_furniture.h"
#include "src/gen/house_layout.h"
#include "src/gen/house_mesh_builder.h"

namespace bn::house {

// Room side s: 0 = min z, 1 = min x, 2 = max z, 3 = max x. Furniture backing onto side s faces
// inward with quarter_turns = s.
inline bool SideAlongX(int s) { return s % 2 == 0; }

struct SideGeom {
  float face;    // the wall face coordinate (interior) or the wall line (rect)
  float lo, hi;  // along-wall extent
  float inward;  // +1 or -1 along the across axis
};

inline SideGeom SideOf(const HouseRect& r, int s) {
  switch (s) {
    case 0: return {r.min_z, r.min_x, r.max_x, 1};
    case 1: return {r.min_x, r.min_z, r.max_z, 1};
    case 2: return {r.max_z, r.min_x, r.max_x, -1};
    default: return {r.max_x, r.min_z, r.max_z, -1};
  }
}

struct Placed {
  int item = -1;  // index into house.items
  int32_t id = -1, parent_id = -1;
  std::string category;
  const ModelInfo* model = nullptr;
  ModelSize size;
  HouseRect f;     // footprint
  HouseRect zone;  // keep-free zone (empty when has_zone is false)
  bool has_zone = false;
  int quarter_turns = 0;
  Vec3f origin;
  float top_y = 0;
  std::vector<HouseRect> top_used;  // footprints of objects standing on it
};

struct HangSpan {
  int side;
  float a0, a1, y0, y1;
};

class HouseBuilder;

class RoomPlacer {
 public:
  RoomPlacer(HouseBuilder* hb, int room);
  // Tries to place one rule's instances. Returns how many were placed.
  int Apply(const ObjectRule& rule, bool force, int tries_scale);

 private:
  bool TryFloor(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, const HouseRect& f, int q,
                const Placed* parent, float clearance, bool zone_all_round, bool zone_front);
  bool TryOn(const ObjectRule& rule, const ModelInfo& m, ModelSize s, Placed& parent);
  bool TryHang(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, int side, float a, float y0);
  bool TryCeiling(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, float cx, float cz);
  int PlaceOne(const ObjectRule& rule, const ModelInfo& m, int tries, Placed* parent);
  bool Reachable(const std::vector<const HouseRect*>& obstacles) const;
  HouseRect FootprintAt(int side, float a, float offset, float w, float d) const;
  bool TouchesSide(const HouseRect& f, int side) const;
  bool HangConflict(const HouseRect& f, float top_y) const;
  bool SideExterior(int side) const;
  void Commit(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, const HouseRect& f, int q,
              const Vec3f& origin, float top_y, const Placed* parent, const HouseRect* zone, bool floor);

  HouseBuilder* hb_;
  int room_;
  HouseRect interior_;
  float area_;
  CounterRng rng_;
  std::vector<Placed> placed_;
  std::vector<HangSpan> spans_;
  int beside_first_ = 0;
  float area_scale_ = 1;               // room area / its type's largest area, clamped to [1, 3]
  std::vector<Vec3f> seeds_;           // points just inside each door of the room
  std::vector<HouseRect> door_zones_;  // clearance zones overlapping the room
  std::vector<std::pair<int, std::pair<float, float>>> openings_;  // side, along range (+margin)
};

class HouseBuilder {
 public:
  HouseBuilder(const HouseConfig& c, uint64_t seed, int index) : c_(c), seed_(seed), index_(index), mb_(&h_.mesh) {
    mb_.SetDetail(c.detail_edge_m);
  }

  Result<GeneratedHouse> Build();

  const HouseConfig& config() const { return c_; }
  GeneratedHouse& house() { return h_; }
  uint64_t seed() const { return seed_; }
  int index() const { return index_; }
  int attempt() const { return attempt_; }

  int32_t NewObject(const std::string& category, int region) {
    SceneObject o;
    o.id = static_cast<int32_t>(h_.mesh.objects.size()) + 1;
    o.category = category;
    o.region_id = region;
    h_.mesh.objects.push_back(o);
    return o.id;
  }

  // Builds one model's geometry as object `id`.
  void Emit(int32_t id, const ModelInfo& m, const ModelSize& s, const Vec3f& origin, int q) {
    mb_.SetObject(id);
    mb_.SetFrame({origin, q});
    CounterRng rng = MakeRng(seed_, index_, "housegen/object", static_cast<uint64_t>(id));
    house::BuildModel(m, s, rng, mb_);
    mb_.SetFrame({});
  }

  bool IsExterior(const HouseRect& rect, int side) const {
    const SideGeom g = SideOf(rect, side);
    const float half_x = h_.size_x_m / 2, half_z = h_.size_z_m / 2;
    return SideAlongX(side) ? std::fabs(std::fabs(g.face) - half_z) < kEps
                            : std::fabs(std::fabs(g.face) - half_x) < kEps;
  }

 private:
  // Builds structure and furniture for one layout into h_ (replacing any earlier attempt).
  void Assemble(const std::vector<PlannedRoom>& rooms, const std::vector<HouseDoor>& doors, float size_x, float size_z,
                int attempt);
  void BuildStructure();
  void PlaceFrontDoor(CounterRng& rng);
  void Furnish();
  void EnsureGoals(std::vector<RoomPlacer>& placers);

  const HouseConfig& c_;
  uint64_t seed_;
  int index_;
  GeneratedHouse h_;
  MeshBuilder mb_;
  int required_failures_ = 0;  // required rules of the current attempt that placed nothing
  int attempt_ = 0;            // layout attempt being furnished (keys the furniture streams)
};

}  // namespace bn::house
