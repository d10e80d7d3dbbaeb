#pragma once
// Loading and saving ObjectNav-v1 datasets in habitat-lab's layout:
//   <dir>/<split>.json.gz            the split file (HM3D/MP3D val: "episodes": [] and the category maps)
//   <dir>/content/<scene>.json.gz    one per scene: goals_by_category, episodes, category maps
// Plain (not gzip'd) JSON files are read too; gzip is detected by its magic bytes.
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/data/episode.h"

namespace bn {

struct LoadOptions {
  // habitat's `content_scenes`: which content/<scene> files to read; "*" = every file in the folder
  // (sorted by name, as habitat-lab lists them).
  std::vector<std::string> content_scenes{"*"};
  // Content files must lie inside the split file's folder (after resolving symlinks and ".."); true lifts it.
  bool allow_outside_paths = false;
};

// Reads the split file, then (when the content folder exists beside it) each content file in sorted scene
// order. The content path pattern is the split file's "content_scenes_path" key when present, else
// "{data_path}/content/{scene}.json.gz" with data_path = the split file's folder.
// Structural problems fail the load, naming the file, the episode index and the field: a missing split or
// content file (NotFound), truncated or corrupt gzip, JSON that does not parse, a missing required field or
// one of the wrong type (ParseError), category maps that differ between files or whose key sets differ,
// a goals_by_category key found in two files, a content file outside the split file's folder (PathInside).
// Required episode fields: episode_id (string), scene_id, start_position [3], start_rotation [4],
// object_category. Every other field is optional and gets habitat's default.
// Per-episode semantic problems (no goals for the category, bad rotation) do NOT fail the load: see
// ValidateEpisode in episode.h.
Result<Dataset> LoadDataset(const std::string& split_file);
Result<Dataset> LoadDataset(const std::string& split_file, const LoadOptions& options);

// Parses one file's JSON text into `dataset` (appending episodes and goals), as LoadDataset does for each
// file. `path` is used in messages and stored in DatasetFile::path.
Status ParseDatasetFile(const std::string& json_text, const std::string& path, const std::string& content_name,
                        Dataset* dataset);

// Writes the split file and content/<scene>.json.gz files (gzip when the name ends in ".gz") in habitat's key
// order and Python json.dumps style; gzip output is deterministic (header mtime 0), so a dataset loaded from
// files we wrote is saved again byte-for-byte. The content path follows dataset.content_scenes_path when set.
// With dataset.files empty the layout is derived first (see AssignContentLayout). Errors: a layout that does
// not cover the episodes, a goals key no content file can hold, a non-finite number (names the field).
Status SaveDataset(const Dataset& dataset, const std::string& split_file);

// The JSON text of one file of `dataset` (files[file_index]), as SaveDataset writes it.
Result<std::string> DatasetFileJson(const Dataset& dataset, size_t file_index);

// Derives habitat's layout for a dataset built in memory: an empty split file holding the category maps, and
// one content file per SceneName(scene_id), sorted by name, holding that scene's episodes and the
// goals_by_category keys that start with "<basename(scene_id)>_" of one of them. Episodes are stably
// reordered into that order (the order LoadDataset will return) and index_in_file / file_index are set.
// Fails when a goals key matches no episode's scene.
Status AssignContentLayout(Dataset* dataset);

}  // namespace bn
