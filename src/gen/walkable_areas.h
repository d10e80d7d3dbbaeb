#pragma once
// Where an agent can stand, by island and storey: which walkable areas are floors of a storey (episode starts
// and view points go there) and which are not (site terrain, flat roofs, counter and table tops).
//
// Indoor: a navmesh point is indoor when at least 3 of 5 rays cast upwards from it (straight up and 30 degrees
// off towards +-x and +-z) hit scene geometry within `max_ceiling_m`; the tilted rays bridge narrow gaps in a
// ceiling (a wall opening, the seam between two rooms' ceilings). A scene with no indoor area of at least
// `island_min_area_m2` (an open scene without ceilings) is "unroofed": then every area counts as indoor.
// Levels: an island's indoor walkable area is binned by height (0.1 m); a bin of at least `island_min_area_m2`,
// merged with such bins within `level_merge_m`, is one of its floor levels (stair treads and furniture tops
// are too small). Storeys are the island levels of the whole scene, merged within `level_merge_m`.
// An island is a storey floor when it has a level; a storey floor with at least `island_min_area_m2` of indoor
// area is eligible for starts and view points.
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/core/vec.h"

namespace bn {

class NavMesh;
class RenderScene;

struct WalkableAreaOptions {
  float island_min_area_m2 = 5.0f;  // no Habitat counterpart (Habitat filters by island radius, 1.5 m)
  float max_ceiling_m = 20.0f;
  float level_merge_m = 0.5f;
};

struct WalkableIsland {
  int id = -1;
  double area_m2 = 0;          // all of it
  double indoor_area_m2 = 0;   // under a roof or ceiling
  float min_y = 0, max_y = 0;  // of its surface
  float radius_m = 0;          // NavMesh::IslandRadius (Habitat's island radius)
  std::vector<float> levels;   // floor heights found on it (indoor), ascending
  bool eligible = false;       // storey floor with indoor area >= island_min_area_m2
};

struct Storey {
  float floor_y = 0;         // area-weighted height of its levels
  double area_m2 = 0;        // indoor walkable area of its levels
  std::vector<int> islands;  // islands with a level on this storey
};

struct WalkableAreas {
  bool roofed = false;                  // some indoor area was found (else every area counts as indoor)
  std::vector<WalkableIsland> islands;  // by island id
  std::vector<Storey> storeys;          // ascending floor height
  // connected[i]: storey i and i + 1 share an island (stairs or a ramp join them on the navmesh).
  std::vector<bool> connected;

  // The storey whose floor is nearest below `y` (within level_merge_m above it too), or -1.
  int StoreyOf(float y) const;
  // True when `p` lies within level_merge_m of one of its island's levels.
  bool OnIslandLevel(int island, float y) const;
  std::vector<int> EligibleIslands() const;
  float level_merge_m = 0.5f;
};

// The indoor test above for one point on the navmesh surface.
bool IsIndoor(const RenderScene& render, const Vec3f& p, float max_ceiling_m);

WalkableAreas AnalyzeWalkableAreas(const NavMesh& navmesh, const RenderScene& render,
                                   const WalkableAreaOptions& options = {});

// "2 storeys: y 0.00 (86.1 m2, islands 0), y 3.00 (80.4 m2, islands 0); storeys 0-1 connected" and one line
// per island, for scene-info and gen-episodes.
std::string DescribeStoreys(const WalkableAreas& areas);
std::string DescribeIslands(const WalkableAreas& areas);

}  // namespace bn
