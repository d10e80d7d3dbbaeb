#include "src/nav/navmesh_cache.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <sys/stat.h>
#include <thread>

#include "src/core/log.h"
#include "src/scene/scene_mesh.h"

namespace bn {

std::string NavMeshPathFor(const std::string& scene_path) {
  const size_t slash = scene_path.find_last_of('/');
  const size_t dot = scene_path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  return (has_ext ? scene_path.substr(0, dot) : scene_path) + ".navmesh";
}

Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                   const std::string& navmesh_path, NavMeshCacheInfo* info) {
  NavMeshCacheInfo local;
  NavMeshCacheInfo& out = info ? *info : local;
  out = NavMeshCacheInfo();
  out.path = navmesh_path;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  struct stat st;
  if (!navmesh_path.empty() && ::stat(navmesh_path.c_str(), &st) == 0) {
    auto loaded = NavMesh::Load(navmesh_path);
    if (!loaded.ok()) {
      out.reason = "cached navmesh unreadable (" + loaded.status().message() + ")";
    } else if (!SettingsMatch((*loaded)->settings(), settings)) {
      out.reason = "cached navmesh was built with other settings";
    } else {
      out.loaded = true;
      out.seconds = elapsed();
      return std::move(loaded).value();
    }
  } else {
    out.reason = "no cached navmesh";
  }

  BN_ASSIGN_OR_RETURN(std::shared_ptr<NavMesh> built, NavMesh::Build(scene, settings));
  out.seconds = elapsed();
  if (navmesh_path.empty()) return built;

  // Unique temporary name so concurrent builders of one scene never interleave their bytes.
  const size_t tid = std::hash<std::thread::id>()(std::this_thread::get_id());
  const std::string tmp = navmesh_path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(tid);
  const Status saved = built->Save(tmp);
  if (saved.ok() && std::rename(tmp.c_str(), navmesh_path.c_str()) == 0) {
    out.saved = true;
  } else {
    std::remove(tmp.c_str());
    out.reason += "; not saved: " + (saved.ok() ? std::string("rename failed") : saved.message());
    LogWarning(navmesh_path + ": built navmesh not cached (" + out.reason + ")");
  }
  return built;
}

Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                   NavMeshCacheInfo* info) {
  return LoadOrBuildNavMesh(scene, settings, scene.source_path.empty() ? "" : NavMeshPathFor(scene.source_path), info);
}

}  // namespace bn
