#pragma once
// Loads any scene file assimp reads into the flat world-frame SceneMesh, with ground-truth semantics
// (HM3D semantic.glb + semantic.txt, MP3D _semantic.ply + .house, or a YAML node-name map).
// Runs once per scene at load time; the result is immutable and shared. Thread-safe (no shared state).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/status.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// Which way is up in the file. kAuto follows Habitat: a `<stem>.stage_config.json` beside the file decides
// ("up"/"front"/"scale"); without one, .glb/.gltf and MP3D `_semantic.ply` files are z-up and every other
// format is taken as stored (y-up). kY / kZ override both the config and the default.
enum class UpAxis { kAuto, kY, kZ };
// "auto", "y", "z" <-> UpAxis; ParseUpAxis fails on anything else.
const char* UpAxisName(UpAxis axis);
Result<UpAxis> ParseUpAxis(const std::string& text);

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
  // Metres per file unit, uniform; overrides a stage config's scale. 0 = the stage config's, else 1.
  float scale = 0;
  // Scene edits, applied identically wherever a scene is loaded. ECMAScript regexes, searched
  // case-insensitively in every node name (a matching node takes its whole subtree) and in every object's
  // semantic category.
  std::vector<std::string> remove;        // scene.remove: gone from rendering, collision and the navmesh
  std::vector<std::string> non_walkable;  // navmesh.non_walkable: rendered and solid, never walkable
};

// How one pattern (a semantic map rule, a scene.remove or navmesh.non_walkable entry) matched.
struct ScenePatternMatch {
  std::string pattern;
  std::string category;  // semantic map rules: the rule's category
  int nodes = 0;         // nodes whose own name matches
  int objects = 0;       // objects it labelled (semantic map) or whose category matches (edits)
  size_t triangles = 0;  // triangles it labelled, removed or marked
};

// What LoadScene did, for scene-info, the generators' messages and the dataset record.
struct SceneLoadReport {
  // Orientation and unit scale in the file's own axes (what a Habitat stage config holds), and their origins:
  // "override (--up / scene.up)", a stage config path, "Habitat's default ...", "as stored ...", "default".
  Vec3f file_up{0, 1, 0}, file_front{0, 0, -1}, file_scale{1, 1, 1};
  std::string up_axis;  // "y", "z", or "up [x, y, z]" for another axis
  std::string up_source, scale_source;
  // Surface that faces up (slope <= 45 degrees, i.e. could be walked) with the chosen axis, and the most any
  // other file axis would give. `better_up` names that axis ("y", "z", "x") when the chosen one leaves almost
  // none (< 25 %) of what it would give; empty otherwise.
  double up_facing_area_m2 = 0;
  double best_other_up_facing_area_m2 = 0;
  std::string best_other_up, better_up;
  std::string up_hint;  // with better_up: what to do ("set --up y (scene.up: y)"), for later errors to repeat
  // Nodes of the file (render mesh; MP3D/HM3D semantic meshes replace it) and a few of their names.
  int nodes = 0;
  std::vector<std::string> node_names;  // up to 12 distinct names of nodes with triangles, in file order
  std::vector<ScenePatternMatch> semantic_rules, remove, non_walkable;
  size_t removed_triangles = 0, non_walkable_triangles = 0;
  std::vector<std::string> warnings;  // each also logged once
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

// The files auto-detection looks for beside `scene_path` for one format (HM3D: table = <id>.semantic.txt,
// mesh = <id>.semantic.glb; MP3D: <id>.house, <id>_semantic.ply; YAML: <stem>.semantics.yaml), whether or not
// they exist: where to put a scene's semantics so that they are found.
SemanticSources DetectedSemanticsNames(const std::string& scene_path, SemanticsFormat format);

// Loads the scene. Errors (missing or corrupt file, bad semantics) name the file and the line or field.
//
// Geometry: every node instance of every mesh appears, with the node's global transform and then the
// up-axis rotation applied (z-up: world (x, y, z) = (x_f, z_f, -y_f)). Only triangles are kept (points and
// lines are dropped). Vertices are not merged, so the vertex count can exceed `assimp info`'s.
// Semantics transfer: when the semantic mesh has the same triangle count as the render mesh, ids transfer
// by triangle index; otherwise the semantic mesh's geometry replaces the render geometry (it then has no
// textures, and its triangles take the semantic mesh's material colour).
//
// Edits: triangles matched by `remove` are dropped (with the vertices only they used, and objects left without
// triangles); triangles matched by `non_walkable` get SceneMesh::triangle_non_walkable. An invalid pattern is
// an error naming it. A pattern that matches nothing, a semantic map that labels nothing and a likely wrong
// up axis or unit are warnings (logged, and in `report`). SceneMesh::geometry_edits says what differs from
// the file as Habitat loads it.
Result<SceneMesh> LoadScene(const std::string& path, const SceneLoadOptions& options = {},
                            SceneLoadReport* report = nullptr);

const char* SemanticsFormatName(SemanticsFormat format);

// `status` with "; the up axis looks wrong: <report.up_hint>" appended when the load flagged the up axis (a
// navmesh that finds no floor, a scene without view points): the error then names the flag, not only a warning.
Status WithUpAxisHint(const Status& status, const SceneLoadReport& report);  // "auto", "none", "hm3d", "mp3d", "yaml"

// What LoadScene checks before handing a glTF file to assimp: `bytes` is a .gltf's whole text (text_gltf) or
// the start of a file of `file_size` bytes (a binary glTF's 20-byte header and its JSON chunk; other formats
// pass). Errors name `path`: a binary glTF that is not version 2, is shorter than its header says, does not
// start with a JSON chunk, or whose JSON nests deeper than kMaxJsonDepth (assimp's parser would overflow).
Status CheckGltfBytes(std::string_view bytes, uint64_t file_size, bool text_gltf, const std::string& path);

}  // namespace bn
