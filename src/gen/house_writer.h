#pragma once
// Writes a generated house in the HM3D layout (ARCHITECTURE section 4):
//   <scene_dir>/<id>.glb            render mesh, vertex colours = material colours
//   <scene_dir>/<id>.semantic.glb   the same triangles in the same order, vertex colours = object colours
//   <scene_dir>/<id>.semantic.txt   "HM3D Semantic Annotations", then <id>,<RRGGBB>,"<category>",<region>
//   <scene_dir>/<id>.rooms.json     room/door metadata (type, rectangles, doors), not an HM3D file
// Both .glb files are z-up (Habitat's default for .glb stages). Bytes are deterministic.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/gen/house_generator.h"

namespace bn {

// The semantic colour of an object id: a bijection on 24 bits, so ids 1..2^24-1 get unique colours and
// none is black (black = unlabeled in HM3D). Returned as {R, G, B}.
std::array<uint8_t, 3> SemanticColor(int32_t object_id);

// The semantic.txt text for a mesh's object table (one line per object, in id order).
std::string SemanticTxt(const SceneMesh& mesh);

// Per-triangle semantic colours (black for triangles whose object id is < 1).
std::vector<std::array<uint8_t, 3>> SemanticTriangleColors(const SceneMesh& mesh);

// Room and door metadata as JSON text.
std::string HouseRoomsJson(const GeneratedHouse& house);

// Writes the four files above; creates scene_dir if needed. Errors name the file.
Status WriteHouseFiles(const GeneratedHouse& house, const std::string& scene_dir, const std::string& id);

struct SyntheticDatasetInfo {
  uint64_t seed = 0;
  std::string config_path;  // the house config used
  std::vector<std::string> scene_ids;
  std::string split = "val";
  int episodes_per_scene = 0;  // 0: not stated
  float detail_edge_m = 0;     // gen-houses --detail-edge-m (0: plain meshes)
};

// Writes <dataset_dir>/README.md stating that the data is synthetic: generator version, seed, config,
// what the houses are and are not.
Status WriteSyntheticDatasetReadme(const std::string& dataset_dir, const SyntheticDatasetInfo& info);

}  // namespace bn
