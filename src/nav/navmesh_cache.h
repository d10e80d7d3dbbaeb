#pragma once
// Build-or-load of a scene's navmesh, kept beside the scene as `<scene>.navmesh` (habitat's layout).
#include <memory>
#include <string>

#include "src/core/status.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_settings.h"

namespace bn {

struct SceneMesh;

// "dir/apt_0.glb" -> "dir/apt_0.navmesh" (only the last extension is replaced, as habitat does).
std::string NavMeshPathFor(const std::string& scene_path);

struct NavMeshCacheInfo {
  std::string path;               // the .navmesh file consulted
  bool loaded = false;            // true: reused from `path`; false: built now
  bool saved = false;             // the fresh build was written to `path`
  std::string reason;             // why the file was not reused / not saved (empty when it was)
  double seconds = 0;             // wall time of the load or the build
};

// Reuses `navmesh_path` when it loads and carries settings that match `settings` (SettingsMatch, habitat's
// 1e-5 tolerance; a version-1 file counts as habitat's default settings, as in habitat-sim). Otherwise builds
// from `scene` and writes the file (atomically, via a temporary file and rename). A file that cannot be
// written is not an error: the built navmesh is returned and `info->reason` says why it was not saved.
Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                   const std::string& navmesh_path, NavMeshCacheInfo* info = nullptr);
// Same, with navmesh_path = NavMeshPathFor(scene.source_path).
Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                   NavMeshCacheInfo* info = nullptr);

}  // namespace bn
