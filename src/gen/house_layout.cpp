#include "src/gen/house_layout.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bn::house {

namespace {

constexpr float kMaxAspect = 2.8f;  // longest / shortest side of a room (hallways exempt)

template <class T>
void Shuffle(std::vector<T>& v, CounterRng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.UniformInt(static_cast<uint32_t>(i))]);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Composition and layout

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
  const bool with_hall =
      hall >= 0 && c.room_types[hall].count.hi >= 1 && (c.room_types[hall].count.lo >= 1 || (n >= 6 && draw_hall));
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

namespace {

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
    if (along_x)
      a.max_x = b.min_x = r.min_x + r.SizeX() * prefix[k] / total;
    else
      a.max_z = b.min_z = r.min_z + r.SizeZ() * prefix[k] / total;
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
  float hw = 1.1f;                // hallway width
  float depth[2] = {3.5f, 3.5f};  // private row depths (kCorridor uses depth[0])
  int living = -1;                // kCorridor: public room spanning the full depth, or -1
  float living_w = 0;
  float block_w = 0;  // kDouble: width of the public block
  std::vector<int> pub, priv, row[2];
  float W = 0, D = 0;  // wanted footprint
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
    if (z == RoomZone::kHall)
      p.hall = static_cast<int>(i);
    else
      (z == RoomZone::kPublic ? p.pub : p.priv).push_back(static_cast<int>(i));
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
      p.living =
          *std::max_element(p.pub.begin(), p.pub.end(), [&](int a, int b) { return rooms[a].area < rooms[b].area; });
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

}  // namespace

bool LayoutRooms(const HouseConfig& c, CounterRng& rng, std::vector<PlannedRoom>& rooms, int attempt, float* size_x,
                 float* size_z) {
  // Drop the hallway when the rooms cannot line it (no public or no private room).
  LayoutPlan plan = PlanLayout(c, rooms, rng);
  if (plan.hall >= 0 && plan.variant == Variant::kZones) return false;
  float W = plan.W, D = plan.D;
  // World footprint (X, Z) = (W, D), or (D, W) when transposed; pick the orientation the limits cut least.
  bool transposed = false;
  if (c.fixed_footprint_x_m > 0) {
    const float fx = c.fixed_footprint_x_m, fz = c.fixed_footprint_z_m;
    // Corridors run along the long side.
    transposed = plan.variant == Variant::kZones ? rng.Uniform() < 0.5 : fz > fx;
    W = transposed ? fz : fx;
    D = transposed ? fx : fz;
  } else {
    auto fit = [&](float x, float z, float* cx, float* cz) {
      *cx = std::clamp(x, c.footprint_min_m.lo, c.footprint_max_m.lo);
      *cz = std::clamp(z, c.footprint_min_m.hi, c.footprint_max_m.hi);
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
    RealizeLayout(c, plan, rooms, W, D);
    bool grown = false;
    for (PlannedRoom& p : rooms) {
      const RoomTypeSpec& spec = c.room_types[p.type];
      const float lo = std::min(p.rect.SizeX(), p.rect.SizeZ());
      if (spec.zone != RoomZone::kHall && lo < spec.min_side_m * relax) {
        p.area *= spec.min_side_m * 1.08f / std::max(lo, 0.1f);
        grown = true;
      }
    }
    if (!grown) break;
  }
  if (!ShapesOk(c, rooms, relax)) return false;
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

// ------------------------------------------------------------------------------------------------
// Doors

namespace {

struct Adjacency {
  int a = -1, b = -1;
  bool along_x = true;   // shared wall runs along x
  float coord = 0;       // the wall line
  float lo = 0, hi = 0;  // usable interval for an opening (corner margins removed)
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

HouseDoor MakeOpening(const HouseConfig& c, const Adjacency& adj, bool open, bool leaf, float wall_h, CounterRng& rng) {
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

}  // namespace

// Spanning tree over the non-leaf rooms (randomised maximum-weight), each leaf room hung on its best
// non-leaf neighbour, then a few loops between public rooms and the hallway.
bool ConnectRooms(const HouseConfig& c, const std::vector<PlannedRoom>& rooms, float t, float wall_h, CounterRng& rng,
                  std::vector<HouseDoor>* doors) {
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

}  // namespace bn::house
