// RoomPlacer (declared in house_builder.h): one room's furniture, rule by rule, with the placement checks.
#include "src/gen/house_builder.h"

#include <algorithm>
#include <cmath>

namespace bn::house {

namespace {

constexpr float kWallGap = 0.02f;  // furniture back to the wall face
constexpr float kItemGap = 0.03f;  // between two pieces of furniture
constexpr float kCell = 0.05f;     // reachability grid
constexpr float kReach = 0.5f;     // every floor item must have free space this close to it
// Reachability is checked for a slightly fatter agent, so every passage between furniture is at least
// 2 * (radius + margin) wide and survives a navmesh's voxel rounding (Recast erodes in whole cells).
constexpr float kReachMargin = 0.07f;
constexpr float kHangMargin = 0.10f;  // wall items keep this far from openings and corners

}  // namespace

RoomPlacer::RoomPlacer(HouseBuilder* hb, int room)
    : hb_(hb),
      room_(room),
      rng_(MakeRng(hb->seed(), hb->index(), "housegen/furniture",
                   static_cast<uint64_t>(room) | (static_cast<uint64_t>(hb->attempt()) << 20))) {
  const GeneratedHouse& h = hb_->house();
  const HouseRoom& r = h.rooms[room];
  interior_ = r.interior;
  area_ = interior_.Area();
  const RoomTypeSpec* spec = hb_->config().FindRoomType(r.type);
  if (spec && spec->area_m2.hi > 0) area_scale_ = std::clamp(r.rect.Area() / spec->area_m2.hi, 1.0f, 3.0f);
  const float radius = hb_->config().agent_radius_m;
  const float t = h.wall_thickness_m;
  for (int di : r.doors) {
    const HouseDoor& d = h.doors[di];
    const float mid = 0.5f * (d.start + d.end);
    // Which side of the room the door is on.
    for (int s = 0; s < 4; ++s) {
      const SideGeom g = SideOf(r.rect, s);
      if (SideAlongX(s) != d.wall_along_x || std::fabs(g.face - d.wall_coord) > kEps) continue;
      // Wall items keep off every opening, the front door leaf included.
      openings_.push_back({s, {d.start - kHangMargin, d.end + kHangMargin}});
      if (d.room_b >= 0) {
        const float across = g.face + g.inward * (t / 2 + radius + kReachMargin + 0.06f);
        seeds_.push_back(d.wall_along_x ? Vec3f{mid, 0, across} : Vec3f{across, 0, mid});
      }
    }
  }
  for (const HouseRect& z : h.door_clearance) {
    if (z.Overlaps(interior_)) door_zones_.push_back(z);
  }
}

HouseRect RoomPlacer::FootprintAt(int side, float a, float offset, float w, float d) const {
  const HouseRect& I = interior_;
  switch (side) {
    case 0: return {a - w / 2, I.min_z + offset, a + w / 2, I.min_z + offset + d};
    case 1: return {I.min_x + offset, a - w / 2, I.min_x + offset + d, a + w / 2};
    case 2: return {a - w / 2, I.max_z - offset - d, a + w / 2, I.max_z - offset};
    default: return {I.max_x - offset - d, a - w / 2, I.max_x - offset, a + w / 2};
  }
}

bool RoomPlacer::TouchesSide(const HouseRect& f, int side) const {
  const HouseRect& I = interior_;
  switch (side) {
    case 0: return f.min_z - I.min_z < 0.1f;
    case 1: return f.min_x - I.min_x < 0.1f;
    case 2: return I.max_z - f.max_z < 0.1f;
    default: return I.max_x - f.max_x < 0.1f;
  }
}

bool RoomPlacer::SideExterior(int side) const { return hb_->IsExterior(hb_->house().rooms[room_].rect, side); }

bool RoomPlacer::HangConflict(const HouseRect& f, float top_y) const {
  for (const HangSpan& sp : spans_) {
    if (!TouchesSide(f, sp.side)) continue;
    const float a0 = SideAlongX(sp.side) ? f.min_x : f.min_z, a1 = SideAlongX(sp.side) ? f.max_x : f.max_z;
    if (a0 < sp.a1 + 0.05f && sp.a0 - 0.05f < a1 && sp.y0 < top_y + 0.05f) return true;
  }
  return false;
}

// Flood fill over the room for an agent of the configured radius: every door must be reached from the
// first, and every floor obstacle must have a reached cell within kReach of its footprint.
bool RoomPlacer::Reachable(const std::vector<const HouseRect*>& obstacles) const {
  const float r = hb_->config().agent_radius_m + kReachMargin;
  const HouseRect& I = interior_;
  const int nx = std::max(1, static_cast<int>(std::ceil(I.SizeX() / kCell)));
  const int nz = std::max(1, static_cast<int>(std::ceil(I.SizeZ() / kCell)));
  std::vector<uint8_t> state(static_cast<size_t>(nx) * nz, 0);  // 0 blocked, 1 free, 2 reached
  auto cx = [&](int i) { return I.min_x + (i + 0.5f) * kCell; };
  auto cz = [&](int k) { return I.min_z + (k + 0.5f) * kCell; };
  for (int k = 0; k < nz; ++k) {
    for (int i = 0; i < nx; ++i) {
      const float x = cx(i), z = cz(k);
      state[static_cast<size_t>(k) * nx + i] =
          (x > I.min_x + r && x < I.max_x - r && z > I.min_z + r && z < I.max_z - r);
    }
  }
  // Door seeds sit r + 0.06 inside the wall face, so the wall mask leaves them free; only an obstacle
  // can cover one.
  auto clamp_i = [](int v, int n) { return std::clamp(v, 0, n - 1); };
  for (const HouseRect* o : obstacles) {
    const HouseRect e = o->Expanded(r);
    const int i0 = clamp_i(static_cast<int>(std::floor((e.min_x - I.min_x) / kCell)), nx);
    const int i1 = clamp_i(static_cast<int>(std::ceil((e.max_x - I.min_x) / kCell)), nx);
    const int k0 = clamp_i(static_cast<int>(std::floor((e.min_z - I.min_z) / kCell)), nz);
    const int k1 = clamp_i(static_cast<int>(std::ceil((e.max_z - I.min_z) / kCell)), nz);
    for (int k = k0; k <= k1; ++k) {
      for (int i = i0; i <= i1; ++i) {
        const float x = cx(i), z = cz(k);
        if (x > e.min_x && x < e.max_x && z > e.min_z && z < e.max_z) state[static_cast<size_t>(k) * nx + i] = 0;
      }
    }
  }
  std::vector<int> seed_cells;
  for (const Vec3f& s : seeds_) {
    const int i = static_cast<int>(std::floor((s.x - I.min_x) / kCell));
    const int k = static_cast<int>(std::floor((s.z - I.min_z) / kCell));
    if (i < 0 || i >= nx || k < 0 || k >= nz) return false;
    const int cell = k * nx + i;
    if (state[cell] == 0) return false;
    seed_cells.push_back(cell);
  }
  if (seed_cells.empty()) return true;  // a room without openings has nothing to reach (never happens)
  std::vector<int> stack = {seed_cells[0]};
  state[seed_cells[0]] = 2;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    const int i = cell % nx, k = cell / nx;
    const int nb[4] = {i > 0 ? cell - 1 : -1, i + 1 < nx ? cell + 1 : -1, k > 0 ? cell - nx : -1,
                       k + 1 < nz ? cell + nx : -1};
    for (int n : nb) {
      if (n >= 0 && state[n] == 1) {
        state[n] = 2;
        stack.push_back(n);
      }
    }
  }
  for (int cell : seed_cells) {
    if (state[cell] != 2) return false;
  }
  for (const HouseRect* o : obstacles) {
    const HouseRect e = o->Expanded(r + kReach);
    const int i0 = clamp_i(static_cast<int>(std::floor((e.min_x - I.min_x) / kCell)), nx);
    const int i1 = clamp_i(static_cast<int>(std::ceil((e.max_x - I.min_x) / kCell)), nx);
    const int k0 = clamp_i(static_cast<int>(std::floor((e.min_z - I.min_z) / kCell)), nz);
    const int k1 = clamp_i(static_cast<int>(std::ceil((e.max_z - I.min_z) / kCell)), nz);
    bool found = false;
    for (int k = k0; k <= k1 && !found; ++k) {
      for (int i = i0; i <= i1 && !found; ++i) found = state[static_cast<size_t>(k) * nx + i] == 2;
    }
    if (!found) return false;
  }
  return true;
}

void RoomPlacer::Commit(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, const HouseRect& f, int q,
                        const Vec3f& origin, float top_y, const Placed* parent, const HouseRect* zone, bool floor) {
  GeneratedHouse& h = hb_->house();
  const int32_t id = hb_->NewObject(rule.category, room_);
  HouseItem item;
  item.object_id = id;
  item.category = rule.category;
  item.model = m.name;
  item.room = room_;
  item.place = rule.place;
  item.parent_id = parent ? parent->id : -1;
  item.footprint = f;
  item.base_y = origin.y;
  item.top_y = top_y;
  item.floor_obstacle = floor;
  h.items.push_back(item);
  Placed p;
  p.item = static_cast<int>(h.items.size()) - 1;
  p.id = id;
  p.parent_id = item.parent_id;
  p.category = rule.category;
  p.model = &m;
  p.size = s;
  p.f = f;
  if (zone) {
    p.zone = *zone;
    p.has_zone = true;
  }
  p.quarter_turns = q;
  p.origin = origin;
  p.top_y = top_y;
  if (floor || m.kind == ModelKind::kSurface) placed_.push_back(p);
  hb_->Emit(id, m, s, origin, q);
}

bool RoomPlacer::TryFloor(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, const HouseRect& f, int q,
                          const Placed* parent, float clearance, bool zone_all_round, bool zone_front) {
  if (!interior_.Contains(f)) return false;
  HouseRect zone{};
  bool has_zone = false;
  if (clearance > 0 && zone_all_round) {
    zone = f.Expanded(clearance);
    has_zone = true;
  } else if (clearance > 0 && zone_front) {
    const Vec3f dir = Frame{{}, q}.DirToWorld({0, 0, 1});
    zone = f;
    // Along each axis the front points down, the zone is the strip of `clearance` beyond that face.
    auto front_strip = [&](float d, float lo, float hi, float* zone_lo, float* zone_hi) {
      if (d > 0.5f) {
        *zone_lo = hi;
        *zone_hi = hi + clearance;
      }
      if (d < -0.5f) {
        *zone_hi = lo;
        *zone_lo = lo - clearance;
      }
    };
    front_strip(dir.z, f.min_z, f.max_z, &zone.min_z, &zone.max_z);
    front_strip(dir.x, f.min_x, f.max_x, &zone.min_x, &zone.max_x);
    has_zone = true;
  }
  const int32_t parent_id = parent ? parent->id : -1;
  for (const Placed& p : placed_) {
    if (p.model->kind != ModelKind::kFloor) continue;
    if (f.Overlaps(p.f.Expanded(kItemGap))) return false;
    if (p.has_zone && f.Overlaps(p.zone)) {
      // Only the zone's owner's own children (chairs at its table) may stand in it.
      if (p.id != parent_id) return false;
    }
    if (has_zone && p.id != parent_id && zone.Overlaps(p.f)) return false;
  }
  for (const HouseRect& z : door_zones_) {
    if (f.Overlaps(z)) return false;
  }
  const float top = s.h;
  if (HangConflict(f, top)) return false;
  std::vector<const HouseRect*> obstacles;
  for (const Placed& p : placed_) {
    if (p.model->kind == ModelKind::kFloor) obstacles.push_back(&p.f);
  }
  obstacles.push_back(&f);
  if (!Reachable(obstacles)) return false;
  const HouseRect c = f;
  const Vec3f origin{0.5f * (c.min_x + c.max_x), 0, 0.5f * (c.min_z + c.max_z)};
  Commit(rule, m, s, f, q, origin, top, parent, has_zone ? &zone : nullptr, true);
  return true;
}

bool RoomPlacer::TryOn(const ObjectRule& rule, const ModelInfo& m, ModelSize s, Placed& parent) {
  const float pw = parent.size.w, pd = parent.size.d;
  s.w = std::min(s.w, pw - 0.04f);
  s.d = std::min(s.d, pd - 0.04f);
  if (s.w < m.width_m.lo * 0.7f || s.d < m.depth_m.lo * 0.7f) return false;
  if (parent.top_y + s.h > hb_->house().wall_height_m - 0.1f) return false;
  // Screens, sinks and microwaves stand at the back of the top; plants anywhere.
  const bool back = std::string(m.name) != "small_plant";
  const float lx = U(rng_, -(pw - s.w) / 2 + 0.02f, (pw - s.w) / 2 - 0.02f);
  const float lz = back ? -pd / 2 + s.d / 2 + 0.02f : U(rng_, -(pd - s.d) / 2 + 0.02f, (pd - s.d) / 2 - 0.02f);
  Frame pf{parent.origin, parent.quarter_turns};
  const Vec3f c = pf.ToWorld({lx, 0, lz});
  const bool swap = parent.quarter_turns % 2 == 1;
  const float ex = swap ? s.d : s.w, ez = swap ? s.w : s.d;
  const HouseRect f{c.x - ex / 2, c.z - ez / 2, c.x + ex / 2, c.z + ez / 2};
  for (const HouseRect& u : parent.top_used) {
    if (f.Overlaps(u.Expanded(0.02f))) return false;
  }
  if (HangConflict(f, parent.top_y + s.h)) return false;
  const Vec3f origin{c.x, parent.top_y, c.z};
  parent.top_used.push_back(f);
  const Placed copy = parent;  // Commit grows placed_, which may move `parent`
  Commit(rule, m, s, f, copy.quarter_turns, origin, copy.top_y + s.h, &copy, nullptr, false);
  return true;
}

bool RoomPlacer::TryHang(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, int side, float a, float y0) {
  const SideGeom g = SideOf(interior_, side);
  const float a0 = a - s.w / 2, a1 = a + s.w / 2;
  if (a0 < g.lo + kHangMargin || a1 > g.hi - kHangMargin) return false;
  if (y0 < 0.05f || y0 + s.h > hb_->house().wall_height_m - 0.1f) return false;
  for (const auto& [os, range] : openings_) {
    if (os == side && a0 < range.second && range.first < a1) return false;
  }
  for (const HangSpan& sp : spans_) {
    if (sp.side == side && a0 < sp.a1 + 0.1f && sp.a0 - 0.1f < a1) return false;
  }
  for (const Placed& p : placed_) {
    if (!TouchesSide(p.f, side)) continue;
    const float b0 = SideAlongX(side) ? p.f.min_x : p.f.min_z, b1 = SideAlongX(side) ? p.f.max_x : p.f.max_z;
    if (b0 < a1 + 0.05f && a0 - 0.05f < b1 && p.top_y > y0 - 0.05f) return false;
  }
  const float gap = 0.002f;
  const HouseRect f = FootprintAt(side, a, gap, s.w, s.d);
  const Vec3f origin{0.5f * (f.min_x + f.max_x), y0, 0.5f * (f.min_z + f.max_z)};
  spans_.push_back({side, a0, a1, y0, y0 + s.h});
  Commit(rule, m, s, f, side, origin, y0 + s.h, nullptr, nullptr, false);
  return true;
}

bool RoomPlacer::TryCeiling(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, float cx, float cz) {
  const HouseRect f{cx - s.w / 2, cz - s.d / 2, cx + s.w / 2, cz + s.d / 2};
  if (!interior_.Contains(f)) return false;
  const float y0 = hb_->house().wall_height_m - s.h;
  if (y0 < 2.0f) return false;  // keep lamps above door height
  for (const Placed& p : placed_) {
    if (p.f.Overlaps(f.Expanded(0.05f)) && p.top_y > y0 - 0.05f) return false;  // tall wardrobe below
  }
  Commit(rule, m, s, f, 0, {cx, y0, cz}, y0 + s.h, nullptr, nullptr, false);
  return true;
}

int RoomPlacer::PlaceOne(const ObjectRule& rule, const ModelInfo& m, int tries, Placed* parent) {
  const HouseRect& I = interior_;
  const float clearance = rule.clearance_m >= 0 ? rule.clearance_m : m.clearance_m;
  for (int t = 0; t < tries; ++t) {
    const ModelSize s = house::SampleModelSize(m, rng_, area_);
    switch (rule.place) {
      case PlaceMode::kWall:
      case PlaceMode::kCorner: {
        // Pick a side weighted by its length.
        const float lx = I.SizeX(), lz = I.SizeZ();
        const float pick = U(rng_, 0, 2 * (lx + lz));
        const int side = pick < lx ? 0 : pick < lx + lz ? 1 : pick < 2 * lx + lz ? 2 : 3;
        const SideGeom g = SideOf(I, side);
        const float lo = g.lo + kWallGap + s.w / 2, hi = g.hi - kWallGap - s.w / 2;
        if (lo > hi) continue;
        float a = U(rng_, lo, hi);
        if (rule.place == PlaceMode::kCorner) a = rng_.Uniform() < 0.5 ? lo : hi;
        const HouseRect f = FootprintAt(side, a, kWallGap, s.w, s.d);
        if (TryFloor(rule, m, s, f, side, nullptr, clearance, false, true)) return 1;
        break;
      }
      case PlaceMode::kCenter: {
        const bool along_x = I.SizeX() >= I.SizeZ();
        const int q = (along_x ? 0 : 1) + (rng_.Uniform() < 0.5 ? 2 : 0);
        const float ex = along_x ? s.w : s.d, ez = along_x ? s.d : s.w;
        float margin = clearance;
        float x0 = I.min_x + margin + ex / 2, x1 = I.max_x - margin - ex / 2;
        float z0 = I.min_z + margin + ez / 2, z1 = I.max_z - margin - ez / 2;
        if (x0 > x1 || z0 > z1) {
          margin = 0.5f;
          x0 = I.min_x + margin + ex / 2, x1 = I.max_x - margin - ex / 2;
          z0 = I.min_z + margin + ez / 2, z1 = I.max_z - margin - ez / 2;
          if (x0 > x1 || z0 > z1) continue;
        }
        // Prefer the middle of the room: average two uniform draws.
        const float x = 0.5f * (U(rng_, x0, x1) + U(rng_, x0, x1));
        const float z = 0.5f * (U(rng_, z0, z1) + U(rng_, z0, z1));
        const HouseRect f{x - ex / 2, z - ez / 2, x + ex / 2, z + ez / 2};
        if (TryFloor(rule, m, s, f, q, nullptr, clearance, true, false)) return 1;
        break;
      }
      case PlaceMode::kBeside: {
        if (!parent) return 0;
        const int side = parent->quarter_turns;
        if (!TouchesSide(parent->f, side)) return 0;
        const bool along_x = SideAlongX(side);
        const float pc =
            along_x ? 0.5f * (parent->f.min_x + parent->f.max_x) : 0.5f * (parent->f.min_z + parent->f.max_z);
        const float pw = parent->size.w;
        if (t == 0) beside_first_ = rng_.Uniform() < 0.5 ? 1 : 0;
        const float dir = (t + beside_first_) % 2 == 0 ? 1.0f : -1.0f;  // alternate sides of the parent
        const float a = pc + dir * (pw / 2 + kItemGap + 0.01f + s.w / 2);
        const HouseRect f = FootprintAt(side, a, kWallGap, s.w, s.d);
        if (TryFloor(rule, m, s, f, side, parent, 0, false, false)) return 1;
        break;
      }
      case PlaceMode::kFront: {
        if (!parent) return 0;
        const std::string name = m.name;
        const bool seat = name == "chair" || name == "armchair" || name == "stool";
        const int q = (parent->quarter_turns + (seat ? 2 : 0)) & 3;
        Frame pf{parent->origin, parent->quarter_turns};
        const float gap = seat ? 0.05f : 0.4f;
        const float lateral = U(rng_, -0.1f, 0.1f) * std::max(0.0f, parent->size.w - s.w);
        const Vec3f c = pf.ToWorld({lateral, 0, parent->size.d / 2 + gap + s.d / 2});
        const bool swap = q % 2 == 1;
        const float ex = swap ? s.d : s.w, ez = swap ? s.w : s.d;
        const HouseRect f{c.x - ex / 2, c.z - ez / 2, c.x + ex / 2, c.z + ez / 2};
        if (TryFloor(rule, m, s, f, q, parent, 0, false, false)) return 1;
        break;
      }
      case PlaceMode::kOn: {
        if (!parent) return 0;
        if (TryOn(rule, m, s, *parent)) return 1;
        break;
      }
      case PlaceMode::kHang:
      case PlaceMode::kWindow: {
        const int side = static_cast<int>(rng_.UniformInt(4));
        if (rule.place == PlaceMode::kWindow && !SideExterior(side)) continue;
        const SideGeom g = SideOf(I, side);
        const float lo = g.lo + kHangMargin + s.w / 2, hi = g.hi - kHangMargin - s.w / 2;
        if (lo > hi) continue;
        const float a = U(rng_, lo, hi);
        const std::string name = m.name;
        float y0;
        ModelSize sz = s;
        if (rule.place == PlaceMode::kWindow) {
          y0 = U(rng_, 0.85f, 0.95f);
          sz.h = std::min(s.h, hb_->house().wall_height_m - 0.25f - y0);
        } else if (name == "wall_tv") {
          y0 = U(rng_, 1.0f, 1.2f) - s.h / 2;
        } else if (name == "door") {
          y0 = 0.0f;
        } else {
          y0 = U(rng_, 1.45f, 1.65f) - s.h / 2;
        }
        if (TryHang(rule, m, sz, side, a, y0)) return 1;
        break;
      }
      case PlaceMode::kCeiling: {
        const float cx = 0.5f * (I.min_x + I.max_x) + U(rng_, -0.15f, 0.15f) * I.SizeX();
        const float cz = 0.5f * (I.min_z + I.max_z) + U(rng_, -0.15f, 0.15f) * I.SizeZ();
        if (TryCeiling(rule, m, s, cx, cz)) return 1;
        break;
      }
      case PlaceMode::kAround: return 0;  // handled by Apply
    }
  }
  return 0;
}

int RoomPlacer::Apply(const ObjectRule& rule, bool force, int tries_scale) {
  const ModelInfo* m = house::FindModel(rule.model);
  if (!m) return 0;
  auto count = [&]() {
    const int n =
        rule.count.lo + static_cast<int>(rng_.UniformInt(static_cast<uint32_t>(rule.count.hi - rule.count.lo + 1)));
    // Rules that allow several instances get proportionally more in rooms larger than their type's range
    // (big fixed-footprint houses); single-instance rules (one bed, one fridge) stay single.
    return rule.count.hi >= 2 ? static_cast<int>(std::lround(n * area_scale_)) : n;
  };
  const bool per_parent =
      rule.place == PlaceMode::kBeside || rule.place == PlaceMode::kFront || rule.place == PlaceMode::kAround;
  int placed = 0;
  if (!per_parent && rule.place != PlaceMode::kOn) {
    if (!force && rng_.Uniform() >= rule.probability) return 0;
    const int n = force ? 1 : count();
    for (int k = 0; k < n; ++k) placed += PlaceOne(rule, *m, 30 * tries_scale, nullptr);
    return placed;
  }
  // Parents: earlier objects of this room in the listed categories (indices; placed_ grows meanwhile).
  std::vector<size_t> parents;
  for (size_t i = 0; i < placed_.size(); ++i) {
    if (std::find(rule.parents.begin(), rule.parents.end(), placed_[i].category) != rule.parents.end() &&
        placed_[i].model->kind == ModelKind::kFloor && (rule.place != PlaceMode::kOn || placed_[i].model->surface)) {
      parents.push_back(i);
    }
  }
  if (parents.empty()) return 0;
  if (rule.place == PlaceMode::kOn) {
    if (!force && rng_.Uniform() >= rule.probability) return 0;
    const int n = force ? 1 : count();
    for (int k = 0; k < n; ++k) {
      for (int t = 0; t < 4 * tries_scale; ++t) {
        const size_t pi = parents[rng_.UniformInt(static_cast<uint32_t>(parents.size()))];
        Placed& parent = placed_[pi];
        if (PlaceOne(rule, *m, 1, &parent)) {
          ++placed;
          break;
        }
      }
    }
    return placed;
  }
  for (size_t pi : parents) {
    if (!force && rng_.Uniform() >= rule.probability) continue;
    const int n = force ? 1 : count();
    if (rule.place == PlaceMode::kAround) {
      // Chair slots: along both long sides of the table, then at its ends; first n that fit.
      const Placed parent = placed_[pi];
      const float pw = parent.size.w, pd = parent.size.d;
      const int per_side = std::max(1, static_cast<int>((pw + 0.1f) / 0.62f));
      struct Slot {
        float x, z;
        int q_rel;
      };
      std::vector<Slot> slots;
      for (int k = 0; k < per_side; ++k) {
        const float x = -pw / 2 + pw * (k + 0.5f) / per_side;
        slots.push_back({x, 1, 2});
        slots.push_back({x, -1, 0});
      }
      slots.push_back({1, 0, 3});
      slots.push_back({-1, 0, 1});
      int got = 0;
      for (const Slot& sl : slots) {
        if (got >= n) break;
        for (int t = 0; t < 3 * tries_scale; ++t) {
          const ModelSize s = house::SampleModelSize(*m, rng_, area_);
          const float gap = 0.05f;
          Vec3f local;
          if (sl.q_rel == 2 || sl.q_rel == 0)
            local = {sl.x, 0, sl.z * (pd / 2 + gap + s.d / 2)};
          else
            local = {sl.x * (pw / 2 + gap + s.d / 2), 0, 0};
          const Frame pf{parent.origin, parent.quarter_turns};
          const Vec3f c = pf.ToWorld(local);
          const int q = (parent.quarter_turns + sl.q_rel) & 3;
          const bool swap = q % 2 == 1;
          const float ex = swap ? s.d : s.w, ez = swap ? s.w : s.d;
          const HouseRect f{c.x - ex / 2, c.z - ez / 2, c.x + ex / 2, c.z + ez / 2};
          if (TryFloor(rule, *m, s, f, q, &parent, 0, false, false)) {
            ++got;
            break;
          }
        }
      }
      placed += got;
      continue;
    }
    for (int k = 0; k < n; ++k) {
      Placed parent = placed_[pi];  // copy: placed_ may grow
      placed += PlaceOne(rule, *m, 2 * tries_scale, &parent);
    }
  }
  return placed;
}

}  // namespace bn::house
