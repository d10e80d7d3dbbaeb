#pragma once
// A loaded scene as one flat triangle soup in Habitat's world frame (metres, y up, agent forward -z).
// Immutable after load; shared read-only by the renderer, the navmesh builder and every episode.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/vec.h"

namespace bn {

// The largest instance id a scene may use. Per-episode tables are indexed by id (dense), so an id is a memory
// cost: HM3D and MP3D scenes use a few thousand at most; a file claiming 2147483647 is refused at load.
constexpr int32_t kMaxObjectId = 65535;

// One object instance with ground-truth semantics.
struct SceneObject {
  int32_t id = -1;         // instance id: HM3D semantic.txt id, MP3D .house object index, or generated
  std::string category;    // category name as the source spells it (raw HM3D name, mpcat40 name, YAML category)
  int32_t region_id = -1;  // room/region index, -1 when unknown
  Aabb bounds;             // world-frame bounding box of the object's triangles (metres)
  Vec3f centroid;          // area-weighted centroid of the object's triangles (metres)
};

// An RGB8 image used as a base-colour texture.
struct Texture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height][width][3], row 0 is the top of the image (v = 0)
};

struct SceneMesh {
  std::string source_path;                             // the file it was loaded from
  std::vector<Vec3f> vertices;                         // [V] world-frame positions, metres
  std::vector<uint32_t> indices;                       // [3T] vertex indices, counter-clockwise front faces
  std::vector<int32_t> triangle_object;                // [T] object id of each triangle, -1 = unlabeled
  std::vector<std::array<uint8_t, 3>> triangle_color;  // [T] material base colour (sRGB)
  std::vector<std::array<float, 2>> uvs;               // [V] texture coordinates, empty when none
  std::vector<int32_t> triangle_texture;               // [T] index into textures, -1 = none; empty when no textures
  std::vector<Texture> textures;
  std::vector<SceneObject> objects;  // sorted by id; ids are unique
  Aabb bounds;                       // of all vertices
  // [T] 1 = rendered and collided with but never walkable (navmesh.non_walkable: terrain, roofs, furniture
  // tops); empty when no triangle is marked.
  std::vector<uint8_t> triangle_non_walkable;
  // Empty when the geometry is the file's as Habitat loads it; otherwise what changed it (an up axis or scale
  // override, removed nodes, non-walkable marks). A dataset's own .navmesh was built without these edits.
  std::string geometry_edits;

  size_t NumTriangles() const { return indices.size() / 3; }
  // The object with this id, or nullptr (binary search; objects are sorted by id).
  const SceneObject* FindObject(int32_t id) const;
};

}  // namespace bn
