#pragma once
// A scene's navigation mesh: habitat-sim's PathFinder semantics on Debian's Recast/Detour 1.5.1.
// Immutable after Build/Load and shared read-only by every episode of the scene. Queries are
// thread-safe: each worker thread (bn::ThreadIndex()) gets its own Detour query object.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/core/rng.h"
#include "src/core/status.h"
#include "src/core/vec.h"
#include "src/nav/navmesh_settings.h"

namespace bn {

struct SceneMesh;

// Result of one filtered move (habitat's try_step_no_sliding plus its collision rule).
struct StepResult {
  Vec3f position;         // where the agent ends up, on the navmesh surface
  bool collided = false;  // |moved|^2 + 1e-5 < |requested move|^2
};

// Goal points projected onto the navmesh once (habitat's MultiGoalShortestPath end cache). Plain data:
// build it with NavMesh::PrepareGoals once per episode and reuse it for every distance query.
struct NavGoals {
  std::vector<Vec3f> requested;  // [n] the points as given
  std::vector<uint32_t> poly;    // [n] nearest navmesh polygon, 0 = the point does not project
  std::vector<Vec3f> projected;  // [n] nearest navmesh point (undefined where poly == 0)
  std::vector<Vec3f> clamped;    // [n] requested point clamped onto its polygon (straight-path end point)
  std::vector<int32_t> island;   // [n] island of poly, -1 where poly == 0
  size_t size() const { return requested.size(); }
};

// The navmesh surface as triangles (the detail mesh of every walkable polygon), e.g. for top-down maps.
struct NavMeshTriangles {
  std::vector<Vec3f> vertices;           // [3T] three corners per triangle, metres
  std::vector<int32_t> triangle_island;  // [T]
};

struct NavMeshStats {
  int num_tiles = 0;
  int num_polys = 0;     // all polygons, including disabled zero-area ones
  int num_vertices = 0;  // polygon vertices
  int num_detail_triangles = 0;
  int num_islands = 0;
  float navigable_area_m2 = 0;
};

class NavMesh {
 public:
  // habitat-sim's limits: path search over at most 256 polygons with a 2048-node pool, and a
  // {2, 4, 2} m half-extent box for projecting points onto the mesh.
  static constexpr int kMaxPathPolys = 256;
  static constexpr int kMaxQueryNodes = 2048;

  // Recast solo-mesh build of habitat-sim (PathFinder.cpp), from the whole scene mesh in world frame.
  // Errors: an empty mesh, invalid settings, verts_per_poly > 6, or no navigable area.
  static Result<std::shared_ptr<NavMesh>> Build(const SceneMesh& mesh, const NavMeshSettings& settings);
  // habitat-sim `.navmesh` (magic 'MSET', version 1 or 2). Errors name the file.
  static Result<std::shared_ptr<NavMesh>> Load(const std::string& path);
  // The same from a file's bytes; `path` names it in messages and is the source().
  static Result<std::shared_ptr<NavMesh>> Deserialize(const std::vector<uint8_t>& bytes, const std::string& path);
  // Writes version 2 (with the settings block), as current habitat-sim does.
  Status Save(const std::string& path) const;
  // The same bytes Save writes.
  std::vector<uint8_t> Serialize() const;

  ~NavMesh();
  NavMesh(const NavMesh&) = delete;
  NavMesh& operator=(const NavMesh&) = delete;

  // The settings it was built with. A version-1 file carries none: then these are
  // HabitatDefaultNavMeshSettings() (habitat's guess) and settings_known() is false.
  const NavMeshSettings& settings() const;
  bool settings_known() const;
  const std::string& source() const;  // "built" or the file it was loaded from
  Aabb bounds() const;
  NavMeshStats Stats() const;

  // Nearest navmesh point within the {2, 4, 2} m box, or nullopt.
  std::optional<Vec3f> Snap(const Vec3f& p) const;
  // Connected component of the polygon p projects to, or -1.
  int IslandId(const Vec3f& p) const;
  int NumIslands() const;
  // Largest distance of an island vertex from the island's vertex centroid (0 for a bad id).
  float IslandRadius(int island) const;
  // Walkable area of one island, or of the whole navmesh for island = -1. [m^2]
  float NavigableArea(int island = -1) const;
  // habitat's is_navigable: p projects within 1 cm in xz and max_y_delta_m in y.
  bool IsNavigable(const Vec3f& p, float max_y_delta_m = 0.5f) const;

  // Geodesic (navmesh path) length from a to b, +inf when either point does not project or no path
  // exists. habitat semantics: 0 when both project to the same point; findPath over <= 256 polygons
  // and any result but plain success is "no path"; length = straight path between the requested points.
  float GeodesicDistance(const Vec3f& a, const Vec3f& b) const;
  // Minimum over the goals (+inf when none is reachable). Goals that do not project are skipped.
  float GeodesicDistance(const Vec3f& a, const Vec3f* goals, size_t num_goals, int* closest_goal = nullptr) const;
  NavGoals PrepareGoals(const Vec3f* goals, size_t num_goals) const;
  float GeodesicDistance(const Vec3f& a, const NavGoals& goals, int* closest_goal = nullptr) const;
  // The straight path's corner points from a to b (first = a clamped onto the mesh), empty when unreachable.
  std::vector<Vec3f> StraightPath(const Vec3f& a, const Vec3f& b) const;

  // Moves from `from` towards `to` along the navmesh without sliding: a wall stops the move where the
  // segment meets it (habitat's try_step_no_sliding), then the height is put on the surface.
  StepResult TryStep(const Vec3f& from, const Vec3f& to) const;
  // Distance from p's projection to the nearest navmesh border, at most max_search_radius_m
  // (+inf when p does not project). habitat's distance_to_closest_obstacle.
  float DistanceToObstacle(const Vec3f& p, float max_search_radius_m = 2.0f) const;

  // A uniformly distributed navmesh point (by xz area), on one island or anywhere (island = -1).
  // nullopt when the island has no area.
  std::optional<Vec3f> RandomNavigablePoint(CounterRng& rng, int island = -1) const;

  NavMeshTriangles Triangles() const;

  struct Impl;

 private:
  explicit NavMesh(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace bn
