#pragma once
// Reader for MP3D-style semantic PLY meshes (`<id>_semantic.ply`, written by the habitat datatool):
// vertex x, y, z (+ optional red, green, blue), face vertex_indices (+ optional int object_id).
// Our own reader because assimp drops per-face properties. Load-time only; thread-safe.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/core/vec.h"

namespace bn {

struct PlyMesh {
  std::vector<Vec3f> vertices;                        // [V] as stored (file frame)
  std::vector<std::array<uint8_t, 3>> vertex_colors;  // [V], empty when the file has no red/green/blue
  std::vector<uint32_t> indices;                      // [3T]; polygons are fan-triangulated
  std::vector<int32_t> triangle_object;               // [T] face object_id (-1 none), empty when absent
  size_t NumTriangles() const { return indices.size() / 3; }
};

// Formats: binary_little_endian 1.0 and ascii 1.0, any scalar property types, any other elements (skipped).
// Errors name the file and the header line, element or face at fault (truncated data, index out of range).
// Face object ids must lie in [-1, kMaxObjectId].
Result<PlyMesh> ReadPly(const std::string& path);
// The same from the file's bytes; `path` names it in messages.
Result<PlyMesh> ParsePly(const std::string& data, const std::string& path);

}  // namespace bn
