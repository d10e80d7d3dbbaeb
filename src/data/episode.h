#pragma once
// ObjectNav-v1 episode datasets (habitat-lab's `ObjectNav-v1` json.gz format) as plain structs.
// Reading and writing: src/data/episode_io.h. Format notes: /work/shared/reference/habitat-formats.md §1.
//
// Numbers are kept as the doubles parsed from the file, so writing them back with shortest round-trip
// formatting gives the same values (not always the same text: "4.29130" comes back as "4.2913").
// Fields the reader does not interpret are kept verbatim as compact JSON text (RawJson), in file order,
// so nothing is lost on a load/save round trip.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "src/core/status.h"
#include "src/core/vec.h"

namespace bn {

template <class S>
class KeyTable;

using Vec3d = std::array<double, 3>;  // habitat world frame (y up), metres
using Quatd = std::array<double, 4>;  // [x, y, z, w] as stored in the files (w LAST)

inline Vec3f ToVec3f(const Vec3d& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// One JSON value kept as text in the writer's style (see json_writer.h), e.g. "null", "[1, 2]".
struct RawJson {
  std::string text = "null";
  bool is_null() const { return text == "null"; }
  bool operator==(const RawJson& o) const { return text == o.text; }
};
// Keys the reader did not know, with their values, in file order. Written back after the known keys.
using JsonFields = std::vector<std::pair<std::string, RawJson>>;

// A spot from which the goal object is visible ("view_points" entry: {"agent_state": {...}, "iou": x}).
struct ViewPoint {
  Vec3d position{};              // agent_state.position
  Quatd rotation{0, 0, 0, 1};    // agent_state.rotation [x, y, z, w]
  std::optional<double> iou;     // visibility score; unused by the metrics; null when absent
  JsonFields agent_state_extra;  // unknown keys inside agent_state
  JsonFields extra;              // unknown keys of the view point
};

struct ObjectGoal {
  Vec3d position{};                        // object centre, world
  std::optional<double> radius;            // null in ObjectNav files
  int64_t object_id = 0;                   // HM3D: instance id from *.semantic.txt; MP3D: .house object index
  std::optional<std::string> object_name;  // HM3D "bed_16" (raw category + instance id)
  RawJson object_name_id;                  // null in the files seen
  std::string object_category;             // task category, e.g. "bed"
  RawJson room_id;                         // null in HM3D
  RawJson room_name;                       // null in HM3D
  std::vector<ViewPoint> view_points;
  JsonFields extra;
};

struct EpisodeInfo {
  std::optional<double> geodesic_distance_m;      // "geodesic_distance": start -> nearest view point (navmesh)
  std::optional<double> euclidean_distance_m;     // "euclidean_distance"
  std::optional<int64_t> closest_goal_object_id;  // object_id of the geodesically closest goal
  JsonFields extra;                               // e.g. MP3D's navigation_bounds, best_viewpoint_position
};

struct Episode {
  // Two ids: `episode_id` is the string stored in the file ("39"). habitat-lab's loader throws it away and
  // REPLACES it with str(index_in_file), the position of the episode inside the file it came from (every
  // content file counts 0..N-1 again). Use HabitatEpisodeId() to match habitat's logs and results.
  std::string episode_id;
  int64_t index_in_file = 0;
  int32_t file_index = 0;  // into Dataset::files

  std::string scene_id;  // as stored, e.g. "hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb"
  std::string scene_dataset_config = "default";
  std::vector<std::string> additional_obj_config_paths;
  Vec3d start_position{};
  Quatd start_rotation{0, 0, 0, 1};  // [x, y, z, w]; in practice a pure yaw [0, sin(t/2), 0, cos(t/2)]
  double start_yaw_rad = 0;          // derived from start_rotation at load (see YawFromQuaternion)
  std::optional<EpisodeInfo> info;   // nullopt <-> "info": null
  std::vector<ObjectGoal> goals;     // inline goals; [] in ObjectNav content files (see EpisodeGoals)
  RawJson start_room;
  RawJson shortest_paths;  // null for HM3D; MP3D v1 has action-only paths
  std::string object_category;
  JsonFields extra;

  std::string HabitatEpisodeId() const { return std::to_string(index_in_file); }
};

// name -> id in file order (std::map would lose the order, which the writer reproduces).
struct CategoryMap {
  std::vector<std::pair<std::string, int64_t>> entries;
  const int64_t* Find(const std::string& name) const;
  bool operator==(const CategoryMap& o) const { return entries == o.entries; }
};

// One json(.gz) file of the dataset: the split file or one content/<scene>.json.gz.
struct DatasetFile {
  std::string content_name;  // "" for the split file, else the <scene> of the content file
  std::string path;          // where it was loaded from ("" for a dataset built in memory)
  size_t first_episode = 0;  // its episodes are Dataset::episodes[first_episode, first_episode + num_episodes)
  size_t num_episodes = 0;
  bool has_goals_by_category = false;  // the file has a "goals_by_category" key
  std::vector<std::string> goal_keys;  // the keys it holds, in file order
  bool has_category_maps = true;       // the file repeats the two category maps
  JsonFields extra;                    // unknown top-level keys
};

struct Dataset {
  CategoryMap category_to_task_category_id;  // reported by the ObjectGoal sensor
  // "category_to_scene_annotation_category_id" (HM3D), or "category_to_mp3d_category_id" in MP3D v1 files
  // (then mp3d_category_key is true and the writer uses that name). Not used by the metrics.
  CategoryMap category_to_scene_annotation_category_id;
  bool mp3d_category_key = false;
  // Top-level "content_scenes_path" of the split file, e.g. "{data_path}/content/{scene}.json.gz".
  std::optional<std::string> content_scenes_path;

  // "<basename(scene_id)>_<object_category>" -> every instance of that category in that scene. Keys that
  // were de-duplicated from inline goals (files without goals_by_category) are here too, but in no
  // DatasetFile::goal_keys, so the writer does not add them to the file.
  std::map<std::string, std::vector<ObjectGoal>> goals_by_category;
  std::vector<Episode> episodes;   // split-file episodes first, then content files in sorted scene order
  std::vector<DatasetFile> files;  // layout; empty for a dataset built in memory (SaveDataset derives it)
};

// basename(scene_id) + "_" + object_category, habitat's ObjectGoalNavEpisode.goals_key.
std::string GoalsKey(const Episode& episode);
// basename(scene_id) cut at its first '.': "a/b/TEEsavR23oF.basis.glb" -> "TEEsavR23oF" (content file name).
std::string SceneName(const std::string& scene_id);

// The goals habitat attaches to the episode: goals_by_category[GoalsKey(episode)]. nullptr when there is no
// such key (then the episode cannot be run; ValidateEpisode says so).
const std::vector<ObjectGoal>* EpisodeGoals(const Dataset& dataset, const Episode& episode);
// Every view-point position of every goal, in goal order: the DistanceToGoal (VIEW_POINTS) target set.
std::vector<Vec3f> ViewPointPositions(const std::vector<ObjectGoal>& goals);
std::vector<Vec3f> EpisodeViewPointPositions(const Dataset& dataset, const Episode& episode);

// Heading about +y of a rotation given as [x, y, z, w]: the angle t with forward = (-sin t, 0, -cos t),
// computed from the rotated -z axis, so a pure yaw [0, sin(t/2), 0, cos(t/2)] gives t (in (-pi, pi]).
double YawFromQuaternion(const Quatd& q);
// The inverse for a pure yaw: [0, sin(t/2), 0, cos(t/2)].
Quatd QuaternionFromYaw(double yaw_rad);

// "" when the episode can be evaluated, else one line saying why not that names the episode (file, index,
// episode_id). Checks: the category is in category_to_task_category_id with an id in [0, 2^31); the goals key
// exists, its goals' object ids are in [0, 2^31) and at least one goal has a view point; the start position is
// finite; the start rotation is a unit quaternion (|q| within 1e-3 of 1) and a pure yaw (rotated up axis within
// 1e-3 of +y).
// Per-episode problems are data, not a load failure: the evaluator writes an error row and goes on.
std::string ValidateEpisode(const Dataset& dataset, size_t episode_index);
// One entry per episode (empty string = fine).
std::vector<std::string> ValidateEpisodes(const Dataset& dataset);
// The first ValidateEpisode problem as an InvalidArgument, or Ok.
Status ValidateDataset(const Dataset& dataset);
// "<file>: episodes[<index_in_file>] (episode_id \"<id>\")", for messages.
std::string EpisodeLabel(const Dataset& dataset, size_t episode_index);

// ---- scene paths ----
// habitat-lab's rule: a scene_id starting with "data/scene_datasets/" loses that prefix, then the result is
// joined onto scenes_dir (os.path.join: an absolute scene_id, or an empty scenes_dir, leaves it as is).
std::string ResolveScenePath(const std::string& scene_id, const std::string& scenes_dir);

// Whether `path` lies inside the folder `root` once both are made absolute and resolved (symlinks, ".", ".."),
// as far as they exist; an empty root means the working folder. Dataset files name scenes and content files
// by path: a path that escapes its folder (an absolute scene_id, "../", a symlink out of the folder, a
// content_scenes_path like "/etc/{scene}") is refused unless dataset.allow_outside_paths lifts the check.
bool PathInside(const std::string& path, const std::string& root);
// "" when `path` is inside `root` (or `allow_outside` is set), else one line naming the path, the folder
// (`what` says what the path is, e.g. "scene_id 'x/../../y.glb'") and the key that lifts the check.
std::string OutsidePathProblem(const std::string& what, const std::string& path, const std::string& root,
                               bool allow_outside);

// Our own layout (ARCHITECTURE §4): a root with scenes/<id>/<id>.glb and episodes/<split>/<split>.json.gz.
// Episodes written for it use scene_id "<id>/<id>.glb", i.e. relative to <root>/scenes.
struct DatasetPaths {
  std::string split_file;  // <root>/episodes/<split>/<split>.json.gz
  std::string scenes_dir;  // <root>/scenes
};
DatasetPaths LayoutPaths(const std::string& root, const std::string& split);
std::string LayoutSceneId(const std::string& scene_name);  // "<id>/<id>.glb"

// Where a run's episodes and scenes are (the dataset.* config keys, DatasetConfigKeys()).
struct DatasetConfig {
  std::string path = "data/proc-val";  // our layout's root (LayoutPaths)
  std::string split = "val";
  std::string scenes_dir;            // habitat's scenes folder; "" = <path>/scenes (or scene_id as is)
  std::string episodes;              // a habitat split file ("{split}" -> split); "" = our layout under path
  int64_t episodes_per_scene = 0;    // > 0: only the first N episodes of each scene, in file order
  bool allow_outside_paths = false;  // scene/content paths may resolve outside the dataset's folders
  std::string cache_dir;             // derived files (built navmeshes); "" = DefaultCacheDir() (navmesh_cache.h)
  std::string preset;                // "" or a configs/datasets/<preset>.yaml, applied by the config loader
};
const KeyTable<DatasetConfig>& DatasetConfigKeys();

// dataset.episodes (the split file; "{split}" is replaced by dataset.split) with dataset.scenes_dir, as for a
// habitat install; otherwise our own layout under dataset.path, dataset.scenes_dir overriding its scenes folder.
DatasetPaths ResolveDatasetPaths(const DatasetConfig& dataset);

}  // namespace bn
