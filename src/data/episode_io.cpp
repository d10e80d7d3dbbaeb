#include "src/data/episode_io.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "src/core/json_depth.h"
#include "src/data/gzip.h"
#include "src/data/json_writer.h"

namespace bn {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;  // ordered: unknown keys are written back in file order

namespace {

const char kDefaultContentPattern[] = "{data_path}/content/{scene}.json.gz";
const char kSceneAnnotationKey[] = "category_to_scene_annotation_category_id";
const char kMp3dKey[] = "category_to_mp3d_category_id";
const char kTaskKey[] = "category_to_task_category_id";

// ---------------------------------------------------------------------------------------------------------
// Reading

void WriteJsonValue(JsonWriter& w, const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: w.Null(); break;
    case Json::value_t::boolean: w.Bool(j.get<bool>()); break;
    case Json::value_t::number_integer: w.Int(j.get<int64_t>()); break;
    case Json::value_t::number_unsigned: w.UInt(j.get<uint64_t>()); break;
    case Json::value_t::number_float: w.Double(j.get<double>()); break;
    case Json::value_t::string: w.String(j.get_ref<const std::string&>()); break;
    case Json::value_t::array:
      w.BeginArray();
      for (const auto& e : j) WriteJsonValue(w, e);
      w.EndArray();
      break;
    case Json::value_t::object:
      w.BeginObject();
      for (const auto& [k, v] : j.items()) {
        w.Key(k);
        WriteJsonValue(w, v);
      }
      w.EndObject();
      break;
    default: w.Null(); break;  // binary / discarded values cannot come out of the text parser
  }
}

RawJson ToRaw(const Json& j) {
  JsonWriter w;
  WriteJsonValue(w, j);
  return {w.Take()};
}

// Where in which file a value sits, for messages: "<file>: <where>: field 'x' <what>".
struct Ctx {
  const std::string& file;
  std::string where;

  Status Error(const std::string& key, const std::string& what) const {
    std::string msg = file + ": ";
    if (!where.empty()) msg += where + ": ";
    if (!key.empty()) msg += "field '" + key + "' ";
    return ParseError(msg + what);
  }
  Ctx Sub(const std::string& more) const { return {file, where.empty() ? more : where + "." + more}; }
};

const Json* Member(const Json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

JsonFields Extras(const Json& obj, std::initializer_list<const char*> known) {
  JsonFields out;
  for (const auto& [k, v] : obj.items()) {
    bool is_known = false;
    for (const char* kk : known) is_known |= k == kk;
    if (!is_known) out.emplace_back(k, ToRaw(v));
  }
  return out;
}

template <size_t N>
Status GetNumbers(const Json& obj, const char* key, const Ctx& c, std::array<double, N>* out) {
  const Json* v = Member(obj, key);
  if (!v) return c.Error(key, "is missing (required)");
  if (!v->is_array() || v->size() != N) {
    return c.Error(key, "must be an array of " + std::to_string(N) + " numbers");
  }
  for (size_t i = 0; i < N; ++i) {
    if (!(*v)[i].is_number()) return c.Error(key, "must be an array of " + std::to_string(N) + " numbers");
    (*out)[i] = (*v)[i].get<double>();
  }
  return Status::Ok();
}

Status GetRequiredString(const Json& obj, const char* key, const Ctx& c, std::string* out) {
  const Json* v = Member(obj, key);
  if (!v) return c.Error(key, "is missing (required)");
  if (!v->is_string()) return c.Error(key, "must be a string");
  *out = v->get<std::string>();
  return Status::Ok();
}

// null or absent -> nullopt.
Status GetOptionalDouble(const Json& obj, const char* key, const Ctx& c, std::optional<double>* out) {
  const Json* v = Member(obj, key);
  if (!v || v->is_null()) return Status::Ok();
  if (!v->is_number()) return c.Error(key, "must be a number or null");
  *out = v->get<double>();
  return Status::Ok();
}

// A JSON integer that fits int64 (the parser keeps 2^63..2^64-1 as unsigned, which get<int64_t> would wrap).
bool FitsInt64(const Json& v) {
  return v.is_number_integer() && !(v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX));
}

Status GetOptionalInt(const Json& obj, const char* key, const Ctx& c, std::optional<int64_t>* out) {
  const Json* v = Member(obj, key);
  if (!v || v->is_null()) return Status::Ok();
  if (!v->is_number_integer()) return c.Error(key, "must be an integer or null");
  if (!FitsInt64(*v)) return c.Error(key, "= " + v->dump() + " does not fit a 64-bit integer");
  *out = v->get<int64_t>();
  return Status::Ok();
}

RawJson GetRaw(const Json& obj, const char* key) {
  const Json* v = Member(obj, key);
  return v ? ToRaw(*v) : RawJson{};
}

Status ParseViewPoint(const Json& j, const Ctx& c, ViewPoint* vp) {
  if (!j.is_object()) return c.Error("", "must be an object");
  const Json* state = Member(j, "agent_state");
  if (!state) return c.Error("agent_state", "is missing (required)");
  if (!state->is_object()) return c.Error("agent_state", "must be an object");
  const Ctx sc = c.Sub("agent_state");
  BN_RETURN_IF_ERROR(GetNumbers(*state, "position", sc, &vp->position));
  BN_RETURN_IF_ERROR(GetNumbers(*state, "rotation", sc, &vp->rotation));
  vp->agent_state_extra = Extras(*state, {"position", "rotation"});
  BN_RETURN_IF_ERROR(GetOptionalDouble(j, "iou", c, &vp->iou));
  vp->extra = Extras(j, {"agent_state", "iou"});
  return Status::Ok();
}

Status ParseGoal(const Json& j, const Ctx& c, ObjectGoal* g) {
  if (!j.is_object()) return c.Error("", "must be an object");
  BN_RETURN_IF_ERROR(GetNumbers(j, "position", c, &g->position));
  BN_RETURN_IF_ERROR(GetOptionalDouble(j, "radius", c, &g->radius));
  const Json* id = Member(j, "object_id");
  if (!id) return c.Error("object_id", "is missing (required)");
  if (!id->is_number_integer()) return c.Error("object_id", "must be an integer");
  if (!FitsInt64(*id)) return c.Error("object_id", "= " + id->dump() + " does not fit a 64-bit integer");
  g->object_id = id->get<int64_t>();
  if (const Json* name = Member(j, "object_name"); name && !name->is_null()) {
    if (!name->is_string()) return c.Error("object_name", "must be a string or null");
    g->object_name = name->get<std::string>();
  }
  g->object_name_id = GetRaw(j, "object_name_id");
  BN_RETURN_IF_ERROR(GetRequiredString(j, "object_category", c, &g->object_category));
  g->room_id = GetRaw(j, "room_id");
  g->room_name = GetRaw(j, "room_name");
  const Json* vps = Member(j, "view_points");
  if (!vps) return c.Error("view_points", "is missing (required)");
  if (!vps->is_array()) return c.Error("view_points", "must be an array");
  g->view_points.resize(vps->size());
  for (size_t i = 0; i < vps->size(); ++i) {
    BN_RETURN_IF_ERROR(ParseViewPoint((*vps)[i], c.Sub("view_points[" + std::to_string(i) + "]"), &g->view_points[i]));
  }
  g->extra = Extras(j, {"position", "radius", "object_id", "object_name", "object_name_id", "object_category",
                        "room_id", "room_name", "view_points"});
  return Status::Ok();
}

Status ParseGoalList(const Json& j, const Ctx& c, std::vector<ObjectGoal>* goals) {
  if (!j.is_array()) return c.Error("", "must be an array of goals");
  goals->resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    Ctx gc{c.file, c.where + "[" + std::to_string(i) + "]"};
    BN_RETURN_IF_ERROR(ParseGoal(j[i], gc, &(*goals)[i]));
  }
  return Status::Ok();
}

Status ParseEpisode(const Json& j, const Ctx& c, Episode* ep) {
  if (!j.is_object()) return c.Error("", "must be an object");
  BN_RETURN_IF_ERROR(GetRequiredString(j, "episode_id", c, &ep->episode_id));
  // From here on messages also name the stored id.
  const Ctx ec{c.file, c.where + " (episode_id \"" + ep->episode_id + "\")"};
  BN_RETURN_IF_ERROR(GetRequiredString(j, "scene_id", ec, &ep->scene_id));
  if (const Json* v = Member(j, "scene_dataset_config")) {
    if (!v->is_string()) return ec.Error("scene_dataset_config", "must be a string");
    ep->scene_dataset_config = v->get<std::string>();
  }
  if (const Json* v = Member(j, "additional_obj_config_paths")) {
    if (!v->is_array()) return ec.Error("additional_obj_config_paths", "must be an array of strings");
    for (const auto& p : *v) {
      if (!p.is_string()) return ec.Error("additional_obj_config_paths", "must be an array of strings");
      ep->additional_obj_config_paths.push_back(p.get<std::string>());
    }
  }
  BN_RETURN_IF_ERROR(GetNumbers(j, "start_position", ec, &ep->start_position));
  BN_RETURN_IF_ERROR(GetNumbers(j, "start_rotation", ec, &ep->start_rotation));
  ep->start_yaw_rad = YawFromQuaternion(ep->start_rotation);
  if (const Json* info = Member(j, "info"); info && !info->is_null()) {
    if (!info->is_object()) return ec.Error("info", "must be an object or null");
    const Ctx ic = ec.Sub("info");
    EpisodeInfo out;
    BN_RETURN_IF_ERROR(GetOptionalDouble(*info, "geodesic_distance", ic, &out.geodesic_distance_m));
    BN_RETURN_IF_ERROR(GetOptionalDouble(*info, "euclidean_distance", ic, &out.euclidean_distance_m));
    BN_RETURN_IF_ERROR(GetOptionalInt(*info, "closest_goal_object_id", ic, &out.closest_goal_object_id));
    out.extra = Extras(*info, {"geodesic_distance", "euclidean_distance", "closest_goal_object_id"});
    ep->info = std::move(out);
  }
  if (const Json* goals = Member(j, "goals"); goals && !goals->is_null()) {
    BN_RETURN_IF_ERROR(ParseGoalList(*goals, Ctx{c.file, ec.where + ".goals"}, &ep->goals));
  }
  if (const Json* v = Member(j, "start_room")) ep->start_room = ToRaw(*v);
  if (const Json* v = Member(j, "shortest_paths")) ep->shortest_paths = ToRaw(*v);
  BN_RETURN_IF_ERROR(GetRequiredString(j, "object_category", ec, &ep->object_category));
  ep->extra =
      Extras(j, {"episode_id", "scene_id", "scene_dataset_config", "additional_obj_config_paths", "start_position",
                 "start_rotation", "info", "goals", "start_room", "shortest_paths", "object_category"});
  return Status::Ok();
}

Status ParseCategoryMap(const Json& j, const std::string& key, const Ctx& c, CategoryMap* out) {
  if (!j.is_object()) return c.Error(key, "must be an object of name -> integer id");
  for (const auto& [name, id] : j.items()) {
    if (!id.is_number_integer()) return c.Error(key, "entry '" + name + "' must be an integer id");
    if (!FitsInt64(id)) return c.Error(key, "entry '" + name + "' = " + id.dump() + " does not fit a 64-bit integer");
    out->entries.emplace_back(name, id.get<int64_t>());
  }
  return Status::Ok();
}

std::set<std::string> KeySet(const CategoryMap& m) {
  std::set<std::string> s;
  for (const auto& [k, v] : m.entries) s.insert(k);
  return s;
}

std::string DirName(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";  // habitat's dirname would give "" and then "/content/..."
  return slash == 0 ? "/" : path.substr(0, slash);
}

// Python str.format for the two fields habitat uses.
std::string FormatPattern(std::string pattern, const std::string& data_path, const std::string& scene) {
  for (const auto& [field, value] :
       {std::pair<std::string, std::string>{"{data_path}", data_path}, {"{scene}", scene}}) {
    for (size_t pos = pattern.find(field); pos != std::string::npos; pos = pattern.find(field, pos + value.size())) {
      pattern.replace(pos, field.size(), value);
    }
  }
  return pattern;
}

// ---------------------------------------------------------------------------------------------------------
// Writing

void WriteExtras(JsonWriter& w, const JsonFields& extra) {
  for (const auto& [k, v] : extra) {
    w.Key(k);
    w.Raw(v.text);
  }
}

void WriteVec(JsonWriter& w, const double* v, size_t n) {
  w.BeginArray();
  for (size_t i = 0; i < n; ++i) w.Double(v[i]);
  w.EndArray();
}

void WriteOptionalDouble(JsonWriter& w, const std::optional<double>& v) {
  if (v) {
    w.Double(*v);
  } else {
    w.Null();
  }
}

// An absent RawJson (empty text) is written as null: habitat writes every attribute.
void WriteRaw(JsonWriter& w, const RawJson& v) { w.Raw(v.text.empty() ? "null" : v.text); }

void WriteGoal(JsonWriter& w, const ObjectGoal& g) {
  w.BeginObject();
  w.Key("position");
  WriteVec(w, g.position.data(), 3);
  w.Key("radius");
  WriteOptionalDouble(w, g.radius);
  w.Key("object_id");
  w.Int(g.object_id);
  w.Key("object_name");
  if (g.object_name) {
    w.String(*g.object_name);
  } else {
    w.Null();
  }
  w.Key("object_name_id");
  WriteRaw(w, g.object_name_id);
  w.Key("object_category");
  w.String(g.object_category);
  w.Key("room_id");
  WriteRaw(w, g.room_id);
  w.Key("room_name");
  WriteRaw(w, g.room_name);
  w.Key("view_points");
  w.BeginArray();
  for (const auto& vp : g.view_points) {
    w.BeginObject();
    w.Key("agent_state");
    w.BeginObject();
    w.Key("position");
    WriteVec(w, vp.position.data(), 3);
    w.Key("rotation");
    WriteVec(w, vp.rotation.data(), 4);
    WriteExtras(w, vp.agent_state_extra);
    w.EndObject();
    w.Key("iou");
    WriteOptionalDouble(w, vp.iou);
    WriteExtras(w, vp.extra);
    w.EndObject();
  }
  w.EndArray();
  WriteExtras(w, g.extra);
  w.EndObject();
}

void WriteGoalList(JsonWriter& w, const std::vector<ObjectGoal>& goals) {
  w.BeginArray();
  for (const auto& g : goals) WriteGoal(w, g);
  w.EndArray();
}

void WriteEpisode(JsonWriter& w, const Episode& ep) {
  w.BeginObject();
  w.Key("episode_id");
  w.String(ep.episode_id);
  w.Key("scene_id");
  w.String(ep.scene_id);
  w.Key("scene_dataset_config");
  w.String(ep.scene_dataset_config);
  w.Key("additional_obj_config_paths");
  w.BeginArray();
  for (const auto& p : ep.additional_obj_config_paths) w.String(p);
  w.EndArray();
  w.Key("start_position");
  WriteVec(w, ep.start_position.data(), 3);
  w.Key("start_rotation");
  WriteVec(w, ep.start_rotation.data(), 4);
  w.Key("info");
  if (ep.info) {
    w.BeginObject();
    if (ep.info->geodesic_distance_m) {
      w.Key("geodesic_distance");
      w.Double(*ep.info->geodesic_distance_m);
    }
    if (ep.info->euclidean_distance_m) {
      w.Key("euclidean_distance");
      w.Double(*ep.info->euclidean_distance_m);
    }
    if (ep.info->closest_goal_object_id) {
      w.Key("closest_goal_object_id");
      w.Int(*ep.info->closest_goal_object_id);
    }
    WriteExtras(w, ep.info->extra);
    w.EndObject();
  } else {
    w.Null();
  }
  w.Key("goals");
  WriteGoalList(w, ep.goals);
  w.Key("start_room");
  WriteRaw(w, ep.start_room);
  w.Key("shortest_paths");
  WriteRaw(w, ep.shortest_paths);
  w.Key("object_category");
  w.String(ep.object_category);
  WriteExtras(w, ep.extra);
  w.EndObject();
}

void WriteCategoryMap(JsonWriter& w, const CategoryMap& m) {
  w.BeginObject();
  for (const auto& [k, v] : m.entries) {
    w.Key(k);
    w.Int(v);
  }
  w.EndObject();
}

std::string ContentFilePath(const Dataset& ds, const std::string& split_file, const std::string& scene) {
  return FormatPattern(ds.content_scenes_path.value_or(kDefaultContentPattern), DirName(split_file), scene);
}

Status CheckLayout(const Dataset& ds) {
  if (ds.files.empty() || !ds.files[0].content_name.empty()) {
    return InvalidArgument("dataset layout: files[0] must be the split file (empty content_name)");
  }
  size_t next = 0;
  std::set<std::string> keys_placed;
  for (size_t i = 0; i < ds.files.size(); ++i) {
    const DatasetFile& f = ds.files[i];
    if (i > 0) {
      if (f.content_name.empty())
        return InvalidArgument("dataset layout: files[" + std::to_string(i) + "] has no content_name");
      // LoadDataset reads content files in sorted order; any other order would not load back the same.
      if (i > 1 && !(ds.files[i - 1].content_name < f.content_name)) {
        return InvalidArgument("dataset layout: content files must be in strictly increasing name order ('" +
                               ds.files[i - 1].content_name + "' before '" + f.content_name + "')");
      }
    }
    if (f.first_episode != next) {
      return InvalidArgument("dataset layout: files[" + std::to_string(i) + "] starts at episode " +
                             std::to_string(f.first_episode) + ", expected " + std::to_string(next));
    }
    next += f.num_episodes;
    if (!f.has_goals_by_category && !f.goal_keys.empty()) {
      return InvalidArgument("dataset layout: files[" + std::to_string(i) +
                             "] lists goal keys but has_goals_by_category is false");
    }
    for (const auto& k : f.goal_keys) {
      if (!ds.goals_by_category.count(k)) {
        return InvalidArgument("dataset layout: goals key '" + k + "' is not in goals_by_category");
      }
      if (!keys_placed.insert(k).second) {
        return InvalidArgument("dataset layout: goals key '" + k + "' is listed by two files");
      }
    }
  }
  if (next != ds.episodes.size()) {
    return InvalidArgument("dataset layout: the files hold " + std::to_string(next) + " episodes, the dataset has " +
                           std::to_string(ds.episodes.size()) + " (clear Dataset::files to derive the layout)");
  }
  return Status::Ok();
}

}  // namespace

// -------------------------------------------------------------------------------------------------------------

Status ParseDatasetFile(const std::string& json_text, const std::string& path, const std::string& content_name,
                        Dataset* ds) {
  // Unknown fields are kept by walking them recursively (ToRaw): bound the nesting before parsing.
  BN_RETURN_IF_ERROR(CheckJsonNesting(json_text, path));
  Json root;
  try {
    root = Json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    return ParseError(path + ": JSON does not parse: " + e.what());
  }
  const Ctx c{path, ""};
  if (!root.is_object()) return c.Error("", "the top level must be a JSON object");

  DatasetFile file;
  file.content_name = content_name;
  file.path = path;
  file.first_episode = ds->episodes.size();

  // Category maps: the first file that has them sets them; later files must agree (habitat would silently
  // take the last one, which would change the ObjectGoal ids mid-dataset).
  const Json* task = Member(root, kTaskKey);
  const Json* annotation = Member(root, kSceneAnnotationKey);
  const Json* mp3d = Member(root, kMp3dKey);
  if (annotation && mp3d) return c.Error(kMp3dKey, std::string("cannot appear together with ") + kSceneAnnotationKey);
  const Json* scene_map = annotation ? annotation : mp3d;
  if (task || scene_map) {
    if (!task)
      return c.Error(kTaskKey,
                     std::string("is missing while ") + (annotation ? kSceneAnnotationKey : kMp3dKey) + " is present");
    if (!scene_map) return c.Error(kSceneAnnotationKey, std::string("is missing while ") + kTaskKey + " is present");
    CategoryMap task_map, scene_ids;
    BN_RETURN_IF_ERROR(ParseCategoryMap(*task, kTaskKey, c, &task_map));
    const std::string scene_key = annotation ? kSceneAnnotationKey : kMp3dKey;
    BN_RETURN_IF_ERROR(ParseCategoryMap(*scene_map, scene_key, c, &scene_ids));
    if (KeySet(task_map) != KeySet(scene_ids)) {
      return c.Error(scene_key, std::string("must have the same category names as ") + kTaskKey);
    }
    const DatasetFile* first_with_maps = nullptr;
    for (const auto& f : ds->files) {
      if (f.has_category_maps) {
        first_with_maps = &f;
        break;
      }
    }
    if (first_with_maps) {
      if (!(task_map == ds->category_to_task_category_id) ||
          !(scene_ids == ds->category_to_scene_annotation_category_id) || (mp3d != nullptr) != ds->mp3d_category_key) {
        return c.Error("", "category maps differ from those in " + first_with_maps->path);
      }
    } else {
      ds->category_to_task_category_id = std::move(task_map);
      ds->category_to_scene_annotation_category_id = std::move(scene_ids);
      ds->mp3d_category_key = mp3d != nullptr;
    }
    file.has_category_maps = true;
  } else {
    file.has_category_maps = false;
  }

  const Json* csp = Member(root, "content_scenes_path");
  if (csp && content_name.empty()) {
    if (!csp->is_string()) return c.Error("content_scenes_path", "must be a string");
    const std::string pattern = csp->get<std::string>();
    if (pattern.find("{scene}") == std::string::npos) return c.Error("content_scenes_path", "must contain {scene}");
    ds->content_scenes_path = pattern;
  }

  if (const Json* gbc = Member(root, "goals_by_category")) {
    if (!gbc->is_object()) return c.Error("goals_by_category", "must be an object of key -> goal list");
    file.has_goals_by_category = true;
    for (const auto& [key, list] : gbc->items()) {
      if (ds->goals_by_category.count(key)) {
        std::string other = "an earlier file";
        for (const auto& f : ds->files) {
          if (std::find(f.goal_keys.begin(), f.goal_keys.end(), key) != f.goal_keys.end()) other = f.path;
        }
        return c.Error("goals_by_category", "key '" + key + "' is also in " + other);
      }
      std::vector<ObjectGoal> goals;
      BN_RETURN_IF_ERROR(ParseGoalList(list, Ctx{path, "goals_by_category['" + key + "']"}, &goals));
      ds->goals_by_category.emplace(key, std::move(goals));
      file.goal_keys.push_back(key);
    }
  }

  const Json* episodes = Member(root, "episodes");
  if (!episodes) return c.Error("episodes", "is missing (required)");
  if (!episodes->is_array()) return c.Error("episodes", "must be an array");
  const int32_t file_index = static_cast<int32_t>(ds->files.size());
  for (size_t i = 0; i < episodes->size(); ++i) {
    Episode ep;
    ep.index_in_file = static_cast<int64_t>(i);
    ep.file_index = file_index;
    BN_RETURN_IF_ERROR(ParseEpisode((*episodes)[i], Ctx{path, "episodes[" + std::to_string(i) + "]"}, &ep));
    ds->episodes.push_back(std::move(ep));
  }
  file.num_episodes = episodes->size();

  // habitat's dedup_goals: a file without goals_by_category takes each key's goals from the first episode
  // that has them. They go into the lookup table only; the file keeps its inline goals.
  if (!file.has_goals_by_category) {
    for (size_t i = file.first_episode; i < ds->episodes.size(); ++i) {
      const Episode& ep = ds->episodes[i];
      if (!ep.goals.empty()) ds->goals_by_category.emplace(GoalsKey(ep), ep.goals);
    }
  }

  file.extra = Extras(root, {"episodes", "goals_by_category", kTaskKey, kSceneAnnotationKey, kMp3dKey});
  if (content_name.empty() && csp) {
    file.extra.erase(std::remove_if(file.extra.begin(), file.extra.end(),
                                    [](const auto& kv) { return kv.first == "content_scenes_path"; }),
                     file.extra.end());
  }
  ds->files.push_back(std::move(file));
  return Status::Ok();
}

Result<Dataset> LoadDataset(const std::string& split_file) { return LoadDataset(split_file, LoadOptions{}); }

Result<Dataset> LoadDataset(const std::string& split_file, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(split_file, ec)) return NotFound(split_file + ": episode split file not found");
  Dataset ds;
  BN_ASSIGN_OR_RETURN(std::string text, ReadMaybeGzipFile(split_file));
  BN_RETURN_IF_ERROR(ParseDatasetFile(text, split_file, "", &ds));

  const std::string pattern = ds.content_scenes_path.value_or(kDefaultContentPattern);
  const size_t brace = pattern.find("{scene}");
  const std::string data_path = DirName(split_file);
  const std::string content_dir = FormatPattern(pattern.substr(0, brace), data_path, "");
  const std::string suffix = pattern.substr(brace + 7);
  const std::string outside =
      OutsidePathProblem(split_file + ": the content folder of content_scenes_path '" + pattern + "'", content_dir,
                         data_path, options.allow_outside_paths);
  if (!outside.empty()) return InvalidArgument(outside);
  if (!fs::is_directory(content_dir, ec)) return ds;

  std::vector<std::string> scenes;
  const bool all =
      std::find(options.content_scenes.begin(), options.content_scenes.end(), "*") != options.content_scenes.end();
  if (all) {
    for (const auto& entry : fs::directory_iterator(content_dir, ec)) {
      if (!entry.is_regular_file()) continue;
      const std::string name = entry.path().filename().string();
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        scenes.push_back(name.substr(0, name.size() - suffix.size()));
      }
    }
    if (ec) return IoError(content_dir + ": cannot list: " + ec.message());
    std::sort(scenes.begin(), scenes.end());
  } else {
    scenes = options.content_scenes;
  }
  for (const auto& scene : scenes) {
    const std::string path = FormatPattern(pattern, data_path, scene);
    const std::string outside = OutsidePathProblem(
        split_file + ": content file of scene '" + scene + "' (content_scenes_path '" + pattern + "')", path, data_path,
        options.allow_outside_paths);
    if (!outside.empty()) return InvalidArgument(outside);
    BN_ASSIGN_OR_RETURN(std::string content, ReadMaybeGzipFile(path));
    BN_RETURN_IF_ERROR(ParseDatasetFile(content, path, scene, &ds));
  }
  return ds;
}

Result<std::string> DatasetFileJson(const Dataset& ds, size_t file_index) {
  if (file_index >= ds.files.size()) return InvalidArgument("DatasetFileJson: no file " + std::to_string(file_index));
  const DatasetFile& f = ds.files[file_index];
  if (f.first_episode + f.num_episodes > ds.episodes.size()) {
    return InvalidArgument("DatasetFileJson: file " + std::to_string(file_index) + " covers episodes past the end");
  }
  JsonWriter w;
  w.BeginObject();
  if (f.has_goals_by_category) {
    w.Key("goals_by_category");
    w.BeginObject();
    for (const auto& key : f.goal_keys) {
      auto it = ds.goals_by_category.find(key);
      if (it == ds.goals_by_category.end())
        return InvalidArgument("goals key '" + key + "' is not in goals_by_category");
      w.Key(key);
      WriteGoalList(w, it->second);
    }
    w.EndObject();
  }
  w.Key("episodes");
  w.BeginArray();
  for (size_t i = f.first_episode; i < f.first_episode + f.num_episodes; ++i) WriteEpisode(w, ds.episodes[i]);
  w.EndArray();
  if (f.has_category_maps) {
    w.Key(kTaskKey);
    WriteCategoryMap(w, ds.category_to_task_category_id);
    w.Key(ds.mp3d_category_key ? kMp3dKey : kSceneAnnotationKey);
    WriteCategoryMap(w, ds.category_to_scene_annotation_category_id);
  }
  if (f.content_name.empty() && ds.content_scenes_path) {
    w.Key("content_scenes_path");
    w.String(*ds.content_scenes_path);
  }
  WriteExtras(w, f.extra);
  w.EndObject();
  if (!w.status().ok()) {
    const std::string name = f.content_name.empty() ? "split file" : "content file '" + f.content_name + "'";
    return w.status().With(name);
  }
  return w.Take();
}

Status AssignContentLayout(Dataset* ds) {
  std::map<std::string, std::vector<size_t>> by_scene;   // content name -> episode indices, in order
  std::map<std::string, std::string> basename_to_scene;  // basename(scene_id) -> content name
  for (size_t i = 0; i < ds->episodes.size(); ++i) {
    const Episode& ep = ds->episodes[i];
    const std::string name = SceneName(ep.scene_id);
    if (name.empty())
      return InvalidArgument("episode " + std::to_string(i) + " (episode_id \"" + ep.episode_id +
                             "\") has an empty scene name in scene_id '" + ep.scene_id + "'");
    by_scene[name].push_back(i);
    const std::string key = GoalsKey(ep);
    basename_to_scene[key.substr(0, key.size() - ep.object_category.size() - 1)] = name;
  }
  std::map<std::string, std::vector<std::string>> keys_by_scene;
  for (const auto& [key, goals] : ds->goals_by_category) {
    std::string best_base, scene;
    for (const auto& [base, name] : basename_to_scene) {
      if (key.size() > base.size() + 1 && key.compare(0, base.size() + 1, base + "_") == 0 &&
          base.size() > best_base.size()) {
        best_base = base;
        scene = name;
      }
    }
    if (scene.empty()) {
      return InvalidArgument("goals_by_category key '" + key +
                             "' matches no episode's scene (expected '<basename(scene_id)>_<category>')");
    }
    keys_by_scene[scene].push_back(key);
  }

  std::vector<Episode> episodes;
  episodes.reserve(ds->episodes.size());
  std::vector<DatasetFile> files(1);
  files[0].has_category_maps = true;
  for (auto& [name, indices] : by_scene) {
    DatasetFile f;
    f.content_name = name;
    f.first_episode = episodes.size();
    f.num_episodes = indices.size();
    f.has_goals_by_category = true;
    f.goal_keys = keys_by_scene[name];
    f.has_category_maps = true;
    for (size_t k = 0; k < indices.size(); ++k) {
      Episode ep = std::move(ds->episodes[indices[k]]);
      ep.index_in_file = static_cast<int64_t>(k);
      ep.file_index = static_cast<int32_t>(files.size());
      episodes.push_back(std::move(ep));
    }
    files.push_back(std::move(f));
  }
  ds->episodes = std::move(episodes);
  ds->files = std::move(files);
  return Status::Ok();
}

Status SaveDataset(const Dataset& dataset, const std::string& split_file) {
  Dataset derived;
  const Dataset* ds = &dataset;
  if (dataset.files.empty()) {
    derived = dataset;
    BN_RETURN_IF_ERROR(AssignContentLayout(&derived));
    ds = &derived;
  }
  BN_RETURN_IF_ERROR(CheckLayout(*ds).With(split_file));

  // A content file left over from another dataset would be loaded with this one.
  std::set<std::string> ours;
  for (size_t i = 1; i < ds->files.size(); ++i)
    ours.insert(fs::path(ContentFilePath(*ds, split_file, ds->files[i].content_name)).filename().string());
  const std::string pattern = ds->content_scenes_path.value_or(kDefaultContentPattern);
  const std::string content_dir = FormatPattern(pattern.substr(0, pattern.find("{scene}")), DirName(split_file), "");
  const std::string suffix = pattern.substr(pattern.find("{scene}") + 7);
  std::error_code ec;
  if (fs::is_directory(content_dir, ec)) {
    for (const auto& entry : fs::directory_iterator(content_dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 && !ours.count(name)) {
        return InvalidArgument(
            split_file + ": the content folder already holds " + entry.path().string() +
            ", which is not part of this dataset (it would be loaded with it); remove it or save elsewhere");
      }
    }
  }

  for (size_t i = 0; i < ds->files.size(); ++i) {
    const std::string path = i == 0 ? split_file : ContentFilePath(*ds, split_file, ds->files[i].content_name);
    auto json = DatasetFileJson(*ds, i);
    if (!json.ok()) return json.status().With(path);
    BN_RETURN_IF_ERROR(WriteMaybeGzipFile(path, *json));
  }
  return Status::Ok();
}

}  // namespace bn
