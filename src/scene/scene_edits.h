#pragma once
// Scene edits applied at load (scene.remove, navmesh.non_walkable) and the up-axis plausibility check.
// Used by LoadScene; exposed for tests. Thread-safe (no shared state).
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/scene/scene_loader.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// The node tree behind a mesh's triangles (preorder: a parent comes before its children).
struct SceneNodeTable {
  std::vector<std::string> names;
  std::vector<int32_t> parent;         // -1 for a root
  std::vector<int32_t> triangle_node;  // [T] node of each triangle; empty when unknown (geometry replaced)
};

// Removes the triangles matched by `remove` and marks those matched by `non_walkable` (see SceneLoadOptions)
// in mesh->triangle_non_walkable. Matching: a pattern is searched case-insensitively in a node's name (the node
// and its subtree match) and in the category of each object. Removal drops vertices no kept triangle uses and
// objects that had triangles and have none left (objects declared without triangles stay); object bounds are
// not updated (LoadScene computes them afterwards). `nodes` may be null or have no triangle_node: then only
// categories match. Fills report->remove / non_walkable / *_triangles. An invalid regex is an error naming the
// option and the pattern.
Status ApplySceneEdits(SceneMesh* mesh, const SceneNodeTable* nodes, const std::vector<std::string>& remove,
                       const std::vector<std::string>& non_walkable, SceneLoadReport* report);

// Area of the triangles whose front face points within `max_slope_deg` of `up` (unit vector). [m^2]
double UpFacingArea(const SceneMesh& mesh, const Vec3f& up, float max_slope_deg = 45.f);

}  // namespace bn
