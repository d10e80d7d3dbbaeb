#pragma once
// A dataset's scene record, `<split>.scenes.yaml` beside the split file: how each scene of the split was
// loaded when its episodes were made (up axis, unit scale, semantics source, scene edits), so that every later
// load of the scene sees the same geometry and objects. `batchnav gen-episodes` writes it, `batchnav eval`
// applies it. The Habitat-readable parts are also written in Habitat's own forms beside the scene (a
// `<stem>.stage_config.json` with up/front/scale; the semantic files under the names Habitat looks for).
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/scene/scene_loader.h"

namespace bn {

struct SceneRecord {
  std::string scene_id;                 // as stored in the episodes
  std::string source;                   // the scene file the episodes were made from (informational)
  std::string semantics;                // SemanticsFormatName of what was loaded
  std::string semantics_source;         // the semantics file(s) given or detected (informational)
  std::string up_source, scale_source;  // SceneLoadReport's (informational)
  // What gen-episodes wrote or linked for this scene, relative to the dataset root: a later run may replace these.
  std::vector<std::string> files;
  // Applied when the scene is loaded: up_axis, scale, remove, non_walkable. semantics_path stays empty (the
  // semantics are found beside the scene).
  SceneLoadOptions options;
};

// "<dir>/<split>.json.gz" -> "<dir>/<split>.scenes.yaml".
std::string SceneRecordPathFor(const std::string& split_file);

// Deterministic text (the same records give the same bytes).
std::string SceneRecordsToYaml(const std::vector<SceneRecord>& records);
Status WriteSceneRecords(const std::string& path, const std::vector<SceneRecord>& records);
// A missing file is an empty list. Unknown keys, wrong types and a bad up axis are errors naming file:line.
Result<std::vector<SceneRecord>> ReadSceneRecords(const std::string& path);

}  // namespace bn
