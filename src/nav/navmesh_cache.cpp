#include "src/nav/navmesh_cache.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/core/content_hash.h"
#include "src/core/log.h"
#include "src/scene/scene_mesh.h"

namespace bn {

namespace fs = std::filesystem;

namespace {

// Bump when the build recipe (NavMesh::Build) changes its output for the same input: old entries then miss.
constexpr int kBuildRecipeVersion = 1;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  return lines;
}

// "agent_radius_m 0.1 (wanted 0.18), ..." for the fields that differ.
std::string SettingsDifference(const NavMeshSettings& have, const NavMeshSettings& want) {
  const std::vector<std::string> a = Lines(NavMeshSettingsToYaml(have)), b = Lines(NavMeshSettingsToYaml(want));
  std::string out;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i] == b[i]) continue;
    const size_t colon = a[i].find(':');
    out += (out.empty() ? "" : ", ") + a[i].substr(0, colon) + a[i].substr(colon + 1) + " (wanted" +
           b[i].substr(b[i].find(':') + 1) + ")";
  }
  return out.empty() ? "settings differ below the printed precision" : out;
}

bool Exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

// Writes `bytes` to `path` through a unique temporary file and a rename, so concurrent writers of one entry
// never interleave and a reader never sees a partial file.
Status WriteAtomically(const std::string& path, const std::string& bytes) {
  const size_t tid = std::hash<std::thread::id>()(std::this_thread::get_id());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(tid);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.good()) {
      std::remove(tmp.c_str());
      return IoError(tmp + ": cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return IoError(path + ": cannot rename the temporary file into place");
  }
  return Status::Ok();
}

const char* HomeOrEmpty() {
  const char* home = std::getenv("HOME");
  return home && *home == '/' ? home : nullptr;
}

}  // namespace

std::string NavMeshPathFor(const std::string& scene_path) {
  const size_t slash = scene_path.find_last_of('/');
  const size_t dot = scene_path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  return (has_ext ? scene_path.substr(0, dot) : scene_path) + ".navmesh";
}

std::string DefaultCacheDir() {
  // XDG base directories: a relative XDG_CACHE_HOME is invalid and ignored.
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg == '/') return (fs::path(xdg) / "batchnav").string();
  if (const char* home = HomeOrEmpty()) return (fs::path(home) / ".cache" / "batchnav").string();
  std::error_code ec;
  return (fs::temp_directory_path(ec) / ("batchnav-cache-" + std::to_string(::getuid()))).string();
}

std::string NavMeshCacheKey(const SceneMesh& scene, const NavMeshSettings& settings) {
  ContentHash h;
  h.Update("batchnav navmesh");
  h.UpdateValue(kBuildRecipeVersion);
  h.Update(NavMeshSettingsToJson(settings));
  const uint64_t counts[3] = {scene.vertices.size(), scene.indices.size(), scene.triangle_non_walkable.size()};
  h.Update(counts, sizeof(counts));
  h.Update(scene.vertices.data(), scene.vertices.size() * sizeof(Vec3f));
  h.Update(scene.indices.data(), scene.indices.size() * sizeof(uint32_t));
  h.Update(scene.triangle_non_walkable.data(), scene.triangle_non_walkable.size());
  return h.Hex();
}

Result<std::shared_ptr<NavMesh>> LoadOrBuildNavMesh(const SceneMesh& scene, const NavMeshSettings& settings,
                                                    const NavMeshCacheOptions& options, NavMeshCacheInfo* info) {
  NavMeshCacheInfo local;
  NavMeshCacheInfo& out = info ? *info : local;
  out = NavMeshCacheInfo();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const std::string name = scene.source_path.empty() ? std::string("scene mesh") : scene.source_path;
  std::vector<std::string> why;  // why each candidate was not used

  // 1. The dataset's own navmesh, read only.
  const std::string own = options.dataset_navmesh == "auto"
                              ? (scene.source_path.empty() ? "" : NavMeshPathFor(scene.source_path))
                              : options.dataset_navmesh;
  if (!own.empty() && Exists(own)) {
    if (!scene.geometry_edits.empty()) {
      why.push_back(own + " not used: it was built without the scene edits (" + scene.geometry_edits + ")");
    } else {
      auto loaded = NavMesh::Load(own);
      if (!loaded.ok()) {
        why.push_back(own + " is unreadable (" + loaded.status().message() + ")");
      } else if (!SettingsMatch((*loaded)->settings(), settings)) {
        why.push_back(own + " was built with other settings: " + SettingsDifference((*loaded)->settings(), settings));
      } else {
        out.source = NavMeshCacheInfo::Source::kDataset;
        out.path = own;
        out.seconds = elapsed();
        return std::move(loaded).value();
      }
    }
  } else {
    why.push_back("no navmesh beside the scene");
  }

  // 2. The cache.
  const std::string cache_root = options.cache_dir.empty() ? DefaultCacheDir() : options.cache_dir;
  const fs::path dir = fs::path(cache_root) / "navmesh";
  const std::string key = NavMeshCacheKey(scene, settings);
  const std::string entry = (dir / (key + ".navmesh")).string();
  if (Exists(entry)) {
    auto loaded = NavMesh::Load(entry);
    if (loaded.ok() && SettingsMatch((*loaded)->settings(), settings)) {
      out.source = NavMeshCacheInfo::Source::kCache;
      out.path = entry;
      out.seconds = elapsed();
      return std::move(loaded).value();
    }
    why.push_back("the cache entry " + entry + " is unreadable (" +
                  (loaded.ok() ? std::string("other settings") : loaded.status().message()) + ")");
  } else {
    why.push_back("not in the cache");
  }

  // 3. Build, and keep it in the cache.
  BN_ASSIGN_OR_RETURN(std::shared_ptr<NavMesh> built, NavMesh::Build(scene, settings));
  out.source = NavMeshCacheInfo::Source::kBuilt;
  out.seconds = elapsed();
  for (const std::string& w : why) out.reason += (out.reason.empty() ? "" : "; ") + w;
  const std::string because = out.reason;
  std::string saved_to;
  if (options.write_cache) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    Status saved = ec ? IoError(dir.string() + ": cannot create the cache folder: " + ec.message()) : Status::Ok();
    if (saved.ok()) {
      const std::vector<uint8_t> bytes = built->Serialize();
      nlohmann::ordered_json meta;
      meta["scene"] = scene.source_path;
      meta["triangles"] = scene.NumTriangles();
      meta["geometry_edits"] = scene.geometry_edits;
      meta["navmesh_settings"] = nlohmann::json::parse(NavMeshSettingsToJson(settings));
      meta["batchnav_revision"] = GitRevision();
      // The description first, so an entry with a navmesh always has one.
      saved = WriteAtomically((dir / (key + ".json")).string(), meta.dump(2) + "\n");
      if (saved.ok()) saved = WriteAtomically(entry, std::string(bytes.begin(), bytes.end()));
    }
    if (saved.ok()) {
      out.saved = true;
      out.path = entry;
      saved_to = "; cached as " + entry;
    } else {
      out.reason += "; not saved: " + saved.message();
      saved_to = "; not cached: " + saved.message();
    }
  }
  char seconds[32];
  std::snprintf(seconds, sizeof(seconds), "%.2f", out.seconds);
  LogInfo("navmesh: built " + name + " in " + seconds + " s (" + because + ")" + saved_to);
  return built;
}

}  // namespace bn
