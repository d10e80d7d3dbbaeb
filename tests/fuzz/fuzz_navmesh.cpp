// habitat-sim .navmesh files: load (every Detour tile checked), then the queries an episode makes.
#include <cstdint>
#include <vector>

#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto nav = bn::NavMesh::Deserialize(std::vector<uint8_t>(data, data + size), "fuzz.navmesh");
  if (!nav.ok()) return 0;
  const bn::NavMesh& m = **nav;
  m.Stats();
  m.Triangles();
  const bn::Aabb box = m.bounds();
  const bn::Vec3f a = box.min, b = box.max, c = (box.min + box.max) * 0.5f;
  m.Snap(c);
  m.IslandId(c);
  m.GeodesicDistance(a, b);
  m.StraightPath(a, c);
  m.TryStep(c, c + bn::Vec3f{0.25f, 0, 0});
  m.DistanceToObstacle(c);
  m.IsNavigable(c);
  for (int island = -1; island < std::min(m.NumIslands(), 4); ++island) {
    m.NavigableArea(island);
    m.IslandRadius(island);
    bn::CounterRng rng(1, 2, static_cast<uint64_t>(island + 1));
    if (auto p = m.RandomNavigablePoint(rng, island)) m.GeodesicDistance(*p, c);
  }
  const std::vector<bn::Vec3f> goals = {a, b, c};
  const bn::NavGoals prepared = m.PrepareGoals(goals.data(), goals.size());
  m.GeodesicDistance(c, prepared);
  return 0;
}
