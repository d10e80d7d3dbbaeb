#include "src/gen/house_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>

#include "src/core/rng.h"
#include "src/gen/house_furniture.h"
#include "src/gen/house_mesh_builder.h"

namespace bn {

const char kHouseGeneratorVersion[] = "housegen-1";

namespace {

using house::Frame;
using house::MeshBuilder;
using house::ModelInfo;
using house::ModelKind;
using house::ModelSize;
using house::Rgb;

constexpr float kEps = 1e-4f;
constexpr float kWallGap = 0.02f;       // furniture back to the wall face
constexpr float kItemGap = 0.03f;       // between two pieces of furniture
constexpr float kCornerMargin = 0.15f;  // an opening keeps this far from the perpendicular wall's face
constexpr float kZoneSide = 0.10f;      // door clearance zones extend this far beyond the opening
constexpr float kCell = 0.05f;          // reachability grid
constexpr float kReach = 0.5f;          // every floor item must have free space this close to it
// Reachability is checked for a slightly fatter agent, so every passage between furniture is at least
// 2 * (radius + margin) wide and survives a navmesh's voxel rounding (Recast erodes in whole cells).
constexpr float kReachMargin = 0.07f;
constexpr float kMaxAspect = 2.8f;      // longest / shortest side of a room (hallways exempt)
constexpr float kHangMargin = 0.10f;    // wall items keep this far from openings and corners
constexpr int kLayoutAttempts = 120;
constexpr int kMaxFurnishings = 12;     // furnished layouts tried before one is kept with gaps

CounterRng MakeRng(uint64_t seed, int house_index, const char* purpose, uint64_t sub) {
  return CounterRng(seed, HashString(purpose) ^ (sub * 0x9E3779B97F4A7C15ull), static_cast<uint64_t>(house_index));
}

float U(CounterRng& rng, float lo, float hi) { return static_cast<float>(rng.Uniform(lo, hi)); }

template <class T>
void Shuffle(std::vector<T>& v, CounterRng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.UniformInt(static_cast<uint32_t>(i))]);
}

// ------------------------------------------------------------------------------------------------
// Composition and layout

struct PlannedRoom {
  int type = -1;
  float area = 0;  // target m^2 (0 for the hallway)
  HouseRect rect;
};

std::vector<PlannedRoom> Compose(const HouseConfig& c, CounterRng& rng) {
  // A fixed footprint caps the room count at about one room per 11 m^2 (never below rooms.lo).
  int hi = c.rooms.hi;
  if (c.fixed_footprint_x_m > 0) {
    const int cap = static_cast<int>(c.fixed_footprint_x_m * c.fixed_footprint_z_m / 11.0f);
    hi = std::max(c.rooms.lo, std::min(hi, cap));
  }
  const int n = c.rooms.lo + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(hi - c.rooms.lo + 1)));
  int hall = -1;
  for (size_t t = 0; t < c.room_types.size(); ++t) {
    if (c.room_types[t].zone == RoomZone::kHall) hall = static_cast<int>(t);
  }
  const bool draw_hall = rng.Uniform() < c.hallway_probability;
  const bool with_hall = hall >= 0 && c.room_types[hall].count.hi >= 1 &&
                         (c.room_types[hall].count.lo >= 1 || (n >= 6 && draw_hall));
  std::vector<int> counts(c.room_types.size(), 0);
  int total = 0;
  for (size_t t = 0; t < c.room_types.size(); ++t) {
    if (static_cast<int>(t) == hall) continue;
    counts[t] = c.room_types[t].count.lo;
    total += counts[t];
  }
  const int target = n - (with_hall ? 1 : 0);
  while (total < target) {
    double sum = 0;
    for (size_t t = 0; t < c.room_types.size(); ++t) {
      if (static_cast<int>(t) != hall && counts[t] < c.room_types[t].count.hi) sum += c.room_types[t].weight;
    }
    if (sum <= 0) break;
    double pick = rng.Uniform() * sum;
    for (size_t t = 0; t < c.room_types.size(); ++t) {
      if (static_cast<int>(t) == hall || counts[t] >= c.room_types[t].count.hi) continue;
      pick -= c.room_types[t].weight;
      if (pick < 0 || t + 1 == c.room_types.size()) {
        ++counts[t];
        ++total;
        break;
      }
    }
  }
  std::vector<PlannedRoom> rooms;
  for (size_t t = 0; t < c.room_types.size(); ++t) {
    const RangeF a = c.room_types[t].area_m2;
    for (int k = 0; k < counts[t]; ++k) {
      // With several rooms of a type the first is the main one (main bedroom): upper half of the range.
      float lo = a.lo, hi = a.hi;
      if (counts[t] >= 2) {
        const float mid = 0.5f * (a.lo + a.hi);
        (k == 0 ? lo : hi) = mid;
      }
      rooms.push_back({static_cast<int>(t), U(rng, lo, hi), {}});
    }
  }
  if (with_hall) rooms.push_back({hall, 0.0f, {}});
  return rooms;
}

// Treemap: recursively splits `r` into two ordered groups of rooms with areas in proportion, trying split
// points in both orientations and keeping the tree whose worst room shape is best. Up to
// kTreemapExhaustive rooms every split point is tried; above, only the kTreemapCandidates most balanced.
constexpr size_t kTreemapExhaustive = 6;
constexpr size_t kTreemapCandidates = 3;

// >= 1 when a room of `spec` fits `r` (shortest side and aspect limits); larger is better.
float ShapeScore(const RoomTypeSpec& spec, const HouseRect& r) {
  const float lo = std::min(r.SizeX(), r.SizeZ()), hi = std::max(r.SizeX(), r.SizeZ());
  if (lo <= 0) return 0;
  const float side = lo / spec.min_side_m;
  return spec.zone == RoomZone::kHall ? side : std::min(side, kMaxAspect / (hi / lo));
}

float Treemap(const HouseConfig& c, const HouseRect& r, const int* ids, size_t n, std::vector<PlannedRoom>& rooms) {
  if (n == 0) return 1e9f;
  if (n == 1) {
    rooms[ids[0]].rect = r;
    return ShapeScore(c.room_types[rooms[ids[0]].type], r);
  }
  std::vector<float> prefix(n + 1, 0.0f);
  for (size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + rooms[ids[i]].area;
  const float total = prefix[n];
  auto split = [&](size_t k, bool along_x) {
    HouseRect a = r, b = r;
    if (along_x) a.max_x = b.min_x = r.min_x + r.SizeX() * prefix[k] / total;
    else a.max_z = b.min_z = r.min_z + r.SizeZ() * prefix[k] / total;
    return std::make_pair(a, b);
  };
  std::vector<size_t> ks;
  for (size_t k = 1; k < n; ++k) ks.push_back(k);
  if (n > kTreemapExhaustive) {
    std::stable_sort(ks.begin(), ks.end(), [&](size_t a, size_t b) {
      return std::fabs(prefix[a] - total / 2) < std::fabs(prefix[b] - total / 2);
    });
    ks.resize(kTreemapCandidates);
  }
  float best = -1;
  size_t best_k = 1;
  bool best_x = true;
  for (size_t k : ks) {
    for (bool along_x : {true, false}) {
      const auto [a, b] = split(k, along_x);
      const float s = std::min(Treemap(c, a, ids, k, rooms), Treemap(c, b, ids + k, n - k, rooms));
      if (s > best) {
        best = s;
        best_k = k;
        best_x = along_x;
      }
    }
  }
  const auto [a, b] = split(best_k, best_x);
  Treemap(c, a, ids, best_k, rooms);
  Treemap(c, b, ids + best_k, n - best_k, rooms);
  return best;
}

void Treemap(const HouseConfig& c, const HouseRect& r, const std::vector<int>& ids, std::vector<PlannedRoom>& rooms) {
  Treemap(c, r, ids.data(), ids.size(), rooms);
}

bool ShapesOk(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, float relax) {
  for (const PlannedRoom& p : rooms) {
    const RoomTypeSpec& spec = c.room_types[p.type];
    const float lo = std::min(p.rect.SizeX(), p.rect.SizeZ()), hi = std::max(p.rect.SizeX(), p.rect.SizeZ());
    if (lo < spec.min_side_m * relax) return false;
    if (spec.zone != RoomZone::kHall && hi > lo * kMaxAspect / relax) return false;
  }
  return true;
}

// Layout variants, in the layout frame (x along the corridor):
//   kCorridor  private rooms in a row along a hallway, public rooms treemapped on its other side;
//              optionally the largest public room spans the full depth at x = 0 and the hallway starts there
//   kDouble    public rooms treemapped in a block at x = 0; the hallway runs from it with private rooms
//              in rows on both sides (a double-loaded corridor)
//   kZones     no hallway: all rooms treemapped, public ones first
// Planning samples the parameters and derives the footprint they want from the rooms' areas and
// minimum sides; realising fits them into the final footprint (which may be clamped or fixed).
enum class Variant { kCorridor, kDouble, kZones };

struct LayoutPlan {
  Variant variant = Variant::kZones;
  int hall = -1;
  float hw = 1.1f;              // hallway width
  float depth[2] = {3.5f, 3.5f};  // private row depths (kCorridor uses depth[0])
  int living = -1;              // kCorridor: public room spanning the full depth, or -1
  float living_w = 0;
  float block_w = 0;            // kDouble: width of the public block
  std::vector<int> pub, priv, row[2];
  float W = 0, D = 0;           // wanted footprint
};

float RowWidth(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, const std::vector<int>& row, float depth) {
  float w = 0;
  for (int i : row) w += std::max(rooms[i].area / depth, c.room_types[rooms[i].type].min_side_m * 1.03f);
  return w;
}

float MaxMinSide(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, const std::vector<int>& ids) {
  float m = 0;
  for (int i : ids) m = std::max(m, c.room_types[rooms[i].type].min_side_m);
  return m;
}

LayoutPlan PlanLayout(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, CounterRng& rng) {
  LayoutPlan p;
  float area = 0;
  for (size_t i = 0; i < rooms.size(); ++i) {
    const RoomZone z = c.room_types[rooms[i].type].zone;
    area += rooms[i].area;
    if (z == RoomZone::kHall) p.hall = static_cast<int>(i);
    else (z == RoomZone::kPublic ? p.pub : p.priv).push_back(static_cast<int>(i));
  }
  Shuffle(p.pub, rng);
  Shuffle(p.priv, rng);
  const bool can_hall = p.hall >= 0 && !p.pub.empty() && !p.priv.empty();
  if (can_hall) {
    const double corridor = p.priv.size() >= 4 ? 0.25 : 0.8;
    p.variant = p.priv.size() >= 2 && rng.Uniform() >= corridor ? Variant::kDouble : Variant::kCorridor;
    const RoomTypeSpec& hs = c.room_types[rooms[p.hall].type];
    p.hw = U(rng, hs.min_side_m, hs.min_side_m + 0.3f);
  }
  if (p.variant == Variant::kCorridor) {
    p.depth[0] = U(rng, 3.0f, 4.2f);
    p.row[0] = p.priv;
    const float L = RowWidth(c, rooms, p.row[0], p.depth[0]);
    std::vector<int> band = p.pub;
    if (p.pub.size() >= 2 && rng.Uniform() < 0.5) {
      p.living = *std::max_element(p.pub.begin(), p.pub.end(), [&](int a, int b) { return rooms[a].area < rooms[b].area; });
      band.erase(std::find(band.begin(), band.end(), p.living));
    }
    float a_band = 0;
    for (int i : band) a_band += rooms[i].area;
    const float dp = std::max(a_band / L, MaxMinSide(c, rooms, band) * 1.05f);
    p.D = p.depth[0] + p.hw + dp;
    p.W = L;
    if (p.living >= 0) {
      p.living_w = std::max({rooms[p.living].area / p.D, c.room_types[rooms[p.living].type].min_side_m * 1.05f,
                             p.D / kMaxAspect * 1.05f});
      p.W += p.living_w;
    }
  } else if (p.variant == Variant::kDouble) {
    float sum[2] = {0, 0};
    for (int i : p.priv) {
      const int r = sum[0] <= sum[1] ? 0 : 1;
      p.row[r].push_back(i);
      sum[r] += rooms[i].area;
    }
    p.depth[0] = U(rng, 3.0f, 4.2f);
    p.depth[1] = U(rng, 3.0f, 4.2f);
    const float L = std::max(RowWidth(c, rooms, p.row[0], p.depth[0]), RowWidth(c, rooms, p.row[1], p.depth[1]));
    p.D = p.depth[0] + p.hw + p.depth[1];
    float a_pub = 0;
    for (int i : p.pub) a_pub += rooms[i].area;
    p.block_w = std::max(a_pub / p.D, MaxMinSide(c, rooms, p.pub) * 1.05f);
    p.W = p.block_w + L;
  } else {
    p.W = std::sqrt(area * U(rng, 1.0f, 1.6f));
    p.D = area / p.W;
  }
  return p;
}

// Fills a row of rooms along x in [x0, x1] x [z0, z1], widths proportional to the planned ones.
void FillRow(const HouseConfig& c, std::vector<PlannedRoom>& rooms, const std::vector<int>& row, float x0, float x1,
             float z0, float z1, float planned_depth) {
  std::vector<float> w;
  float sum = 0;
  for (int i : row) {
    w.push_back(std::max(rooms[i].area / planned_depth, c.room_types[rooms[i].type].min_side_m * 1.03f));
    sum += w.back();
  }
  float x = x0;
  for (size_t k = 0; k < row.size(); ++k) {
    const float wk = k + 1 == row.size() ? x1 - x : (x1 - x0) * w[k] / sum;
    rooms[row[k]].rect = {x, z0, x + wk, z1};
    x += wk;
  }
}

void RealizeLayout(const HouseConfig& c, const LayoutPlan& p, std::vector<PlannedRoom>& rooms, float W, float D) {
  const float sx = W / p.W;
  if (p.variant == Variant::kCorridor) {
    const float sy = (D - p.hw) / (p.D - p.hw);
    const float dq = p.depth[0] * sy;
    float x0 = 0;
    std::vector<int> band = p.pub;
    if (p.living >= 0) {
      x0 = p.living_w * sx;
      rooms[p.living].rect = {0, 0, x0, D};
      band.erase(std::find(band.begin(), band.end(), p.living));
    }
    FillRow(c, rooms, p.row[0], x0, W, 0, dq, p.depth[0]);
    rooms[p.hall].rect = {x0, dq, W, dq + p.hw};
    Treemap(c, {x0, dq + p.hw, W, D}, band, rooms);
  } else if (p.variant == Variant::kDouble) {
    const float sy = (D - p.hw) / (p.D - p.hw);
    const float d0 = p.depth[0] * sy;
    const float xs = p.block_w * sx;
    FillRow(c, rooms, p.row[0], xs, W, 0, d0, p.depth[0]);
    FillRow(c, rooms, p.row[1], xs, W, d0 + p.hw, D, p.depth[1]);
    rooms[p.hall].rect = {xs, d0, W, d0 + p.hw};
    Treemap(c, {0, 0, xs, D}, p.pub, rooms);
  } else {
    // Public rooms first, so the tree tends to keep each zone together.
    std::vector<int> all = p.pub;
    all.insert(all.end(), p.priv.begin(), p.priv.end());
    Treemap(c, {0, 0, W, D}, all, rooms);
  }
}

// ------------------------------------------------------------------------------------------------
// Doors

struct Adjacency {
  int a = -1, b = -1;
  bool along_x = true;  // shared wall runs along x
  float coord = 0;      // the wall line
  float lo = 0, hi = 0; // usable interval for an opening (corner margins removed)
  float weight = 0;
};

float PairWeight(const RoomTypeSpec& a, const RoomTypeSpec& b) {
  if (a.leaf && b.leaf) return 0;
  if (a.leaf || b.leaf) {
    const RoomTypeSpec& o = a.leaf ? b : a;
    return o.zone == RoomZone::kHall ? 1.0f : o.zone == RoomZone::kPrivate ? 0.6f : 0.15f;
  }
  if (a.zone == RoomZone::kHall || b.zone == RoomZone::kHall) return 1.0f;
  if (a.zone == RoomZone::kPublic && b.zone == RoomZone::kPublic) return 1.0f;
  if (a.zone != b.zone) return 0.35f;
  return 0.12f;  // private-private (bedroom through bedroom)
}

std::vector<Adjacency> FindAdjacencies(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, float t,
                                       float min_len) {
  std::vector<Adjacency> out;
  const float m = t / 2 + kCornerMargin;
  for (size_t i = 0; i < rooms.size(); ++i) {
    for (size_t j = i + 1; j < rooms.size(); ++j) {
      const HouseRect& A = rooms[i].rect;
      const HouseRect& B = rooms[j].rect;
      Adjacency adj;
      adj.a = static_cast<int>(i);
      adj.b = static_cast<int>(j);
      bool shared = false;
      if (std::fabs(A.max_x - B.min_x) < kEps || std::fabs(B.max_x - A.min_x) < kEps) {
        adj.along_x = false;
        adj.coord = std::fabs(A.max_x - B.min_x) < kEps ? A.max_x : A.min_x;
        adj.lo = std::max(A.min_z, B.min_z) + m;
        adj.hi = std::min(A.max_z, B.max_z) - m;
        shared = true;
      } else if (std::fabs(A.max_z - B.min_z) < kEps || std::fabs(B.max_z - A.min_z) < kEps) {
        adj.along_x = true;
        adj.coord = std::fabs(A.max_z - B.min_z) < kEps ? A.max_z : A.min_z;
        adj.lo = std::max(A.min_x, B.min_x) + m;
        adj.hi = std::min(A.max_x, B.max_x) - m;
        shared = true;
      }
      if (!shared) continue;
      // The short end of a hallway is one opening wide: let the door run up to the wall faces there.
      for (const size_t k : {i, j}) {
        const HouseRect& h = rooms[k].rect;
        if (c.room_types[rooms[k].type].zone != RoomZone::kHall) continue;
        const bool end_wall = (adj.along_x && h.SizeX() < h.SizeZ()) || (!adj.along_x && h.SizeZ() < h.SizeX());
        const float side = adj.along_x ? h.SizeX() : h.SizeZ();
        if (end_wall && adj.hi - adj.lo + 2 * m >= side - kEps) {
          adj.lo -= kCornerMargin - 0.02f;
          adj.hi += kCornerMargin - 0.02f;
        }
      }
      if (adj.hi - adj.lo < min_len) continue;
      adj.weight = PairWeight(c.room_types[rooms[i].type], c.room_types[rooms[j].type]);
      if (adj.weight > 0) out.push_back(adj);
    }
  }
  return out;
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

HouseDoor MakeOpening(const HouseConfig& c, const Adjacency& adj, bool open, bool leaf, float wall_h,
                      CounterRng& rng) {
  HouseDoor d;
  d.room_a = adj.a;
  d.room_b = adj.b;
  d.wall_along_x = adj.along_x;
  d.wall_coord = adj.coord;
  const float avail = adj.hi - adj.lo;
  float w;
  if (open) {
    w = std::min(avail, U(rng, c.open_passage_width_m.lo, c.open_passage_width_m.hi));
    d.open_passage = true;
    d.height_m = wall_h;
  } else {
    const float hi = leaf ? 0.5f * (c.door_width_m.lo + c.door_width_m.hi) : c.door_width_m.hi;
    w = std::min(avail, U(rng, c.door_width_m.lo, hi));
    d.height_m = c.door_height_m;
  }
  d.start = U(rng, adj.lo, adj.hi - w);
  d.end = d.start + w;
  return d;
}

// Spanning tree over the non-leaf rooms (randomised maximum-weight), each leaf room hung on its best
// non-leaf neighbour, then a few loops between public rooms and the hallway.
bool ConnectRooms(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, float t, float wall_h,
                  CounterRng& rng, std::vector<HouseDoor>* doors) {
  const std::vector<Adjacency> adj = FindAdjacencies(c, rooms, t, c.door_width_m.lo);
  auto spec = [&](int i) -> const RoomTypeSpec& { return c.room_types[rooms[i].type]; };
  std::vector<float> key(adj.size());
  for (size_t e = 0; e < adj.size(); ++e) key[e] = adj[e].weight * U(rng, 0.5f, 1.5f);
  std::vector<size_t> order(adj.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return key[x] > key[y]; });
  std::vector<int> parent(rooms.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> used(adj.size(), false);
  for (size_t e : order) {
    const Adjacency& a = adj[e];
    if (spec(a.a).leaf || spec(a.b).leaf) continue;
    const int ra = Find(parent, a.a), rb = Find(parent, a.b);
    if (ra == rb) continue;
    parent[ra] = rb;
    used[e] = true;
  }
  int root = -1;
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (spec(static_cast<int>(i)).leaf) continue;
    const int r = Find(parent, static_cast<int>(i));
    if (root < 0) root = r;
    if (r != root) return false;
  }
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (!spec(static_cast<int>(i)).leaf) continue;
    long best = -1;
    float best_key = 0;
    for (size_t e = 0; e < adj.size(); ++e) {
      const int other = adj[e].a == static_cast<int>(i) ? adj[e].b : adj[e].b == static_cast<int>(i) ? adj[e].a : -1;
      if (other < 0 || spec(other).leaf) continue;
      const float k = adj[e].weight * U(rng, 0.7f, 1.3f);
      if (k > best_key) {
        best_key = k;
        best = static_cast<long>(e);
      }
    }
    if (best < 0) return false;
    used[best] = true;
  }
  int extra = 0;
  for (size_t e : order) {
    if (used[e] || extra >= c.max_extra_doors) continue;
    const RoomTypeSpec& A = spec(adj[e].a);
    const RoomTypeSpec& B = spec(adj[e].b);
    if (A.leaf || B.leaf || A.zone == RoomZone::kPrivate || B.zone == RoomZone::kPrivate) continue;
    if (rng.Uniform() < c.extra_door_probability) {
      used[e] = true;
      ++extra;
    }
  }
  for (size_t e = 0; e < adj.size(); ++e) {
    if (!used[e]) continue;
    const RoomTypeSpec& A = spec(adj[e].a);
    const RoomTypeSpec& B = spec(adj[e].b);
    const bool both_public = A.zone == RoomZone::kPublic && B.zone == RoomZone::kPublic;
    const bool open = both_public && rng.Uniform() < c.open_plan_probability;
    doors->push_back(MakeOpening(c, adj[e], open, A.leaf || B.leaf, wall_h, rng));
  }
  return true;
}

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
  if (type.find("bed") != std::string::npos && rng.Uniform() < 0.5) return house::Jitter(Pick(kCarpets, rng), rng, 0.05f);
  return house::Jitter(Pick(kWoodFloors, rng), rng, 0.05f);
}

// Room side s: 0 = min z, 1 = min x, 2 = max z, 3 = max x. Furniture backing onto side s faces
// inward with quarter_turns = s.
bool SideAlongX(int s) { return s % 2 == 0; }

struct SideGeom {
  float face;    // the wall face coordinate (interior) or the wall line (rect)
  float lo, hi;  // along-wall extent
  float inward;  // +1 or -1 along the across axis
};

SideGeom SideOf(const HouseRect& r, int s) {
  switch (s) {
    case 0: return {r.min_z, r.min_x, r.max_x, 1};
    case 1: return {r.min_x, r.min_z, r.max_z, 1};
    case 2: return {r.max_z, r.min_x, r.max_x, -1};
    default: return {r.max_x, r.min_z, r.max_z, -1};
  }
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

// ------------------------------------------------------------------------------------------------
// Furniture placement

struct Placed {
  int item = -1;               // index into house.items
  int32_t id = -1, parent_id = -1;
  std::string category;
  const ModelInfo* model = nullptr;
  ModelSize size;
  HouseRect f;                 // footprint
  HouseRect zone;              // keep-free zone (empty when has_zone is false)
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
  float area_scale_ = 1;                // room area / its type's largest area, clamped to [1, 3]
  std::vector<Vec3f> seeds_;            // points just inside each door of the room
  std::vector<HouseRect> door_zones_;   // clearance zones overlapping the room
  std::vector<std::pair<int, std::pair<float, float>>> openings_;  // side, along range (+margin)
};

class HouseBuilder {
 public:
  HouseBuilder(const HouseConfig& c, uint64_t seed, int index) : c_(c), seed_(seed), index_(index), mb_(&h_.mesh) {}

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
    return SideAlongX(side) ? std::fabs(std::fabs(g.face) - half_z) < kEps : std::fabs(std::fabs(g.face) - half_x) < kEps;
  }

 private:
  bool Layout(CounterRng& rng, std::vector<PlannedRoom>& rooms, int attempt, float* size_x, float* size_z);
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
      state[static_cast<size_t>(k) * nx + i] = (x > I.min_x + r && x < I.max_x - r && z > I.min_z + r && z < I.max_z - r);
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
    if (dir.z > 0.5f) { zone.min_z = f.max_z; zone.max_z = f.max_z + clearance; }
    if (dir.z < -0.5f) { zone.max_z = f.min_z; zone.min_z = f.min_z - clearance; }
    if (dir.x > 0.5f) { zone.min_x = f.max_x; zone.max_x = f.max_x + clearance; }
    if (dir.x < -0.5f) { zone.max_x = f.min_x; zone.min_x = f.min_x - clearance; }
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

bool RoomPlacer::TryHang(const ObjectRule& rule, const ModelInfo& m, const ModelSize& s, int side, float a,
                         float y0) {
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
        const float pc = along_x ? 0.5f * (parent->f.min_x + parent->f.max_x) : 0.5f * (parent->f.min_z + parent->f.max_z);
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
      case PlaceMode::kAround:
        return 0;  // handled by Apply
    }
  }
  return 0;
}

int RoomPlacer::Apply(const ObjectRule& rule, bool force, int tries_scale) {
  const ModelInfo* m = house::FindModel(rule.model);
  if (!m) return 0;
  auto count = [&]() {
    const int n = rule.count.lo + static_cast<int>(rng_.UniformInt(static_cast<uint32_t>(rule.count.hi - rule.count.lo + 1)));
    // Rules that allow several instances get proportionally more in rooms larger than their type's range
    // (big fixed-footprint houses); single-instance rules (one bed, one fridge) stay single.
    return rule.count.hi >= 2 ? static_cast<int>(std::lround(n * area_scale_)) : n;
  };
  const bool per_parent = rule.place == PlaceMode::kBeside || rule.place == PlaceMode::kFront ||
                          rule.place == PlaceMode::kAround;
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
      struct Slot { float x, z; int q_rel; };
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
          if (sl.q_rel == 2 || sl.q_rel == 0) local = {sl.x, 0, sl.z * (pd / 2 + gap + s.d / 2)};
          else local = {sl.x * (pw / 2 + gap + s.d / 2), 0, 0};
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

// ------------------------------------------------------------------------------------------------

bool HouseBuilder::Layout(CounterRng& rng, std::vector<PlannedRoom>& rooms, int attempt, float* size_x, float* size_z) {
  // Drop the hallway when the rooms cannot line it (no public or no private room).
  LayoutPlan plan = PlanLayout(c_, rooms, rng);
  if (plan.hall >= 0 && plan.variant == Variant::kZones) return false;
  float W = plan.W, D = plan.D;
  // World footprint (X, Z) = (W, D), or (D, W) when transposed; pick the orientation the limits cut least.
  bool transposed = false;
  if (c_.fixed_footprint_x_m > 0) {
    const float fx = c_.fixed_footprint_x_m, fz = c_.fixed_footprint_z_m;
    // Corridors run along the long side.
    transposed = plan.variant == Variant::kZones ? rng.Uniform() < 0.5 : fz > fx;
    W = transposed ? fz : fx;
    D = transposed ? fx : fz;
  } else {
    auto fit = [&](float x, float z, float* cx, float* cz) {
      *cx = std::clamp(x, c_.footprint_min_m.lo, c_.footprint_max_m.lo);
      *cz = std::clamp(z, c_.footprint_min_m.hi, c_.footprint_max_m.hi);
      return std::fabs(std::log(*cx / x)) + std::fabs(std::log(*cz / z));
    };
    float x0, z0, x1, z1;
    const float e0 = fit(W, D, &x0, &z0), e1 = fit(D, W, &x1, &z1);
    transposed = std::fabs(e0 - e1) < 1e-3f ? rng.Uniform() < 0.5 : e1 < e0;
    W = transposed ? z1 : x0;
    D = transposed ? x1 : z0;
  }
  // Relax the shape limits a little for late attempts so that a layout is always found.
  const float relax = attempt < kLayoutAttempts / 2 ? 1.0f : 0.85f;
  // Area shares can leave a small room (a bathroom beside a big bedroom) narrower than its minimum:
  // grow such rooms' areas and lay out again, a few times.
  for (int pass = 0; pass < 4; ++pass) {
    RealizeLayout(c_, plan, rooms, W, D);
    bool grown = false;
    for (PlannedRoom& p : rooms) {
      const RoomTypeSpec& spec = c_.room_types[p.type];
      const float lo = std::min(p.rect.SizeX(), p.rect.SizeZ());
      if (spec.zone != RoomZone::kHall && lo < spec.min_side_m * relax) {
        p.area *= spec.min_side_m * 1.08f / std::max(lo, 0.1f);
        grown = true;
      }
    }
    if (!grown) break;
  }
  if (!ShapesOk(c_, rooms, relax)) return false;
  // Random mirroring for variety, then the transpose, then centre the footprint on the origin.
  const bool mirror_x = rng.Uniform() < 0.5, mirror_z = rng.Uniform() < 0.5;
  for (PlannedRoom& p : rooms) {
    HouseRect r = p.rect;
    if (mirror_x) r = {W - r.max_x, r.min_z, W - r.min_x, r.max_z};
    if (mirror_z) r = {r.min_x, D - r.max_z, r.max_x, D - r.min_z};
    if (transposed) r = {r.min_z, r.min_x, r.max_z, r.max_x};
    p.rect = r;
  }
  if (transposed) std::swap(W, D);
  for (PlannedRoom& p : rooms) {
    p.rect = {p.rect.min_x - W / 2, p.rect.min_z - D / 2, p.rect.max_x - W / 2, p.rect.max_z - D / 2};
  }
  *size_x = W;
  *size_z = D;
  return true;
}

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
    mb_.Quad({R.min_x, 0, R.min_z}, {R.max_x, 0, R.min_z}, {R.max_x, 0, R.max_z}, {R.min_x, 0, R.max_z}, {0, 1, 0}, floor);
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
      if (IsExterior(room.rect, s) && g.hi - g.lo >= door->width_m.hi + 2 * (kCornerMargin + kZoneSide)) sides.push_back(s);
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
    struct Candidate { double p; int room; const ObjectRule* rule; };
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
      const bool required = rule.probability >= 1.0 && (rule.place == PlaceMode::kWall ||
                                                         rule.place == PlaceMode::kCorner || rule.place == PlaceMode::kCenter);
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
    if (d.wall_along_x) z = {d.start - kZoneSide, d.wall_coord - across, d.end + kZoneSide, d.wall_coord + across};
    else z = {d.wall_coord - across, d.start - kZoneSide, d.wall_coord + across, d.end + kZoneSide};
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
    if (!Layout(rng, rooms, attempt, &size_x, &size_z)) continue;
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

}  // namespace

std::string HouseSceneId(uint64_t seed, int house_index) {
  const std::string key = std::string(kHouseGeneratorVersion) + "/" + std::to_string(seed) + "/" + std::to_string(house_index);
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
  HouseBuilder builder(config, seed, house_index);
  return builder.Build();
}

HouseConfig WithFixedFootprint(const HouseConfig& config, float size_x_m, float size_z_m) {
  HouseConfig c = config;
  c.fixed_footprint_x_m = size_x_m;
  c.fixed_footprint_z_m = size_z_m;
  return c;
}

}  // namespace bn
