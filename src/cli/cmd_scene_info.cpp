// `batchnav scene-info FILE [--semantics FILE] [--up auto|y|z] [--json]`: loads one scene the way every
// other command does and prints its size, bounds, semantics source, objects per category and load time.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include "src/cli/command.h"
#include "src/scene/scene_loader.h"

namespace bn::cli {

namespace {

struct SceneInfoOptions {
  std::string file;
  std::string semantics;
  std::string up = "auto";
  bool json = false;
};

int Run(const SceneInfoOptions& o) {
  SceneLoadOptions load;
  load.semantics_path = o.semantics;
  load.up_axis = o.up == "y" ? UpAxis::kY : o.up == "z" ? UpAxis::kZ : UpAxis::kAuto;
  auto sources = ResolveSemantics(o.file, load);
  const auto start = std::chrono::steady_clock::now();
  auto loaded = LoadScene(o.file, load);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!loaded.ok()) return FatalInput("scene-info", loaded.status().message());
  const SceneMesh& m = *loaded;

  std::map<std::string, int> per_category;  // objects that have triangles, by category
  int empty_objects = 0;
  for (const SceneObject& obj : m.objects) {
    if (obj.bounds.Empty()) {
      ++empty_objects;
    } else {
      ++per_category[obj.category];
    }
  }
  const size_t labeled = m.triangle_object.size() -
                         std::count(m.triangle_object.begin(), m.triangle_object.end(), -1);
  const double labeled_pct = m.NumTriangles() ? 100.0 * labeled / m.NumTriangles() : 0.0;
  const SemanticSources src = sources.ok() ? *sources : SemanticSources{};
  // + 0.0f turns the -0 the z-up rotation produces into 0 for printing.
  const Vec3f lo = m.bounds.min + Vec3f{0.f, 0.f, 0.f}, hi = m.bounds.max + Vec3f{0.f, 0.f, 0.f};

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["triangles"] = m.NumTriangles();
    j["vertices"] = m.vertices.size();
    j["bounds"] = {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}};
    j["textures"] = m.textures.size();
    j["semantics"] = {{"format", SemanticsFormatName(src.format)}, {"table", src.table_path}, {"mesh", src.mesh_path}};
    j["objects"] = m.objects.size();
    j["objects_without_triangles"] = empty_objects;
    j["labeled_triangles"] = labeled;
    j["categories"] = per_category;
    j["load_ms"] = load_ms;
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("file:       %s\n", o.file.c_str());
  std::printf("triangles:  %zu\n", m.NumTriangles());
  std::printf("vertices:   %zu\n", m.vertices.size());
  std::printf("bounds (m): min (%.3f, %.3f, %.3f)  max (%.3f, %.3f, %.3f)  size (%.3f x %.3f x %.3f)\n",
              lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, hi.x - lo.x, hi.y - lo.y, hi.z - lo.z);
  std::printf("textures:   %zu\n", m.textures.size());
  std::printf("semantics:  %s", SemanticsFormatName(src.format));
  if (!src.table_path.empty()) std::printf(" (%s", src.table_path.c_str());
  if (!src.mesh_path.empty()) std::printf(", %s", src.mesh_path.c_str());
  if (!src.table_path.empty()) std::printf(")");
  std::printf("\n");
  std::printf("objects:    %zu", m.objects.size());
  if (empty_objects > 0) std::printf(" (%d without triangles)", empty_objects);
  std::printf("; labeled triangles %zu (%.1f%%)\n", labeled, labeled_pct);
  std::vector<std::pair<std::string, int>> sorted(per_category.begin(), per_category.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [category, count] : sorted) std::printf("  %-30s %d\n", category.c_str(), count);
  std::printf("load time:  %.1f ms\n", load_ms);
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto opt = std::make_shared<SceneInfoOptions>();
  sub.add_option("file", opt->file, "scene file (any format assimp reads; .glb is z-up unless a stage config says otherwise)")
      ->required();
  sub.add_option("--semantics", opt->semantics,
                 "semantics file: <id>.semantic.txt (HM3D), <id>.house or <id>_semantic.ply (MP3D), or a .yaml node-name "
                 "map; default: auto-detect beside FILE");
  sub.add_option("--up", opt->up, "up axis of the file: auto (Habitat's rule), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  sub.add_flag("--json", opt->json, "print one JSON object instead of text");
  return [opt] { return Run(*opt); };
}

const bool kRegistered = RegisterCommand({"scene-info", "print a scene's size, bounds and semantic objects", &Setup});

}  // namespace

}  // namespace bn::cli
