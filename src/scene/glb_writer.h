#pragma once
// A minimal glTF 2.0 binary (.glb) writer for SceneMesh: one node, one mesh, one triangle primitive (or one
// named node per object, GlbWriteOptions::object_node_names) with
// POSITION, NORMAL (optional), COLOR_0 (RGBA vertex colours) and 32-bit indices, and one
// white material so the vertex colours are the base colour. The output bytes are a deterministic
// function of the input (no timestamps, fixed JSON key order), so generated datasets are reproducible.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/scene/scene_mesh.h"

namespace bn {

struct GlbWriteOptions {
  // Write in the z-up file frame Habitat assumes for a .glb without a stage config:
  // file (x, y, z) = (x_w, -z_w, y_w); Habitat's load rotation world = (x_f, z_f, -y_f) undoes it.
  bool z_up_file_frame = true;
  bool write_normals = true;
  std::string generator = "batchnav";  // asset.generator
  std::string node_name = "scene";
  // When set: one node (and mesh) per object id, in the order of their first triangle, named by this map
  // ("object_<id>" for ids it lacks, "unlabeled" for -1), the way modelling tools export named parts; the
  // triangles are grouped by object. Empty: the single node `node_name`.
  std::map<int32_t, std::string> object_node_names;
  // How COLOR_0 carries the per-triangle colours:
  //   kLinearFloat  sRGB bytes converted to linear floats (glTF's meaning of COLOR_0), for render meshes;
  //                 a spec-following reader converts back to the same bytes
  //   kRawBytes     the bytes as they are, normalised UNSIGNED_BYTE, for semantic meshes whose colours
  //                 are ids looked up in a table (HM3D's vertex-colour semantic path reads them raw)
  enum class ColorEncoding { kLinearFloat, kRawBytes };
  ColorEncoding color_encoding = ColorEncoding::kLinearFloat;
};

// Encodes `mesh` with per-triangle colours `triangle_colors` ([T] sRGB bytes, encoded as options say).
// Triangles keep their order and their index order; a vertex used by triangles of different colours is
// duplicated (after all original vertices), so each triangle's three vertices carry its colour.
// Fails on an empty mesh or when triangle_colors.size() != mesh.NumTriangles().
Result<std::string> EncodeGlb(const SceneMesh& mesh, const std::vector<std::array<uint8_t, 3>>& triangle_colors,
                              const GlbWriteOptions& options = {});

// EncodeGlb and write the bytes to `path` (the error names the file).
Status WriteGlbFile(const std::string& path, const SceneMesh& mesh,
                    const std::vector<std::array<uint8_t, 3>>& triangle_colors, const GlbWriteOptions& options = {});

// Writes `bytes` to `path` in binary mode; IoError naming the file on failure.
Status WriteBytesFile(const std::string& path, const std::string& bytes);

}  // namespace bn
