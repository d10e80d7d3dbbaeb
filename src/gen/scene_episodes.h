#pragma once
// `batchnav gen-episodes`: ObjectNav episodes for one scene file the user has, written as a dataset root that
// `batchnav eval --set dataset.path=<out>` runs from any folder:
//
//   <out>/scenes/<name>/<scene file>             a hard link to the scene (a symbolic link across file systems, a
//                                                 copy with copy_scene or where neither works), plus the files it
//                                                 refers to (.gltf buffers and images, .obj libraries and maps)
//   <out>/scenes/<name>/<stem>.stage_config.json  Habitat's stage config: the up/front/scale the scene was read with
//   <out>/scenes/<name>/<habitat semantic names>  the semantics used, linked under the names Habitat and
//                                                 batchnav look for (<id>.semantic.txt + .semantic.glb,
//                                                 <id>.house + <id>_semantic.ply, <stem>.semantics.yaml)
//   <out>/scenes/<name>/<stem>.navmesh           a link to the scene's own .navmesh, when it has one
//   <out>/episodes/<split>/<split>.json.gz, content/<name>.json.gz   the episodes (scene_id "<name>/<file>")
//   <out>/episodes/<split>/<split>.scenes.yaml   the scene record (scene_record.h): up axis, scale, semantics,
//                                                 scene edits and the files above
//   <out>/episodes/<split>/<split>.report.txt    what was made per category, storeys, islands, navmesh source
//
// Nothing is written outside <out>; the scene's folder is only read. An existing file in the way that batchnav
// did not write (it is not listed in an earlier record there, and is not a link) is an error, never replaced.
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/gen/episode_generator.h"
#include "src/nav/navmesh_cache.h"
#include "src/nav/navmesh_settings.h"
#include "src/scene/scene_loader.h"

namespace bn {

struct SceneEpisodesConfig {
  std::string scene_path;
  SceneLoadOptions load;  // semantics_path, up_axis, scale, remove, non_walkable
  std::string out_dir;    // the dataset root
  std::string split = "val";
  std::string cache_dir;  // navmesh cache ("" = DefaultCacheDir())
  bool copy_scene = false;
  NavMeshSettings navmesh;
  EpisodeGenConfig episodes;
};

struct SceneEpisodesResult {
  std::string scene_id;  // "<name>/<file>", relative to <out>/scenes
  std::string split_file;
  int episodes = 0;
  EpisodeGenStats stats;
  SceneLoadReport load;
  NavMeshCacheInfo navmesh;
  std::vector<std::string> category_lines;  // EpisodeGenStats::CategoryLines
  std::string report;                       // the text of <split>.report.txt
  // A file was placed as a symbolic link: eval then needs dataset.allow_outside_paths (it resolves outside <out>).
  bool symlinked = false;
};

// Fails (naming the scene and what to try: --semantics with the file's node names, --up, the rule that rejected
// the draws) when no episode can be made; a partial result is not an error (see result->stats).
Status GenerateSceneEpisodes(const SceneEpisodesConfig& config, SceneEpisodesResult* result);

// The scene's name in the layout: its file name up to the first dot, other characters than [A-Za-z0-9._-]
// replaced by '_' ("X.basis.glb" -> "X").
std::string LayoutSceneName(const std::string& scene_path);

}  // namespace bn
