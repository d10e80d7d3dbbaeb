#include "src/data/episode.h"

#include <cmath>
#include <cstdint>
#include <filesystem>

#include "src/core/config_keys.h"

namespace bn {

namespace {

std::string Basename(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Rotates v by the unit quaternion q = [x, y, z, w]: v + 2w (u x v) + 2 u x (u x v).
std::array<double, 3> Rotate(const Quatd& q, const std::array<double, 3>& v) {
  const double ux = q[0], uy = q[1], uz = q[2], w = q[3];
  const double tx = 2 * (uy * v[2] - uz * v[1]);
  const double ty = 2 * (uz * v[0] - ux * v[2]);
  const double tz = 2 * (ux * v[1] - uy * v[0]);
  return {v[0] + w * tx + (uy * tz - uz * ty), v[1] + w * ty + (uz * tx - ux * tz),
          v[2] + w * tz + (ux * ty - uy * tx)};
}

constexpr double kUnitTolerance = 1e-3;

}  // namespace

const int64_t* CategoryMap::Find(const std::string& name) const {
  for (const auto& [key, id] : entries) {
    if (key == name) return &id;
  }
  return nullptr;
}

std::string GoalsKey(const Episode& episode) { return Basename(episode.scene_id) + "_" + episode.object_category; }

std::string SceneName(const std::string& scene_id) {
  std::string base = Basename(scene_id);
  const size_t dot = base.find('.');
  return dot == std::string::npos ? base : base.substr(0, dot);
}

const std::vector<ObjectGoal>* EpisodeGoals(const Dataset& dataset, const Episode& episode) {
  auto it = dataset.goals_by_category.find(GoalsKey(episode));
  return it == dataset.goals_by_category.end() ? nullptr : &it->second;
}

std::vector<Vec3f> ViewPointPositions(const std::vector<ObjectGoal>& goals) {
  std::vector<Vec3f> out;
  size_t n = 0;
  for (const auto& g : goals) n += g.view_points.size();
  out.reserve(n);
  for (const auto& g : goals) {
    for (const auto& vp : g.view_points) out.push_back(ToVec3f(vp.position));
  }
  return out;
}

std::vector<Vec3f> EpisodeViewPointPositions(const Dataset& dataset, const Episode& episode) {
  const auto* goals = EpisodeGoals(dataset, episode);
  return goals ? ViewPointPositions(*goals) : std::vector<Vec3f>{};
}

double YawFromQuaternion(const Quatd& q) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 0)) return 0;
  const Quatd u{q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
  const auto f = Rotate(u, {0, 0, -1});
  return std::atan2(-f[0], -f[2]);
}

Quatd QuaternionFromYaw(double yaw_rad) { return {0, std::sin(yaw_rad / 2), 0, std::cos(yaw_rad / 2)}; }

std::string EpisodeLabel(const Dataset& dataset, size_t episode_index) {
  const Episode& ep = dataset.episodes[episode_index];
  std::string file = "<memory>";
  if (ep.file_index >= 0 && static_cast<size_t>(ep.file_index) < dataset.files.size()) {
    const auto& f = dataset.files[static_cast<size_t>(ep.file_index)];
    file = !f.path.empty() ? f.path : f.content_name.empty() ? "<split file>" : "content/" + f.content_name;
  }
  return file + ": episodes[" + std::to_string(ep.index_in_file) + "] (episode_id \"" + ep.episode_id + "\")";
}

std::string ValidateEpisode(const Dataset& dataset, size_t episode_index) {
  const Episode& ep = dataset.episodes[episode_index];
  auto fail = [&](const std::string& why) { return EpisodeLabel(dataset, episode_index) + ": " + why; };
  const int64_t* category_id = dataset.category_to_task_category_id.Find(ep.object_category);
  if (!category_id) {
    return fail("object_category '" + ep.object_category + "' is not in category_to_task_category_id");
  }
  // The simulator keeps ids as int32: a larger one would wrap silently.
  if (*category_id < 0 || *category_id > INT32_MAX) {
    return fail("category_to_task_category_id['" + ep.object_category + "'] = " + std::to_string(*category_id) +
                " is outside [0, 2147483647]");
  }
  const auto* goals = EpisodeGoals(dataset, ep);
  if (!goals) return fail("no goals for key '" + GoalsKey(ep) + "' in goals_by_category");
  if (goals->empty()) return fail("goals_by_category['" + GoalsKey(ep) + "'] is empty");
  for (size_t g = 0; g < goals->size(); ++g) {
    const int64_t id = (*goals)[g].object_id;
    if (id < 0 || id > INT32_MAX) {
      return fail("goals_by_category['" + GoalsKey(ep) + "'][" + std::to_string(g) +
                  "].object_id = " + std::to_string(id) + " is outside [0, 2147483647]");
    }
  }
  size_t view_points = 0;
  for (const auto& g : *goals) view_points += g.view_points.size();
  if (view_points == 0) return fail("the goals of '" + GoalsKey(ep) + "' have no view points");
  for (double c : ep.start_position) {
    if (!std::isfinite(c)) return fail("start_position is not finite");
  }
  const Quatd& q = ep.start_rotation;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::fabs(norm - 1) <= kUnitTolerance)) {
    return fail("start_rotation is not a unit quaternion (norm " + std::to_string(norm) + ")");
  }
  const Quatd u{q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
  const auto up = Rotate(u, {0, 1, 0});
  if (!(std::fabs(up[0]) <= kUnitTolerance && std::fabs(up[2]) <= kUnitTolerance && up[1] > 0)) {
    return fail("start_rotation is not a pure rotation about +y (the agent would start tilted)");
  }
  return "";
}

std::vector<std::string> ValidateEpisodes(const Dataset& dataset) {
  std::vector<std::string> out(dataset.episodes.size());
  for (size_t i = 0; i < dataset.episodes.size(); ++i) out[i] = ValidateEpisode(dataset, i);
  return out;
}

Status ValidateDataset(const Dataset& dataset) {
  for (size_t i = 0; i < dataset.episodes.size(); ++i) {
    std::string why = ValidateEpisode(dataset, i);
    if (!why.empty()) return InvalidArgument(why);
  }
  return Status::Ok();
}

std::string ResolveScenePath(const std::string& scene_id, const std::string& scenes_dir) {
  static const std::string kPrefix = "data/scene_datasets/";
  std::string rel = scene_id.compare(0, kPrefix.size(), kPrefix) == 0 ? scene_id.substr(kPrefix.size()) : scene_id;
  if (scenes_dir.empty() || (!rel.empty() && rel[0] == '/')) return rel;
  return scenes_dir.back() == '/' ? scenes_dir + rel : scenes_dir + "/" + rel;
}

bool PathInside(const std::string& path, const std::string& root) {
  namespace fs = std::filesystem;
  std::error_code ec;
  auto resolved = [&](const std::string& p) {
    const fs::path abs = fs::absolute(p.empty() ? fs::path(".") : fs::path(p), ec);
    return fs::weakly_canonical(abs, ec);
  };
  const fs::path file = resolved(path), folder = resolved(root);
  if (file.empty() || folder.empty()) return false;
  const fs::path rel = file.lexically_relative(folder);
  return !rel.empty() && *rel.begin() != "..";
}

std::string OutsidePathProblem(const std::string& what, const std::string& path, const std::string& root,
                               bool allow_outside) {
  if (allow_outside || PathInside(path, root)) return "";
  return what + " resolves to " + path + ", outside " + (root.empty() ? std::string("the working folder") : root) +
         " (set dataset.allow_outside_paths: true to read files outside the dataset's folders)";
}

DatasetPaths LayoutPaths(const std::string& root, const std::string& split) {
  std::string r = root;
  while (r.size() > 1 && r.back() == '/') r.pop_back();
  return {r + "/episodes/" + split + "/" + split + ".json.gz", r + "/scenes"};
}

std::string LayoutSceneId(const std::string& scene_name) { return scene_name + "/" + scene_name + ".glb"; }

const KeyTable<DatasetConfig>& DatasetConfigKeys() {
  static const KeyTable<DatasetConfig> keys =
      KeyTable<DatasetConfig>("DatasetConfig")
          .Text("dataset.path", &DatasetConfig::path,
                "our layout's root: scenes/<id>/<id>.glb and episodes/<split>/<split>.json.gz (relative paths are "
                "relative to the working folder)")
          .Text("dataset.split", &DatasetConfig::split,
                "split name: episodes/<split>/<split>.json.gz; replaces {split} in dataset.episodes")
          .Text("dataset.scenes_dir", &DatasetConfig::scenes_dir,
                "habitat scenes folder that scene_id is joined onto (a leading data/scene_datasets/ is stripped); "
                "empty: <dataset.path>/scenes, or scene_id as is when dataset.episodes is set")
          .Text("dataset.episodes", &DatasetConfig::episodes,
                "split file of a habitat install, e.g. data/datasets/objectnav/hm3d/v1/{split}/{split}.json.gz; "
                "empty: use dataset.path")
          .Number("dataset.episodes_per_scene", &DatasetConfig::episodes_per_scene, ConfigRange::Closed(0, 1000000000),
                  "only the first N episodes of each scene, in file order (the paper's reduced splits: 10 per HM3D "
                  "scene); --episodes then takes the first of those; 0 = all")
          .Flag("dataset.allow_outside_paths", &DatasetConfig::allow_outside_paths,
                "read scene and content files whose paths (scene_id, content_scenes_path) resolve outside the "
                "dataset's folders; off: such an episode is an error row, such a content file a load error")
          .Text("dataset.cache_dir", &DatasetConfig::cache_dir,
                "folder for derived files batchnav keeps between runs (navmeshes it builds, under navmesh/); empty: "
                "$XDG_CACHE_HOME/batchnav or ~/.cache/batchnav. Nothing is ever written beside a scene")
          .OneOf("dataset.preset", &DatasetConfig::preset, {"", "hm3d_v1", "hm3d_v2", "mp3d"},
                 "agent, sensor, success and navmesh settings of a Habitat ObjectNav benchmark "
                 "(configs/datasets/<preset>.yaml), applied like a first base: the config file and --set still win")
          .Require([](const ConfigValues& c) -> std::string {
            if (c.get<std::string>("dataset.split").empty()) {
              return "dataset.split (" + c.Origin("dataset.split") + ") must not be empty";
            }
            if (c.get<std::string>("dataset.path").empty() && c.get<std::string>("dataset.episodes").empty()) {
              return "dataset.path and dataset.episodes are both empty: set one of them";
            }
            return "";
          });
  return keys;
}

DatasetPaths ResolveDatasetPaths(const DatasetConfig& dataset) {
  if (!dataset.episodes.empty()) {
    std::string episodes = dataset.episodes;
    for (size_t pos = episodes.find("{split}"); pos != std::string::npos;
         pos = episodes.find("{split}", pos + dataset.split.size())) {
      episodes.replace(pos, 7, dataset.split);
    }
    return {episodes, dataset.scenes_dir};
  }
  DatasetPaths paths = LayoutPaths(dataset.path, dataset.split);
  if (!dataset.scenes_dir.empty()) paths.scenes_dir = dataset.scenes_dir;
  return paths;
}

}  // namespace bn
