// `batchnav scene-info FILE [--semantics FILE] [--up auto|y|z] [--scale S] [--remove RE]... [--non-walkable RE]...
//                     [--navmesh [--navmesh-settings FILE] [--cache-dir DIR]] [--json]`: loads one scene the way
// every other command does and prints its size, bounds, orientation and unit scale (and where they came from),
// semantics source, objects per category, how each pattern matched, and with --navmesh its islands and storeys.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include "src/cli/command.h"
#include "src/core/log.h"
#include "src/gen/walkable_areas.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_cache.h"
#include "src/render/renderer.h"
#include "src/scene/scene_loader.h"

namespace bn::cli {

namespace {

struct SceneInfoOptions {
  std::string file;
  SceneLoadOptions load;
  std::string up = "auto";
  bool json = false;
  bool navmesh = false;
  std::string navmesh_settings;
  std::string cache_dir;
};

nlohmann::json MatchesJson(const std::vector<ScenePatternMatch>& matches) {
  nlohmann::json list = nlohmann::json::array();
  for (const ScenePatternMatch& m : matches) {
    nlohmann::json j = {{"pattern", m.pattern}, {"nodes", m.nodes}, {"objects", m.objects}, {"triangles", m.triangles}};
    if (!m.category.empty()) j["category"] = m.category;
    list.push_back(j);
  }
  return list;
}

void PrintMatches(const char* title, const std::vector<ScenePatternMatch>& matches) {
  if (matches.empty()) return;
  std::printf("%s\n", title);
  for (const ScenePatternMatch& m : matches) {
    std::printf("  %-28s", ("'" + m.pattern + "'").c_str());
    if (!m.category.empty()) std::printf(" -> %-14s", m.category.c_str());
    std::printf(" %d nodes, %d objects, %zu triangles%s\n", m.nodes, m.objects, m.triangles,
                m.triangles == 0 ? "  (matches nothing)" : "");
  }
}

// The navmesh part of --navmesh: islands and storeys (the rules gen-episodes applies).
struct NavmeshInfo {
  NavMeshCacheInfo cache;
  NavMeshStats stats;
  WalkableAreas areas;
};

Result<NavmeshInfo> AnalyzeNavmesh(const SceneInfoOptions& o, std::shared_ptr<const SceneMesh> mesh) {
  NavMeshSettings settings;
  if (!o.navmesh_settings.empty()) {
    BN_ASSIGN_OR_RETURN(settings, LoadNavMeshSettings(o.navmesh_settings));
  }
  NavmeshInfo info;
  NavMeshCacheOptions cache;
  cache.cache_dir = o.cache_dir;
  BN_ASSIGN_OR_RETURN(std::shared_ptr<NavMesh> nav, LoadOrBuildNavMesh(*mesh, settings, cache, &info.cache));
  BN_ASSIGN_OR_RETURN(std::shared_ptr<const RenderScene> render, RenderScene::Build(mesh));
  info.stats = nav->Stats();
  info.areas = AnalyzeWalkableAreas(*nav, *render);
  return info;
}

int Run(SceneInfoOptions& o) {
  auto up = ParseUpAxis(o.up);
  if (!up.ok()) return FatalInput("scene-info", up.status().message());
  o.load.up_axis = *up;
  // --json carries the warnings itself; stderr stays quiet so the output parses.
  if (o.json) SetLogLevel(LogLevel::kError);
  auto sources = ResolveSemantics(o.file, o.load);
  const auto start = std::chrono::steady_clock::now();
  SceneLoadReport report;
  auto loaded = LoadScene(o.file, o.load, &report);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!loaded.ok()) return FatalInput("scene-info", loaded.status().message());
  auto mesh = std::make_shared<const SceneMesh>(std::move(*loaded));
  const SceneMesh& m = *mesh;
  std::optional<NavmeshInfo> nav;
  // A navmesh that cannot be built (no navigable area, e.g. the wrong up axis) still gets the rest of the report,
  // which says why; the command then fails.
  std::string nav_error;
  if (o.navmesh) {
    auto analyzed = AnalyzeNavmesh(o, mesh);
    if (analyzed.ok()) {
      nav = std::move(*analyzed);
    } else {
      nav_error = WithUpAxisHint(analyzed.status(), report).message();
    }
  }

  std::map<std::string, int> per_category;  // objects that have triangles, by category
  int empty_objects = 0;
  for (const SceneObject& obj : m.objects) {
    if (obj.bounds.Empty()) {
      ++empty_objects;
    } else {
      ++per_category[obj.category];
    }
  }
  const size_t labeled = m.triangle_object.size() - std::count(m.triangle_object.begin(), m.triangle_object.end(), -1);
  const double labeled_pct = m.NumTriangles() ? 100.0 * labeled / m.NumTriangles() : 0.0;
  const SemanticSources src = sources.ok() ? *sources : SemanticSources{};
  // + 0.0f turns the -0 the z-up rotation produces into 0 for printing.
  const Vec3f lo = m.bounds.min + Vec3f{0.f, 0.f, 0.f}, hi = m.bounds.max + Vec3f{0.f, 0.f, 0.f};
  const Vec3f s = report.file_scale;

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["triangles"] = m.NumTriangles();
    j["vertices"] = m.vertices.size();
    j["bounds"] = {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}};
    j["up"] = {{"axis", report.up_axis},
               {"source", report.up_source},
               {"file_up", {report.file_up.x, report.file_up.y, report.file_up.z}},
               {"file_front", {report.file_front.x, report.file_front.y, report.file_front.z}},
               {"up_facing_area_m2", report.up_facing_area_m2},
               {"best_other", report.best_other_up},
               {"best_other_up_facing_area_m2", report.best_other_up_facing_area_m2},
               {"suggested", report.better_up}};
    j["scale"] = {{"value", {s.x, s.y, s.z}}, {"source", report.scale_source}};
    j["textures"] = m.textures.size();
    j["semantics"] = {{"format", SemanticsFormatName(src.format)},
                      {"table", src.table_path},
                      {"mesh", src.mesh_path},
                      {"rules", MatchesJson(report.semantic_rules)}};
    j["nodes"] = report.nodes;
    j["node_names"] = report.node_names;
    j["remove"] = MatchesJson(report.remove);
    j["non_walkable"] = MatchesJson(report.non_walkable);
    j["removed_triangles"] = report.removed_triangles;
    j["non_walkable_triangles"] = report.non_walkable_triangles;
    j["objects"] = m.objects.size();
    j["objects_without_triangles"] = empty_objects;
    j["labeled_triangles"] = labeled;
    j["categories"] = per_category;
    j["warnings"] = report.warnings;
    j["load_ms"] = load_ms;
    if (nav) {
      nlohmann::json islands = nlohmann::json::array();
      for (const WalkableIsland& i : nav->areas.islands) {
        islands.push_back({{"id", i.id},
                           {"area_m2", i.area_m2},
                           {"indoor_area_m2", i.indoor_area_m2},
                           {"min_y", i.min_y},
                           {"max_y", i.max_y},
                           {"radius_m", i.radius_m},
                           {"levels", i.levels},
                           {"eligible", i.eligible}});
      }
      nlohmann::json storeys = nlohmann::json::array();
      for (const Storey& st : nav->areas.storeys) {
        storeys.push_back({{"floor_y", st.floor_y}, {"area_m2", st.area_m2}, {"islands", st.islands}});
      }
      j["navmesh"] = {{"source", nav->cache.path.empty() ? "built" : nav->cache.path},
                      {"navigable_area_m2", nav->stats.navigable_area_m2},
                      {"islands", islands},
                      {"roofed", nav->areas.roofed},
                      {"storeys", storeys},
                      {"storeys_connected", nav->areas.connected}};
    } else if (!nav_error.empty()) {
      j["navmesh"] = {{"error", nav_error}};
    }
    std::printf("%s\n", j.dump().c_str());
    return nav_error.empty() ? 0 : 2;
  }
  std::printf("file:       %s\n", o.file.c_str());
  std::printf("triangles:  %zu\n", m.NumTriangles());
  std::printf("vertices:   %zu\n", m.vertices.size());
  std::printf("bounds (m): min (%.3f, %.3f, %.3f)  max (%.3f, %.3f, %.3f)  size (%.3f x %.3f x %.3f)\n", lo.x, lo.y,
              lo.z, hi.x, hi.y, hi.z, hi.x - lo.x, hi.y - lo.y, hi.z - lo.z);
  std::printf("up axis:    %s (%s); %.1f m2 faces up", report.up_axis.c_str(), report.up_source.c_str(),
              report.up_facing_area_m2);
  if (!report.best_other_up.empty()) {
    std::printf(", %.1f m2 would with %s up", report.best_other_up_facing_area_m2, report.best_other_up.c_str());
  }
  std::printf("%s\n", report.better_up.empty()
                          ? ""
                          : ("  -> probably " + report.better_up + "-up: --up " + report.better_up).c_str());
  if (s.x == s.y && s.y == s.z) {
    std::printf("unit scale: %g m per unit (%s)\n", s.x, report.scale_source.c_str());
  } else {
    std::printf("unit scale: (%g, %g, %g) (%s)\n", s.x, s.y, s.z, report.scale_source.c_str());
  }
  std::printf("textures:   %zu\n", m.textures.size());
  std::printf("semantics:  %s", SemanticsFormatName(src.format));
  if (!src.table_path.empty()) std::printf(" (%s", src.table_path.c_str());
  if (!src.mesh_path.empty()) std::printf(", %s", src.mesh_path.c_str());
  if (!src.table_path.empty()) std::printf(")");
  std::printf("\n");
  std::printf("nodes:      %d", report.nodes);
  for (size_t i = 0; i < report.node_names.size(); ++i)
    std::printf("%s'%s'", i ? ", " : " (with triangles: ", report.node_names[i].c_str());
  std::printf("%s\n", report.node_names.empty() ? "" : ")");
  PrintMatches("semantic map patterns:", report.semantic_rules);
  PrintMatches("scene.remove patterns:", report.remove);
  PrintMatches("navmesh.non_walkable patterns:", report.non_walkable);
  std::printf("objects:    %zu", m.objects.size());
  if (empty_objects > 0) std::printf(" (%d without triangles)", empty_objects);
  std::printf("; labeled triangles %zu (%.1f%%)\n", labeled, labeled_pct);
  std::vector<std::pair<std::string, int>> sorted(per_category.begin(), per_category.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [category, count] : sorted) std::printf("  %-30s %d\n", category.c_str(), count);
  std::printf("load time:  %.1f ms\n", load_ms);
  if (nav) {
    std::printf("navmesh:    %.1f m2 navigable, %d islands (%s)\n", nav->stats.navigable_area_m2,
                nav->stats.num_islands, nav->cache.path.empty() ? "built, not cached" : nav->cache.path.c_str());
    std::printf("%s", DescribeIslands(nav->areas).c_str());
    std::printf("storeys:    %s\n", DescribeStoreys(nav->areas).c_str());
  } else if (!nav_error.empty()) {
    std::printf("navmesh:    none\n");
    return FatalInput("scene-info", nav_error);
  }
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto opt = std::make_shared<SceneInfoOptions>();
  sub.add_option("file", opt->file,
                 "scene file (any format assimp reads; .glb is z-up unless a stage config says otherwise)")
      ->required();
  sub.add_option(
      "--semantics", opt->load.semantics_path,
      "semantics file: <id>.semantic.txt (HM3D), <id>.house or <id>_semantic.ply (MP3D), or a .yaml node-name "
      "map; default: auto-detect beside FILE");
  sub.add_option("--up", opt->up, "up axis of the file: auto (Habitat's rule), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  sub.add_option("--scale", opt->load.scale, "metres per file unit (default: the stage config's, else 1)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--remove", opt->load.remove, "regex over node names and categories to remove (repeatable)");
  sub.add_option("--non-walkable", opt->load.non_walkable,
                 "regex over node names and categories never walkable (repeatable)");
  sub.add_flag("--navmesh", opt->navmesh, "build (or load) the navmesh and list its islands and storeys");
  sub.add_option("--navmesh-settings", opt->navmesh_settings,
                 "navmesh settings file (YAML or habitat JSON) for --navmesh");
  sub.add_option("--cache-dir", opt->cache_dir, "navmesh cache folder (default $XDG_CACHE_HOME/batchnav)");
  sub.add_flag("--json", opt->json, "print one JSON object instead of text");
  return [opt] { return Run(*opt); };
}

const bool kRegistered = RegisterCommand({"scene-info", "print a scene's size, bounds and semantic objects", &Setup});

}  // namespace

}  // namespace bn::cli
