#include "src/gen/scene_episodes.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "src/core/text.h"
#include "src/data/episode_io.h"
#include "src/gen/house_dataset.h"
#include "src/gen/walkable_areas.h"
#include "src/nav/navmesh.h"
#include "src/render/renderer.h"
#include "src/scene/scene_record.h"

namespace bn {

namespace fs = std::filesystem;

namespace {

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A relative reference that stays inside the scene's folder ("a/b.png", not "../b.png" or "/x").
bool Contained(const std::string& ref) {
  if (ref.empty() || ref[0] == '/') return false;
  const fs::path p = fs::path(ref).lexically_normal();
  return !p.empty() && *p.begin() != "..";
}

// Files a scene file refers to by relative name: a .gltf's buffers and images, an .obj's material libraries
// and their texture maps. `outside` collects references that leave the folder (they are not linked).
std::vector<std::string> SideFiles(const std::string& scene_path, std::vector<std::string>* outside) {
  std::vector<std::string> refs;
  const std::string lower = AsciiLower(scene_path);
  const fs::path dir = fs::path(scene_path).parent_path();
  auto add = [&](std::string ref) {
    // glTF URIs are percent-encoded; the common case is a plain relative name (spaces as %20).
    for (size_t at = ref.find("%20"); at != std::string::npos; at = ref.find("%20", at + 1)) ref.replace(at, 3, " ");
    if (ref.rfind("data:", 0) == 0) return;
    if (!Contained(ref)) {
      outside->push_back(ref);
      return;
    }
    if (std::find(refs.begin(), refs.end(), ref) == refs.end()) refs.push_back(ref);
  };
  if (EndsWith(lower, ".gltf")) {
    try {
      const nlohmann::json j = nlohmann::json::parse(ReadAll(scene_path));
      for (const char* list : {"buffers", "images"}) {
        if (!j.contains(list) || !j[list].is_array()) continue;
        for (const auto& e : j[list]) {
          if (e.contains("uri") && e["uri"].is_string()) add(e["uri"].get<std::string>());
        }
      }
    } catch (const nlohmann::json::exception&) {
      // The loader already read the file; an unparsable side list only means nothing extra is linked.
    }
  } else if (EndsWith(lower, ".obj")) {
    std::istringstream obj(ReadAll(scene_path));
    std::vector<std::string> libraries;
    for (std::string line; std::getline(obj, line);) {
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key != "mtllib") continue;
      for (std::string name; words >> name;) libraries.push_back(name);
    }
    for (const std::string& lib : libraries) {
      add(lib);
      if (!Contained(lib)) continue;
      std::istringstream mtl(ReadAll(dir / lib));
      for (std::string line; std::getline(mtl, line);) {
        std::istringstream words(line);
        std::string key, last;
        words >> key;
        if (key.rfind("map_", 0) != 0 && key != "bump" && key != "disp" && key != "norm") continue;
        for (std::string w; words >> w;) last = w;  // options come first, the file name last
        if (!last.empty()) add((fs::path(lib).parent_path() / last).string());
      }
    }
  }
  return refs;
}

// Habitat's stage config for the scene as it was read: the source's own (other attributes kept) with up, front
// and scale set, or a new one.
std::string StageConfigJson(const std::string& scene_path, const SceneLoadReport& report) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const fs::path p(scene_path);
  const std::string stem = p.stem().string();
  std::string id = p.filename().string();
  id = id.substr(0, id.find('.'));
  for (const std::string& base : {stem, id}) {
    const fs::path own = p.parent_path() / (base + ".stage_config.json");
    std::error_code ec;
    if (!fs::is_regular_file(own, ec)) continue;
    try {
      j = nlohmann::ordered_json::parse(ReadAll(own));
    } catch (const nlohmann::json::exception&) {
      j = nlohmann::ordered_json::object();
    }
    break;
  }
  if (!j.is_object()) j = nlohmann::ordered_json::object();
  if (!j.contains("render_asset")) j["render_asset"] = p.filename().string();
  j["up"] = {report.file_up.x, report.file_up.y, report.file_up.z};
  j["front"] = {report.file_front.x, report.file_front.y, report.file_front.z};
  j["scale"] = {report.file_scale.x, report.file_scale.y, report.file_scale.z};
  return j.dump(2) + "\n";
}

// One file of the output layout.
struct Planned {
  enum Kind { kLink, kWrite } kind = kWrite;
  std::string rel;     // relative to the dataset root
  std::string source;  // kLink: the absolute file it stands for
  std::string bytes;   // kWrite
};

bool SameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec);
}

// An existing path may be replaced when it is a link (no data is lost), a file an earlier run listed, or already
// exactly what would be written.
Status CheckTarget(const fs::path& root, const Planned& f, const std::set<std::string>& ours) {
  const fs::path target = root / f.rel;
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target, ec);
  if (ec || !fs::exists(st)) return Status::Ok();
  if (fs::is_symlink(st) || ours.count(f.rel)) return Status::Ok();
  if (fs::is_regular_file(st)) {
    if (f.kind == Planned::kWrite && ReadAll(target) == f.bytes) return Status::Ok();
    if (f.kind == Planned::kLink && SameFile(target, f.source)) {
      return InvalidArgument(target.string() +
                             " is the scene's own file: choose an --out outside the scene's folder tree");
    }
  }
  return InvalidArgument(target.string() +
                         " exists and was not written by batchnav gen-episodes; it is left as it "
                         "is: choose another --out");
}

Status WriteFile(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.good()) return IoError(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return IoError(path.string() + ": cannot write: " + ec.message());
  return Status::Ok();
}

enum class Placed { kHardLink, kSymlink, kCopy };

// Links (or copies) `source` to `target`, replacing what CheckTarget allowed. A hard link first: it stays inside
// the dataset's folder for eval's path confinement (a symbolic link resolves into the user's folder); a symbolic
// link across file systems; a copy where neither works or with `copy`.
Result<Placed> Place(const fs::path& target, const std::string& source, bool copy) {
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) return IoError(target.parent_path().string() + ": cannot create: " + ec.message());
  fs::remove(target, ec);
  if (!copy) {
    fs::create_hard_link(source, target, ec);
    if (!ec) return Placed::kHardLink;
    fs::create_symlink(source, target, ec);
    if (!ec) return Placed::kSymlink;
  }
  fs::copy_file(source, target, fs::copy_options::overwrite_existing, ec);
  if (ec) return IoError(target.string() + ": cannot copy " + source + ": " + ec.message());
  return Placed::kCopy;
}

std::string Join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

// "no object of the goal categories" -> what to try.
std::string NoGoalHint(const SceneEpisodesConfig& config, const SceneLoadReport& report, const SemanticSources& sources,
                       const EpisodeGenStats& stats) {
  int objects = 0;
  for (const CategoryGenStats& c : stats.categories) objects += c.objects;
  std::vector<std::string> names;
  for (const std::string& n : report.node_names) names.push_back("'" + n + "'");
  std::string hint;
  if (objects == 0) {
    hint = "no object of the goal categories (" + Join(config.episodes.categories, ", ") +
           ") in the scene; semantics: " +
           (sources.format == SemanticsFormat::kNone
                ? std::string("none found beside the scene")
                : std::string(SemanticsFormatName(sources.format)) + " from " + sources.table_path) +
           ". The file has " + std::to_string(report.nodes) + " nodes" +
           (names.empty() ? std::string("") : " (e.g. " + Join(names, ", ") + ")") +
           ": pass --semantics FILE (an HM3D <id>.semantic.txt, an MP3D .house, or a YAML map from node-name "
           "patterns to categories; see src/scene/README.md), or --categories with categories the scene has";
  } else {
    hint = std::to_string(objects) + " objects of the goal categories, none with a view point";
    if (!report.up_hint.empty()) hint += "; the up axis looks wrong: " + report.up_hint;
    hint += "; storeys: " + stats.storeys + "\nislands:\n" + stats.islands;
  }
  if (!report.up_hint.empty() && objects == 0) hint += "; the up axis also looks wrong: " + report.up_hint;
  return hint;
}

}  // namespace

std::string LayoutSceneName(const std::string& scene_path) {
  std::string name = fs::path(scene_path).filename().string();
  name = name.substr(0, name.find('.'));
  for (char& c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
  }
  return name.empty() ? "scene" : name;
}

Status GenerateSceneEpisodes(const SceneEpisodesConfig& config, SceneEpisodesResult* result) {
  SceneEpisodesResult local;
  SceneEpisodesResult& out = result ? *result : local;
  out = SceneEpisodesResult();
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(config.navmesh, "navmesh settings"));
  if (config.episodes.episodes <= 0) {
    return InvalidArgument("--episodes must be positive (got " + std::to_string(config.episodes.episodes) + ")");
  }
  if (config.out_dir.empty()) return InvalidArgument("--out is empty");
  std::error_code ec;
  const std::string source = fs::absolute(config.scene_path, ec).lexically_normal().string();

  BN_ASSIGN_OR_RETURN(SemanticSources sources, ResolveSemantics(source, config.load));
  BN_ASSIGN_OR_RETURN(SceneMesh mesh, LoadScene(source, config.load, &out.load));
  auto shared_mesh = std::make_shared<const SceneMesh>(std::move(mesh));
  NavMeshCacheOptions cache;
  cache.cache_dir = config.cache_dir;
  auto built = LoadOrBuildNavMesh(*shared_mesh, config.navmesh, cache, &out.navmesh);
  if (!built.ok()) return WithUpAxisHint(built.status(), out.load);
  const std::shared_ptr<NavMesh> nav = std::move(*built);
  BN_ASSIGN_OR_RETURN(std::shared_ptr<const RenderScene> render, RenderScene::Build(shared_mesh));

  const std::string name = LayoutSceneName(source);
  const std::string file = fs::path(source).filename().string();
  out.scene_id = name + "/" + file;
  Dataset dataset;
  SetHm3dCategoryMaps(&dataset);
  Status generated = GenerateEpisodes(*shared_mesh, *render, *nav, out.scene_id, config.episodes, &dataset, &out.stats);
  out.category_lines = out.stats.CategoryLines(config.episodes);
  if (!generated.ok()) {
    std::string message = source + ": " + generated.message();
    if (out.stats.goals - out.stats.dropped_goals == 0)
      message += "\n" + NoGoalHint(config, out.load, sources, out.stats);
    return Status(generated.code(), message);
  }
  out.episodes = static_cast<int>(dataset.episodes.size());
  BN_RETURN_IF_ERROR(AssignContentLayout(&dataset));

  // The layout. First every file is planned and checked, then written: nothing is half replaced.
  const fs::path root = fs::absolute(config.out_dir, ec).lexically_normal();
  const std::string split_dir = "episodes/" + config.split;
  const std::string split_rel = split_dir + "/" + config.split + ".json.gz";
  const std::string record_rel = split_dir + "/" + config.split + ".scenes.yaml";
  const std::string scene_dir = "scenes/" + name;
  out.split_file = (root / split_rel).string();

  std::set<std::string> ours = {split_rel, record_rel, split_dir + "/" + config.split + ".report.txt"};
  BN_ASSIGN_OR_RETURN(std::vector<SceneRecord> earlier, ReadSceneRecords((root / record_rel).string()));
  if (earlier.empty() && fs::exists(root / split_rel, ec)) {
    return InvalidArgument((root / split_rel).string() + " exists and was not written by batchnav gen-episodes (no " +
                           record_rel + " beside it); it is left as it is: choose another --out");
  }
  for (const SceneRecord& r : earlier) ours.insert(r.files.begin(), r.files.end());

  std::vector<Planned> plan;
  std::vector<std::string> notes;
  auto link = [&](const std::string& rel, const std::string& from) { plan.push_back({Planned::kLink, rel, from, ""}); };
  link(scene_dir + "/" + file, source);
  std::vector<std::string> outside;
  const fs::path source_dir = fs::path(source).parent_path();
  for (const std::string& ref : SideFiles(source, &outside)) {
    if (fs::exists(source_dir / ref, ec)) link(scene_dir + "/" + ref, (source_dir / ref).string());
  }
  for (const std::string& ref : outside) {
    notes.push_back("not linked: " + file + " refers to " + ref + ", outside its folder (copy it next to " +
                    (root / scene_dir).string() + " by hand)");
  }
  if (sources.format != SemanticsFormat::kNone) {
    const SemanticSources names = DetectedSemanticsNames((root / scene_dir / file).string(), sources.format);
    const fs::path rel_dir = fs::path(scene_dir);
    link((rel_dir / fs::path(names.table_path).filename()).string(), fs::absolute(sources.table_path, ec).string());
    if (!sources.mesh_path.empty() && !SameFile(sources.mesh_path, source)) {
      link((rel_dir / fs::path(names.mesh_path).filename()).string(), fs::absolute(sources.mesh_path, ec).string());
    }
  }
  const std::string own_navmesh = NavMeshPathFor(source);
  if (fs::exists(own_navmesh, ec)) {
    link(scene_dir + "/" + fs::path(NavMeshPathFor(file)).filename().string(), own_navmesh);
  }
  const std::string stage_rel = scene_dir + "/" + fs::path(source).stem().string() + ".stage_config.json";
  plan.push_back({Planned::kWrite, stage_rel, "", StageConfigJson(source, out.load)});
  const std::string content_rel = split_dir + "/content/" + name + ".json.gz";

  SceneRecord record;
  record.scene_id = out.scene_id;
  record.source = source;
  record.semantics = SemanticsFormatName(sources.format);
  record.semantics_source = sources.table_path.empty() ? "" : fs::absolute(sources.table_path, ec).string();
  record.up_source = out.load.up_source;
  record.scale_source = out.load.scale_source;
  record.options.up_axis = config.load.up_axis;
  record.options.scale = config.load.scale;
  record.options.remove = config.load.remove;
  record.options.non_walkable = config.load.non_walkable;
  for (const Planned& f : plan) record.files.push_back(f.rel);
  record.files.push_back(content_rel);

  // The report, for the folder and for the caller.
  std::string report = "batchnav gen-episodes: " + std::to_string(out.episodes) + " episodes for " + source + "\n";
  report += "scene_id: " + out.scene_id + " (relative to " + (root / "scenes").string() + ")\n";
  report += "up axis: " + out.load.up_axis + " (" + out.load.up_source + "); scale " +
            std::to_string(out.load.file_scale.x) + " (" + out.load.scale_source + ")\n";
  report += "semantics: " + record.semantics +
            (record.semantics_source.empty() ? "" : " (" + record.semantics_source + ")") + "\n";
  if (!config.load.remove.empty())
    report += "scene.remove: " + Join(config.load.remove, ", ") + " (" + std::to_string(out.load.removed_triangles) +
              " triangles)\n";
  if (!config.load.non_walkable.empty()) {
    report += "navmesh.non_walkable: " + Join(config.load.non_walkable, ", ") + " (" +
              std::to_string(out.load.non_walkable_triangles) + " triangles)\n";
  }
  const char* source_names[] = {"the scene's own navmesh", "the cache", "a fresh build"};
  report += "navmesh: " + std::string(source_names[static_cast<int>(out.navmesh.source)]) +
            (out.navmesh.path.empty() ? "" : " (" + out.navmesh.path + ")") +
            (out.navmesh.reason.empty() ? "" : "; built because " + out.navmesh.reason) + "\n";
  report += "storeys: " + out.stats.storeys + "\nislands:\n" + out.stats.islands + "episodes per category:\n";
  for (const std::string& line : out.category_lines) report += "  " + line + "\n";
  for (const std::string& w : out.load.warnings) report += "warning: " + w + "\n";
  for (const std::string& n : notes) report += "note: " + n + "\n";
  out.report = report;
  plan.push_back({Planned::kWrite, split_dir + "/" + config.split + ".report.txt", "", report});
  plan.push_back({Planned::kWrite, record_rel, "", SceneRecordsToYaml({record})});

  for (const Planned& f : plan) BN_RETURN_IF_ERROR(CheckTarget(root, f, ours));
  for (const std::string& rel : {split_rel, content_rel}) {
    BN_RETURN_IF_ERROR(CheckTarget(root, Planned{Planned::kWrite, rel, "", ""}, ours));
  }
  // Content files of scenes an earlier run wrote here would be loaded with the new episodes.
  for (const std::string& rel : ours) {
    if (rel.rfind(split_dir + "/content/", 0) == 0 && rel != content_rel) fs::remove(root / rel, ec);
  }
  for (const Planned& f : plan) {
    if (f.rel == record_rel) continue;  // last: the record marks a complete dataset
    if (f.kind == Planned::kLink) {
      BN_ASSIGN_OR_RETURN(Placed how, Place(root / f.rel, f.source, config.copy_scene));
      out.symlinked = out.symlinked || how == Placed::kSymlink;
    } else {
      fs::create_directories((root / f.rel).parent_path(), ec);
      BN_RETURN_IF_ERROR(WriteFile(root / f.rel, f.bytes));
    }
  }
  BN_RETURN_IF_ERROR(SaveDataset(dataset, out.split_file));
  return WriteFile(root / record_rel, SceneRecordsToYaml({record}));
}

}  // namespace bn
