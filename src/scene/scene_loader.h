#pragma once
// Loads any scene file assimp reads into the flat world-frame SceneMesh, with ground-truth semantics
// (HM3D semantic.glb + semantic.txt, MP3D _semantic.ply + .house, or a YAML node-name map).
// Runs once per scene at load time; the result is immutable and shared. Thread-safe (no shared state).
#include <cstdint>
#include <string>
#include <string_view>

#include "src/core/status.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// Which way is up in the file. kAuto follows Habitat: a `<stem>.stage_config.json` beside the file decides
// ("up"/"front"/"scale"); without one, .glb/.gltf and MP3D `_semantic.ply` files are z-up and every other
// format is taken as stored (y-up). kY / kZ override both the config and the default.
enum class UpAxis { kAuto, kY, kZ };

enum class SemanticsFormat {
  kAuto,  // detect beside the scene file (see ResolveSemantics)
  kNone,  // no semantics: every triangle unlabeled
  kHm3d,  // <id>.semantic.txt + <id>.semantic.glb
  kMp3d,  // <id>_semantic.ply + <id>.house
  kYaml,  // YAML list of {pattern, category} applied to node names
};

struct SceneLoadOptions {
  UpAxis up_axis = UpAxis::kAuto;
  SemanticsFormat semantics = SemanticsFormat::kAuto;
  // An explicit semantics file: a .semantic.txt (HM3D), .house or _semantic.ply (MP3D), or .yaml/.yml (map).
  // Its kind is taken from the name unless `semantics` says otherwise. Empty: auto-detect.
  std::string semantics_path;
  bool load_textures = true;  // decode base-colour textures (embedded or beside the file) for RGB
};

// The semantic files LoadScene would use for a scene.
struct SemanticSources {
  SemanticsFormat format = SemanticsFormat::kNone;
  std::string table_path;  // HM3D .semantic.txt, MP3D .house, or the YAML map
  std::string mesh_path;   // HM3D .semantic.glb or MP3D _semantic.ply; empty for YAML
};

// Auto-detection, in this order, for a scene `<dir>/<id>[.basis].glb` (or any other name `<dir>/<stem>.<ext>`):
//   HM3D  <dir>/<id>.semantic.txt and <dir>/<id>.semantic.glb both exist
//   MP3D  <dir>/<id>_semantic.ply and <dir>/<id>.house both exist
//   YAML  <dir>/<stem>.semantics.yaml (or .yml) exists
//   none  otherwise
// With an explicit options.semantics_path the partner file is derived from it and must exist.
Result<SemanticSources> ResolveSemantics(const std::string& scene_path, const SceneLoadOptions& options);

// Loads the scene. Errors (missing or corrupt file, bad semantics) name the file and the line or field.
//
// Geometry: every node instance of every mesh appears, with the node's global transform and then the
// up-axis rotation applied (z-up: world (x, y, z) = (x_f, z_f, -y_f)). Only triangles are kept (points and
// lines are dropped). Vertices are not merged, so the vertex count can exceed `assimp info`'s.
// Semantics transfer: when the semantic mesh has the same triangle count as the render mesh, ids transfer
// by triangle index; otherwise the semantic mesh's geometry replaces the render geometry (it then has no
// textures, and its triangles take the semantic mesh's material colour).
Result<SceneMesh> LoadScene(const std::string& path, const SceneLoadOptions& options = {});

const char* SemanticsFormatName(SemanticsFormat format);  // "auto", "none", "hm3d", "mp3d", "yaml"

// What LoadScene checks before handing a glTF file to assimp: `bytes` is a .gltf's whole text (text_gltf) or
// the start of a file of `file_size` bytes (a binary glTF's 20-byte header and its JSON chunk; other formats
// pass). Errors name `path`: a binary glTF that is not version 2, is shorter than its header says, does not
// start with a JSON chunk, or whose JSON nests deeper than kMaxJsonDepth (assimp's parser would overflow).
Status CheckGltfBytes(std::string_view bytes, uint64_t file_size, bool text_gltf, const std::string& path);

}  // namespace bn
