#pragma once
// Which navmesh a scene gets: a dataset's own `<scene>.navmesh` (read only), a cached build, or a fresh build
// stored in the cache folder. Nothing is ever written beside a scene, and no file batchnav did not write is
// ever replaced.
#include <memory>
#include <string>

#include "src/core/status.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_settings.h"

namespace bn {

struct SceneMesh;

// "dir/apt_0.glb" -> "dir/apt_0.navmesh" (only the last extension is replaced, as habitat does).
std::string NavMeshPathFor(const std::string& scene_path);

// $XDG_CACHE_HOME/batchnav (or ~/.cache/batchnav when XDG_CACHE_HOME is unset or relative; a folder under
// the system temp folder when there is no home either): the default of dataset.cache_dir.
std::string DefaultCacheDir();

// The cache key of a build: a content hash of exactly what the builder reads (world-frame vertices, triangles,
// non-walkable marks, so the scene file's bytes after its up axis, scale and edits) plus the settings and the
// build recipe's version. 32 hex digits.
std::string NavMeshCacheKey(const SceneMesh& scene, const NavMeshSettings& settings);

struct NavMeshCacheOptions {
  std::string cache_dir;  // builds are kept in <cache_dir>/navmesh/; "" = DefaultCacheDir()
  // A dataset's own navmesh, used read-only when its settings fit and the scene is not edited
  // (scene.geometry_edits empty). "auto" = NavMeshPathFor(scene.source_path); "" = none.
  std::string dataset_navmesh = "auto";
  bool write_cache = true;  // store fresh builds (false: build only)
};

struct NavMeshCacheInfo {
  enum class Source { kDataset, kCache, kBuilt };
  Source source = Source::kBuilt;
  std::string path;    // the file loaded (kDataset, kCache) or the cache file written (kBuilt; "" if not saved)
  bool saved = false;  // a fresh build was written to the cache
  std::string reason;  // kBuilt: why nothing was reused, and why it was not saved if so
  double seconds = 0;  // wall time of the load or the build
};

// Order: the dataset's own navmesh when it loads, its settings match (habitat's 1e-5 tolerance; a version-1
// file counts as habitat's default settings) and the geometry is not edited; else the cache entry for
// NavMeshCacheKey; else a build, written to the cache atomically (temporary file + rename). A cache that cannot
// be written is not an error: the build is returned and `info->reason` says why it was not saved. Each build
// logs one line naming the scene, the time and why it was built.
Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                    const NavMeshCacheOptions& options,
                                                    NavMeshCacheInfo* info = nullptr);

}  // namespace bn
