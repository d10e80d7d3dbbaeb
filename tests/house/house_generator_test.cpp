// Generator properties checked on the output geometry itself (the SceneMesh), not on the generator's own
// bookkeeping: ranges over many seeds, goal categories, no overlaps, door clearances, reachability.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "src/gen/house_config.h"
#include "src/gen/house_generator.h"
#include "tests/house/shipped_config.h"

namespace bn {
namespace {

constexpr float kAgentRadius = 0.18f;
constexpr float kAgentHeight = 0.88f;

const HouseConfig& Config() { return testing::ShippedHouseConfig(); }

// 48 houses from 4 seeds, generated once for the whole suite.
struct Sample {
  std::vector<GeneratedHouse> houses;
  double total_ms = 0;
};

const Sample& Houses() {
  static const Sample* sample = [] {
    auto* s = new Sample();
    for (uint64_t seed : {1ull, 7ull, 2024ull, 987654321ull}) {
      for (int i = 0; i < 12; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        Result<GeneratedHouse> h = GenerateHouse(Config(), seed, i);
        s->total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (!h.ok()) {
          ADD_FAILURE() << h.status().ToString();
          continue;
        }
        s->houses.push_back(std::move(h).value());
      }
    }
    return s;
  }();
  return *sample;
}

bool IsStructure(const std::string& category) {
  return category == "wall" || category == "floor" || category == "ceiling";
}

bool BoxesOverlap(const Aabb& a, const Aabb& b, float eps) {
  return a.min.x < b.max.x - eps && b.min.x < a.max.x - eps && a.min.y < b.max.y - eps && b.min.y < a.max.y - eps &&
         a.min.z < b.max.z - eps && b.min.z < a.max.z - eps;
}

// Objects standing on the floor (their lowest point is at floor level).
bool OnFloor(const SceneObject& o) { return !IsStructure(o.category) && o.bounds.min.y < 0.05f; }

std::string Describe(const GeneratedHouse& h, const SceneObject& o) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s object %d (%s, room %d %s) [%.3f %.3f %.3f]-[%.3f %.3f %.3f]", h.id.c_str(), o.id,
                o.category.c_str(), o.region_id, o.region_id >= 0 ? h.rooms[o.region_id].type.c_str() : "-",
                o.bounds.min.x, o.bounds.min.y, o.bounds.min.z, o.bounds.max.x, o.bounds.max.y, o.bounds.max.z);
  return buf;
}

TEST(HouseGenerator, SameSeedGivesIdenticalMesh) {
  Result<GeneratedHouse> a = GenerateHouse(Config(), 42, 3);
  Result<GeneratedHouse> b = GenerateHouse(Config(), 42, 3);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->id, b->id);
  ASSERT_EQ(a->mesh.vertices.size(), b->mesh.vertices.size());
  EXPECT_TRUE(a->mesh.vertices == b->mesh.vertices);
  EXPECT_EQ(a->mesh.indices, b->mesh.indices);
  EXPECT_EQ(a->mesh.triangle_object, b->mesh.triangle_object);
  EXPECT_EQ(a->mesh.triangle_color, b->mesh.triangle_color);
  ASSERT_EQ(a->mesh.objects.size(), b->mesh.objects.size());
  for (size_t i = 0; i < a->mesh.objects.size(); ++i) {
    EXPECT_EQ(a->mesh.objects[i].id, b->mesh.objects[i].id);
    EXPECT_EQ(a->mesh.objects[i].category, b->mesh.objects[i].category);
    EXPECT_EQ(a->mesh.objects[i].region_id, b->mesh.objects[i].region_id);
  }
}

TEST(HouseGenerator, OtherSeedOrIndexGivesOtherHouse) {
  Result<GeneratedHouse> a = GenerateHouse(Config(), 42, 3);
  Result<GeneratedHouse> b = GenerateHouse(Config(), 43, 3);
  Result<GeneratedHouse> c = GenerateHouse(Config(), 42, 4);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_NE(a->id, b->id);
  EXPECT_NE(a->id, c->id);
  EXPECT_FALSE(a->mesh.vertices == b->mesh.vertices);
  EXPECT_FALSE(a->mesh.vertices == c->mesh.vertices);
}

TEST(HouseGenerator, SceneIdFormat) {
  const std::string id = HouseSceneId(5, 17);
  ASSERT_EQ(id.size(), std::string("proc-00017-0123abcd").size());
  EXPECT_EQ(id.substr(0, 11), "proc-00017-");
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef", 11), std::string::npos);
  EXPECT_EQ(HouseSceneId(5, 17), id);
  EXPECT_NE(HouseSceneId(6, 17), id);
}

TEST(HouseGenerator, NegativeIndexIsRejected) {
  Result<GeneratedHouse> h = GenerateHouse(Config(), 1, -1);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kInvalidArgument);
}

TEST(HouseGenerator, RangesHoldOverManySeeds) {
  const HouseConfig& c = Config();
  std::set<size_t> room_counts;
  std::set<std::string> types;
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    EXPECT_GE(h.rooms.size(), 4u);
    EXPECT_LE(h.rooms.size(), 10u);
    room_counts.insert(h.rooms.size());
    EXPECT_GE(h.size_x_m, 6.0f - 1e-3f);
    EXPECT_LE(h.size_x_m, 20.0f + 1e-3f);
    EXPECT_GE(h.size_z_m, 6.0f - 1e-3f);
    EXPECT_LE(h.size_z_m, 15.0f + 1e-3f);
    EXPECT_GE(h.wall_thickness_m, 0.10f);
    EXPECT_LE(h.wall_thickness_m, 0.15f);
    EXPECT_GE(h.wall_height_m, 2.5f);
    EXPECT_LE(h.wall_height_m, 2.8f);
    // Mesh extent: footprint plus half a wall on each side, floor to ceiling.
    EXPECT_NEAR(h.mesh.bounds.max.x - h.mesh.bounds.min.x, h.size_x_m + h.wall_thickness_m, 1e-3f);
    EXPECT_NEAR(h.mesh.bounds.max.z - h.mesh.bounds.min.z, h.size_z_m + h.wall_thickness_m, 1e-3f);
    EXPECT_NEAR(h.mesh.bounds.min.y, 0.0f, 1e-4f);
    EXPECT_NEAR(h.mesh.bounds.max.y, h.wall_height_m, 1e-4f);
    // Rooms tile the footprint.
    float area = 0;
    for (const HouseRoom& r : h.rooms) {
      area += r.rect.Area();
      types.insert(r.type);
      const RoomTypeSpec* spec = c.FindRoomType(r.type);
      ASSERT_NE(spec, nullptr);
      EXPECT_GE(std::min(r.rect.SizeX(), r.rect.SizeZ()), spec->min_side_m * 0.85f - 1e-3f) << r.type;
    }
    EXPECT_NEAR(area, h.size_x_m * h.size_z_m, 1e-2f);
    for (size_t i = 0; i < h.rooms.size(); ++i) {
      for (size_t j = i + 1; j < h.rooms.size(); ++j) EXPECT_FALSE(h.rooms[i].rect.Overlaps(h.rooms[j].rect, 1e-3f));
    }
    // Doors: interior openings 0.8-1.0 m (open passages wider), exactly one front door.
    int front = 0;
    for (const HouseDoor& d : h.doors) {
      if (d.room_b < 0) {
        ++front;
        continue;
      }
      if (d.open_passage) {
        EXPECT_GE(d.Width(), 0.8f - 1e-4f);
        EXPECT_LE(d.Width(), 2.4f + 1e-4f);
      } else {
        EXPECT_GE(d.Width(), 0.8f - 1e-4f);
        EXPECT_LE(d.Width(), 1.0f + 1e-4f);
        EXPECT_NEAR(d.height_m, 2.05f, 1e-5f);
      }
    }
    EXPECT_EQ(front, 1);
    // Door graph: connected, leaf rooms (bathrooms) have exactly one opening.
    std::vector<int> comp(h.rooms.size());
    for (size_t i = 0; i < comp.size(); ++i) comp[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) { return comp[x] == x ? x : comp[x] = find(comp[x]); };
    for (const HouseDoor& d : h.doors) {
      if (d.room_b >= 0) comp[find(d.room_a)] = find(d.room_b);
    }
    for (size_t i = 0; i < h.rooms.size(); ++i) {
      EXPECT_EQ(find(static_cast<int>(i)), find(0)) << "room " << i << " not connected";
      if (c.FindRoomType(h.rooms[i].type)->leaf) {
        int interior = 0;
        for (int di : h.rooms[i].doors) interior += h.doors[di].room_b >= 0;
        EXPECT_EQ(interior, 1) << h.rooms[i].type << " " << i;
      }
    }
  }
  EXPECT_GE(room_counts.size(), 4u) << "room counts do not vary";
  for (const char* t : {"living_room", "kitchen", "bedroom", "bathroom", "hallway", "dining_room", "office"}) {
    EXPECT_TRUE(types.count(t)) << t << " never generated";
  }
}

TEST(HouseGenerator, ObjectTableMatchesTriangles) {
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    const SceneMesh& m = h.mesh;
    ASSERT_EQ(m.triangle_object.size(), m.NumTriangles());
    ASSERT_EQ(m.triangle_color.size(), m.NumTriangles());
    // Ids are 1..N in order (semantic image id == object index + 1).
    for (size_t i = 0; i < m.objects.size(); ++i) EXPECT_EQ(m.objects[i].id, static_cast<int32_t>(i) + 1);
    std::vector<int> tris(m.objects.size() + 1, 0);
    for (int32_t id : m.triangle_object) {
      ASSERT_GE(id, 1);
      ASSERT_LE(id, static_cast<int32_t>(m.objects.size()));
      ++tris[id];
    }
    for (const SceneObject& o : m.objects) {
      EXPECT_GT(tris[o.id], 0) << "object without triangles: " << Describe(h, o);
      EXPECT_GE(o.region_id, 0);
      EXPECT_LT(o.region_id, static_cast<int>(h.rooms.size()));
      EXPECT_FALSE(o.bounds.Empty());
      EXPECT_GE(o.centroid.x, o.bounds.min.x - 1e-4f);
      EXPECT_LE(o.centroid.x, o.bounds.max.x + 1e-4f);
      EXPECT_GE(o.centroid.z, o.bounds.min.z - 1e-4f);
      EXPECT_LE(o.centroid.z, o.bounds.max.z + 1e-4f);
      // Every object stays inside its room's rectangle (walls included).
      const HouseRect& r = h.rooms[o.region_id].rect;
      const float slack = IsStructure(o.category) ? h.wall_thickness_m : 1e-3f;
      EXPECT_TRUE(r.Expanded(slack).Contains({o.bounds.min.x, o.bounds.min.z, o.bounds.max.x, o.bounds.max.z}))
          << Describe(h, o);
    }
    for (const HouseRoom& r : h.rooms) {
      EXPECT_EQ(m.FindObject(r.wall_object_id)->category, "wall");
      EXPECT_EQ(m.FindObject(r.floor_object_id)->category, "floor");
      EXPECT_EQ(m.FindObject(r.ceiling_object_id)->category, "ceiling");
    }
  }
}

TEST(HouseGenerator, EveryGoalCategoryPresent) {
  std::map<std::string, int> totals;
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    EXPECT_TRUE(h.missing_goal_categories.empty());
    std::map<std::string, int> count;
    for (const SceneObject& o : h.mesh.objects) ++count[o.category];
    for (const std::string& g : GoalCategories()) {
      EXPECT_GE(count[g], 1) << g;
      totals[g] += count[g];
    }
    // One bed per bedroom, one toilet per bathroom.
    int bedrooms = 0, bathrooms = 0;
    for (const HouseRoom& r : h.rooms) {
      bedrooms += r.type == "bedroom";
      bathrooms += r.type == "bathroom";
    }
    EXPECT_EQ(count["bed"], bedrooms);
    EXPECT_EQ(count["toilet"], bathrooms);
    int distractor_categories = 0;
    for (const auto& [cat, n] : count) {
      if (!IsStructure(cat) &&
          std::find(GoalCategories().begin(), GoalCategories().end(), cat) == GoalCategories().end()) {
        ++distractor_categories;
      }
    }
    EXPECT_GE(distractor_categories, 8);
  }
  // Chairs are the most numerous goal, as in real homes.
  for (const std::string& g : GoalCategories()) EXPECT_GE(totals["chair"], totals[g]) << g;
}

TEST(HouseGenerator, FurnitureDoesNotOverlapFurnitureOrWalls) {
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    const SceneMesh& m = h.mesh;
    std::vector<const SceneObject*> items;
    for (const SceneObject& o : m.objects) {
      if (!IsStructure(o.category)) items.push_back(&o);
    }
    for (size_t i = 0; i < items.size(); ++i) {
      for (size_t j = i + 1; j < items.size(); ++j) {
        EXPECT_FALSE(BoxesOverlap(items[i]->bounds, items[j]->bounds, 1e-3f))
            << Describe(h, *items[i]) << " overlaps " << Describe(h, *items[j]);
      }
    }
    // Wall triangles are axis-aligned faces, so their boxes are exact.
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
      const SceneObject* wall = m.FindObject(m.triangle_object[t]);
      if (wall->category != "wall") continue;
      Aabb tri;
      for (int k = 0; k < 3; ++k) tri.Extend(m.vertices[m.indices[3 * t + k]]);
      for (const SceneObject* o : items) {
        Aabb b = o->bounds;
        b.min = b.min + Vec3f{1e-3f, 1e-3f, 1e-3f};
        b.max = b.max - Vec3f{1e-3f, 1e-3f, 1e-3f};
        const bool overlap = tri.min.x <= b.max.x && b.min.x <= tri.max.x && tri.min.y <= b.max.y &&
                             b.min.y <= tri.max.y && tri.min.z <= b.max.z && b.min.z <= tri.max.z;
        EXPECT_FALSE(overlap) << Describe(h, *o) << " intersects a wall triangle of room " << wall->region_id;
      }
    }
  }
}

TEST(HouseGenerator, NoFurnitureInDoorClearance) {
  // Zones rebuilt from the doors with the minimum the spec asks for: agent diameter + 0.1 m beyond the
  // wall face on each side, the opening +-0.05 m along the wall.
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    const float depth = h.wall_thickness_m / 2 + 2 * kAgentRadius + 0.1f;
    for (const HouseDoor& d : h.doors) {
      HouseRect z = d.wall_along_x
                        ? HouseRect{d.start - 0.05f, d.wall_coord - depth, d.end + 0.05f, d.wall_coord + depth}
                        : HouseRect{d.wall_coord - depth, d.start - 0.05f, d.wall_coord + depth, d.end + 0.05f};
      for (const SceneObject& o : h.mesh.objects) {
        if (!OnFloor(o) || o.category == "door") continue;
        const HouseRect f{o.bounds.min.x, o.bounds.min.z, o.bounds.max.x, o.bounds.max.z};
        EXPECT_FALSE(f.Overlaps(z, 1e-4f))
            << Describe(h, o) << " blocks the door between rooms " << d.room_a << " and " << d.room_b;
      }
    }
  }
}

// Flood fill on a 5 cm grid over the whole house for an agent of radius 0.18 m. Obstacles: the boxes of
// furniture below agent height and of wall triangles below agent height (so door lintels do not count).
struct Reach {
  float x0, z0;
  int nx, nz;
  std::vector<uint8_t> state;  // 0 blocked, 1 free, 2 reached
  int Cell(float x, float z) const {
    const int i = static_cast<int>((x - x0) / 0.05f), k = static_cast<int>((z - z0) / 0.05f);
    return (i < 0 || k < 0 || i >= nx || k >= nz) ? -1 : k * nx + i;
  }
};

Reach FloodFill(const GeneratedHouse& h) {
  const SceneMesh& m = h.mesh;
  Reach g;
  g.x0 = -h.size_x_m / 2;
  g.z0 = -h.size_z_m / 2;
  g.nx = static_cast<int>(std::ceil(h.size_x_m / 0.05f));
  g.nz = static_cast<int>(std::ceil(h.size_z_m / 0.05f));
  g.state.assign(static_cast<size_t>(g.nx) * g.nz, 1);
  auto block = [&](float min_x, float min_z, float max_x, float max_z) {
    const float r = kAgentRadius;
    for (int k = std::max(0, static_cast<int>((min_z - r - g.z0) / 0.05f) - 1);
         k < std::min(g.nz, static_cast<int>((max_z + r - g.z0) / 0.05f) + 2); ++k) {
      for (int i = std::max(0, static_cast<int>((min_x - r - g.x0) / 0.05f) - 1);
           i < std::min(g.nx, static_cast<int>((max_x + r - g.x0) / 0.05f) + 2); ++i) {
        const float x = g.x0 + (i + 0.5f) * 0.05f, z = g.z0 + (k + 0.5f) * 0.05f;
        // Distance from the cell centre to the box.
        const float dx = std::max({min_x - x, 0.0f, x - max_x}), dz = std::max({min_z - z, 0.0f, z - max_z});
        if (dx * dx + dz * dz < r * r) g.state[static_cast<size_t>(k) * g.nx + i] = 0;
      }
    }
  };
  for (const SceneObject& o : m.objects) {
    if (!IsStructure(o.category) && o.bounds.min.y < kAgentHeight)
      block(o.bounds.min.x, o.bounds.min.z, o.bounds.max.x, o.bounds.max.z);
  }
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    if (m.FindObject(m.triangle_object[t])->category != "wall") continue;
    Aabb b;
    for (int k = 0; k < 3; ++k) b.Extend(m.vertices[m.indices[3 * t + k]]);
    if (b.min.y < kAgentHeight) block(b.min.x, b.min.z, b.max.x, b.max.z);
  }
  // Label the free components; the house's walkable area is the largest one (small pockets behind
  // furniture are islands, as on a navmesh).
  std::vector<int> label(g.state.size(), -1);
  std::vector<int> sizes;
  for (size_t s0 = 0; s0 < g.state.size(); ++s0) {
    if (g.state[s0] != 1 || label[s0] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    int size = 0;
    std::vector<int> stack = {static_cast<int>(s0)};
    label[s0] = id;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      ++size;
      const int i = c % g.nx, k = c / g.nx;
      const int nb[4] = {i > 0 ? c - 1 : -1, i + 1 < g.nx ? c + 1 : -1, k > 0 ? c - g.nx : -1,
                         k + 1 < g.nz ? c + g.nx : -1};
      for (int n : nb) {
        if (n >= 0 && g.state[n] == 1 && label[n] < 0) {
          label[n] = id;
          stack.push_back(n);
        }
      }
    }
    sizes.push_back(size);
  }
  if (sizes.empty()) return g;
  const int biggest = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (size_t c = 0; c < g.state.size(); ++c) {
    if (label[c] == biggest) g.state[c] = 2;
  }
  return g;
}

// Whether a reached cell lies within `dist` of the box (floor plane).
bool ReachedNear(const Reach& g, const Aabb& b, float dist) {
  for (float z = b.min.z - dist; z <= b.max.z + dist; z += 0.05f) {
    for (float x = b.min.x - dist; x <= b.max.x + dist; x += 0.05f) {
      const float dx = std::max({b.min.x - x, 0.0f, x - b.max.x}), dz = std::max({b.min.z - z, 0.0f, z - b.max.z});
      if (dx * dx + dz * dz > dist * dist) continue;
      const int c = g.Cell(x, z);
      if (c >= 0 && g.state[c] == 2) return true;
    }
  }
  return false;
}

TEST(HouseGenerator, EveryRoomAndObjectReachable) {
  for (const GeneratedHouse& h : Houses().houses) {
    SCOPED_TRACE(h.id);
    const Reach g = FloodFill(h);
    for (size_t i = 0; i < h.rooms.size(); ++i) {
      const HouseRect& r = h.rooms[i].interior;
      int reached = 0, cells = 0;
      for (float z = r.min_z + 0.025f; z < r.max_z; z += 0.05f) {
        for (float x = r.min_x + 0.025f; x < r.max_x; x += 0.05f) {
          const int c = g.Cell(x, z);
          if (c < 0) continue;
          ++cells;
          reached += g.state[c] == 2;
        }
      }
      EXPECT_GT(reached, 0) << "room " << i << " (" << h.rooms[i].type << ") unreachable";
      // Rooms keep real navigable space (hallways are narrow by design).
      if (h.rooms[i].type != "hallway") {
        EXPECT_GT(reached, cells / 8) << "room " << i << " (" << h.rooms[i].type << ")";
      }
    }
    // Every goal object can be approached within 1 m (Habitat's view-point radius); every floor object too.
    for (const SceneObject& o : h.mesh.objects) {
      if (IsStructure(o.category) || o.category == "window" || o.category == "door") continue;
      const bool goal =
          std::find(GoalCategories().begin(), GoalCategories().end(), o.category) != GoalCategories().end();
      if (!goal && !OnFloor(o)) continue;
      EXPECT_TRUE(ReachedNear(g, o.bounds, 1.0f)) << Describe(h, o) << " cannot be approached";
    }
  }
}

// Houses 0..count-1 of `seed` on a fixed x_m by z_m footprint: each generates on exactly that footprint and places
// every goal category; `more` checks the rest.
void ForFixedFootprintHouses(float x_m, float z_m, uint64_t seed, int count,
                             const std::function<void(const GeneratedHouse&)>& more) {
  const HouseConfig config = WithFixedFootprint(Config(), x_m, z_m);
  for (int i = 0; i < count; ++i) {
    Result<GeneratedHouse> h = GenerateHouse(config, seed, i);
    ASSERT_TRUE(h.ok()) << h.status().ToString();
    EXPECT_FLOAT_EQ(h->size_x_m, x_m);
    EXPECT_FLOAT_EQ(h->size_z_m, z_m);
    EXPECT_TRUE(h->missing_goal_categories.empty()) << h->id;
    more(*h);
  }
}

TEST(HouseGenerator, LargeFixedFootprint) {
  ForFixedFootprintHouses(20.0f, 15.0f, 11, 4, [](const GeneratedHouse& h) {
    EXPECT_GE(h.rooms.size(), 4u);
    std::printf("[   info   ] large house %s: %zu rooms, %zu objects, %zu triangles\n", h.id.c_str(), h.rooms.size(),
                h.mesh.objects.size(), h.mesh.NumTriangles());
  });
}

TEST(HouseGenerator, SmallFixedFootprintCapsRooms) {
  ForFixedFootprintHouses(8.0f, 6.0f, 3, 6, [](const GeneratedHouse& h) {
    EXPECT_EQ(h.rooms.size(), 4u);  // 48 m^2 / 11 caps the count at the minimum of 4
  });
}

TEST(HouseGenerator, ReportsTiming) {
  const Sample& s = Houses();
  ASSERT_FALSE(s.houses.empty());
  size_t tris = 0, objects = 0, min_t = SIZE_MAX, max_t = 0;
  for (const GeneratedHouse& h : s.houses) {
    tris += h.mesh.NumTriangles();
    objects += h.mesh.objects.size();
    min_t = std::min(min_t, h.mesh.NumTriangles());
    max_t = std::max(max_t, h.mesh.NumTriangles());
  }
  std::printf("[   info   ] %zu houses: %.1f ms per house, %zu triangles (min %zu, max %zu), %zu objects per house\n",
              s.houses.size(), s.total_ms / s.houses.size(), tris / s.houses.size(), min_t, max_t,
              objects / s.houses.size());
  EXPECT_LT(s.total_ms / s.houses.size(), 2000.0);
}

}  // namespace
}  // namespace bn

namespace bn {
namespace {

double ObjectArea(const SceneMesh& m, int32_t id) {
  double area = 0;
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    if (m.triangle_object[t] != id) continue;
    const Vec3f& a = m.vertices[m.indices[3 * t]];
    area += 0.5 * (m.vertices[m.indices[3 * t + 1]] - a).Cross(m.vertices[m.indices[3 * t + 2]] - a).Norm();
  }
  return area;
}

// --detail-edge-m: the same house (layout, objects, ids, colours) with finer triangles of about the same surfaces.
TEST(HouseGenerator, DetailSplitsFacesAndKeepsTheHouse) {
  HouseConfig detailed = Config();
  detailed.detail_edge_m = 0.25f;
  Result<GeneratedHouse> plain = GenerateHouse(Config(), 5, 1);
  Result<GeneratedHouse> fine = GenerateHouse(detailed, 5, 1);
  ASSERT_TRUE(plain.ok() && fine.ok());
  const SceneMesh &a = plain->mesh, &b = fine->mesh;
  EXPECT_EQ(fine->id, plain->id);
  ASSERT_EQ(fine->items.size(), plain->items.size());
  for (size_t i = 0; i < plain->items.size(); ++i) {
    EXPECT_EQ(fine->items[i].category, plain->items[i].category);
    EXPECT_EQ(fine->items[i].footprint.min_x, plain->items[i].footprint.min_x);
    EXPECT_EQ(fine->items[i].footprint.max_z, plain->items[i].footprint.max_z);
  }
  ASSERT_EQ(b.objects.size(), a.objects.size());
  EXPECT_GT(b.NumTriangles(), 4 * a.NumTriangles());
  ASSERT_EQ(b.triangle_object.size(), b.NumTriangles());
  ASSERT_EQ(b.triangle_color.size(), b.NumTriangles());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const SceneObject &oa = a.objects[i], &ob = b.objects[i];
    SCOPED_TRACE(oa.category + " " + std::to_string(oa.id));
    EXPECT_EQ(ob.id, oa.id);
    EXPECT_EQ(ob.category, oa.category);
    EXPECT_EQ(ob.region_id, oa.region_id);
    // Curved parts get more segments on the same circles: bounds and area move by a few per cent at most.
    EXPECT_NEAR(ob.bounds.min.x, oa.bounds.min.x, 0.02f);
    EXPECT_NEAR(ob.bounds.min.y, oa.bounds.min.y, 0.02f);
    EXPECT_NEAR(ob.bounds.min.z, oa.bounds.min.z, 0.02f);
    EXPECT_NEAR(ob.bounds.max.x, oa.bounds.max.x, 0.02f);
    EXPECT_NEAR(ob.bounds.max.y, oa.bounds.max.y, 0.02f);
    EXPECT_NEAR(ob.bounds.max.z, oa.bounds.max.z, 0.02f);
    const double area_a = ObjectArea(a, oa.id);
    EXPECT_NEAR(ObjectArea(b, ob.id), area_a, 0.06 * area_a + 1e-6);
  }
  // Quad cells have sides <= 0.25 m (diagonal <= 0.36 m); only cap fans may be longer.
  size_t long_edges = 0;
  for (size_t t = 0; t < b.NumTriangles(); ++t) {
    const Vec3f& p0 = b.vertices[b.indices[3 * t]];
    const Vec3f& p1 = b.vertices[b.indices[3 * t + 1]];
    const Vec3f& p2 = b.vertices[b.indices[3 * t + 2]];
    const float longest = std::max({(p1 - p0).Norm(), (p2 - p1).Norm(), (p0 - p2).Norm()});
    long_edges += longest > 0.25f * std::sqrt(2.f) + 1e-4f;
  }
  EXPECT_LT(long_edges, b.NumTriangles() / 100);
  Result<GeneratedHouse> again = GenerateHouse(detailed, 5, 1);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->mesh.indices, b.indices);
  for (float bad : {0.001f, -0.1f, 20.f}) {
    detailed.detail_edge_m = bad;
    Result<GeneratedHouse> h = GenerateHouse(detailed, 5, 1);
    ASSERT_FALSE(h.ok());
    EXPECT_NE(h.status().message().find("--detail-edge-m"), std::string::npos) << h.status().message();
  }
  ASSERT_EQ(again->mesh.vertices.size(), b.vertices.size());
  for (size_t v = 0; v < b.vertices.size(); ++v) {
    ASSERT_TRUE(again->mesh.vertices[v].x == b.vertices[v].x && again->mesh.vertices[v].y == b.vertices[v].y &&
                again->mesh.vertices[v].z == b.vertices[v].z);
  }
}

}  // namespace
}  // namespace bn
