#include "src/gen/episode_generator.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "src/render/renderer.h"
#include "src/scene/scene_mesh.h"

namespace bn {

namespace {

float HorizontalDistanceToBox(const Vec3f& p, const Aabb& box) {
  const float dx = std::max({box.min.x - p.x, 0.f, p.x - box.max.x});
  const float dz = std::max({box.min.z - p.z, 0.f, p.z - box.max.z});
  return std::sqrt(dx * dx + dz * dz);
}

// Deterministic area-weighted sample points on an object's triangles.
std::vector<Vec3f> ObjectSamplePoints(const SceneMesh& mesh, const std::vector<uint32_t>& triangles, int count,
                                      uint64_t seed, int32_t object_id) {
  std::vector<double> cumulative;
  cumulative.reserve(triangles.size());
  double total = 0;
  for (uint32_t t : triangles) {
    const Vec3f a = mesh.vertices[mesh.indices[3 * t]], b = mesh.vertices[mesh.indices[3 * t + 1]],
                c = mesh.vertices[mesh.indices[3 * t + 2]];
    total += 0.5 * static_cast<double>((b - a).Cross(c - a).Norm());
    cumulative.push_back(total);
  }
  std::vector<Vec3f> points;
  if (total <= 0) return points;
  CounterRng rng(seed, HashString("view-samples") ^ static_cast<uint64_t>(object_id), 0);
  for (int i = 0; i < count; ++i) {
    const double pick = rng.Uniform() * total;
    const size_t k = std::min(static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) -
                                                  cumulative.begin()),
                              triangles.size() - 1);
    const uint32_t t = triangles[k];
    float u = static_cast<float>(rng.Uniform()), v = static_cast<float>(rng.Uniform());
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const Vec3f a = mesh.vertices[mesh.indices[3 * t]], b = mesh.vertices[mesh.indices[3 * t + 1]],
                c = mesh.vertices[mesh.indices[3 * t + 2]];
    points.push_back(a + (b - a) * u + (c - a) * v);
  }
  return points;
}

double ShortestRepr(double v) {
  // Keep 6 decimals (micrometres): enough for navigation and short in the files.
  return std::round(v * 1e6) / 1e6;
}

}  // namespace

Status GenerateEpisodes(const SceneMesh& mesh, const RenderScene& render, const NavMesh& nav,
                        const std::string& scene_id, const EpisodeGenConfig& config, Dataset* dataset,
                        EpisodeGenStats* stats) {
  EpisodeGenStats local;
  EpisodeGenStats& st = stats ? *stats : local;
  const std::string scene_name = SceneName(scene_id);
  const uint64_t scene_key = HashString(scene_name);

  // Triangles of each object.
  std::map<int32_t, std::vector<uint32_t>> object_triangles;
  for (size_t t = 0; t < mesh.triangle_object.size(); ++t) {
    if (mesh.triangle_object[t] >= 0) object_triangles[mesh.triangle_object[t]].push_back(static_cast<uint32_t>(t));
  }

  struct CategoryGoals {
    std::string category;
    std::vector<ObjectGoal> goals;
    std::vector<Vec3f> view_points;      // all view points of the category
    std::vector<size_t> view_point_goal;  // goal index of each view point
  };
  std::vector<CategoryGoals> categories;
  for (const std::string& category : config.categories) {
    CategoryGoals cg;
    cg.category = category;
    for (const SceneObject& object : mesh.objects) {
      if (object.category != category) continue;
      ++st.goals;
      const auto tri = object_triangles.find(object.id);
      if (tri == object_triangles.end()) {
        ++st.dropped_goals;
        continue;
      }
      const std::vector<Vec3f> samples =
          ObjectSamplePoints(mesh, tri->second, config.visibility_rays, config.seed ^ scene_key, object.id);
      ObjectGoal goal;
      goal.position = {ShortestRepr(object.bounds.Center().x), ShortestRepr(object.bounds.Center().y),
                       ShortestRepr(object.bounds.Center().z)};
      goal.object_id = object.id;
      goal.object_name = category + "_" + std::to_string(object.id);
      goal.object_category = category;
      const float grow = config.view_point_max_distance_m;
      const float step = config.view_point_spacing_m;
      const int nx = static_cast<int>(std::floor((object.bounds.max.x - object.bounds.min.x + 2 * grow) / step)) + 1;
      const int nz = static_cast<int>(std::floor((object.bounds.max.z - object.bounds.min.z + 2 * grow) / step)) + 1;
      for (int iz = 0; iz < nz; ++iz) {
        for (int ix = 0; ix < nx; ++ix) {
          const Vec3f candidate{object.bounds.min.x - grow + static_cast<float>(ix) * step, object.bounds.min.y,
                                object.bounds.min.z - grow + static_cast<float>(iz) * step};
          if (HorizontalDistanceToBox(candidate, object.bounds) > grow) continue;
          auto snapped = nav.Snap(candidate);
          if (!snapped) continue;
          const float ex = snapped->x - candidate.x, ez = snapped->z - candidate.z;
          if (ex * ex + ez * ez > 1e-4f) continue;
          const int island = nav.IslandId(*snapped);
          if (island < 0 || nav.IslandRadius(island) < config.island_radius_min_m) continue;
          const Vec3f eye{snapped->x, snapped->y + config.camera_height_m, snapped->z};
          int visible = 0;
          for (const Vec3f& target : samples) {
            const Vec3f dir = target - eye;
            const RenderScene::Hit hit = render.CastRay(eye, dir, 1.001f);
            if (hit.hit && hit.object_id == object.id) ++visible;
          }
          if (visible == 0) continue;
          ViewPoint vp;
          vp.position = {ShortestRepr(snapped->x), ShortestRepr(snapped->y), ShortestRepr(snapped->z)};
          const Vec3f c = object.bounds.Center();
          vp.rotation = QuaternionFromYaw(std::atan2(-(c.x - snapped->x), -(c.z - snapped->z)));
          vp.iou = ShortestRepr(static_cast<double>(visible) / static_cast<double>(samples.size()));
          goal.view_points.push_back(vp);
          cg.view_points.push_back(*snapped);
          cg.view_point_goal.push_back(cg.goals.size());
        }
      }
      if (goal.view_points.empty()) {
        ++st.dropped_goals;
        continue;
      }
      st.view_points += static_cast<int>(goal.view_points.size());
      cg.goals.push_back(std::move(goal));
    }
    if (!cg.goals.empty()) categories.push_back(std::move(cg));
  }
  if (categories.empty()) {
    return InvalidArgument("scene " + scene_id + ": no object of the goal categories has a view point");
  }

  for (const CategoryGoals& cg : categories) {
    if (!dataset->category_to_task_category_id.Find(cg.category)) {
      const int64_t id = static_cast<int64_t>(dataset->category_to_task_category_id.entries.size());
      dataset->category_to_task_category_id.entries.push_back({cg.category, id});
      dataset->category_to_scene_annotation_category_id.entries.push_back({cg.category, id});
    }
  }

  const int n_categories = static_cast<int>(categories.size());
  int64_t next_id = 0;
  for (const auto& e : dataset->episodes) {
    if (SceneName(e.scene_id) == scene_name) ++next_id;
  }
  // Per category: its navmesh-projected view points and the islands starts are drawn on (area weighted).
  // Elsewhere (a roof, a bed top) no episode can be solved, and Habitat's generator would reject the draw anyway.
  struct CategorySampler {
    NavGoals targets;
    std::vector<int> islands;
    std::vector<double> cumulative_area;
    uint64_t key = 0;
    int drawn = 0;           // episode draws so far (keys the random streams)
    bool exhausted = false;  // a draw ran out of attempts: its remaining budget goes to the others
  };
  std::vector<CategorySampler> samplers(categories.size());
  for (size_t c = 0; c < categories.size(); ++c) {
    CategorySampler& cs = samplers[c];
    cs.targets = nav.PrepareGoals(categories[c].view_points.data(), categories[c].view_points.size());
    cs.key = scene_key ^ (HashString(categories[c].category) * 31);
    for (const Vec3f& vp : categories[c].view_points) {
      const int island = nav.IslandId(vp);
      if (island >= 0 && std::find(cs.islands.begin(), cs.islands.end(), island) == cs.islands.end()) {
        cs.islands.push_back(island);
        cs.cumulative_area.push_back(static_cast<double>(nav.NavigableArea(island)) +
                                     (cs.cumulative_area.empty() ? 0.0 : cs.cumulative_area.back()));
      }
    }
  }

  // One episode of category c, or false when max_attempts_per_episode draws all fail the rules.
  auto place = [&](size_t c) -> bool {
    const CategoryGoals& cg = categories[c];
    CategorySampler& cs = samplers[c];
    const int k = cs.drawn++;
    for (int attempt = 0; attempt < config.max_attempts_per_episode; ++attempt) {
      ++st.attempts;
      CounterRng rng(config.seed, cs.key + static_cast<uint64_t>(k), static_cast<uint64_t>(attempt));
      const double pick = rng.Uniform() * cs.cumulative_area.back();
      const size_t which = std::min(
          static_cast<size_t>(std::upper_bound(cs.cumulative_area.begin(), cs.cumulative_area.end(), pick) -
                              cs.cumulative_area.begin()),
          cs.islands.size() - 1);
      auto start = nav.RandomNavigablePoint(rng, cs.islands[which]);
      if (!start) continue;
      const int island = nav.IslandId(*start);
      if (island < 0 || nav.IslandRadius(island) < config.island_radius_min_m) {
        ++st.rejected_island;
        continue;
      }
      int closest = -1;
      const float d = nav.GeodesicDistance(*start, cs.targets, &closest);
      if (!std::isfinite(d) || closest < 0) {
        ++st.rejected_unreachable;
        continue;
      }
      if (d < config.min_geodesic_m || d > config.max_geodesic_m) {
        ++(d < config.min_geodesic_m ? st.rejected_too_near : st.rejected_too_far);
        continue;
      }
      const ObjectGoal& goal = cg.goals[cg.view_point_goal[static_cast<size_t>(closest)]];
      const float euclid_centre = Distance(*start, ToVec3f(goal.position));
      const float r = euclid_centre > 0 ? d / euclid_centre : INFINITY;
      if (r < config.easy_ratio) {
        const double keep = 20.0 * (r - 0.98) * (r - 0.98);
        if (r < 0.98 || rng.Uniform() >= keep) {
          ++st.rejected_easy;
          continue;
        }
      }
      const double yaw = rng.Uniform(-M_PI, M_PI);
      Episode e;
      e.episode_id = std::to_string(next_id++);
      e.scene_id = scene_id;
      e.start_position = {ShortestRepr(start->x), ShortestRepr(start->y), ShortestRepr(start->z)};
      e.start_rotation = QuaternionFromYaw(yaw);
      e.start_yaw_rad = YawFromQuaternion(e.start_rotation);
      EpisodeInfo info;
      info.geodesic_distance_m = ShortestRepr(d);
      info.euclidean_distance_m = ShortestRepr(Distance(*start, cg.view_points[static_cast<size_t>(closest)]));
      info.closest_goal_object_id = goal.object_id;
      e.info = info;
      e.object_category = cg.category;
      dataset->episodes.push_back(std::move(e));
      return true;
    }
    return false;
  };

  // Even shares first; a category whose draws run dry (e.g. every start sees its goal in a straight line)
  // hands the rest of its share to the categories after it, round robin.
  int deficit = 0;
  for (int c = 0; c < n_categories; ++c) {
    const int budget = config.episodes / n_categories + (c < config.episodes % n_categories ? 1 : 0);
    for (int k = 0; k < budget; ++k) {
      if (samplers[static_cast<size_t>(c)].exhausted || !place(static_cast<size_t>(c))) {
        samplers[static_cast<size_t>(c)].exhausted = true;
        ++deficit;
      }
    }
  }
  for (int c = 0; deficit > 0; c = (c + 1) % n_categories) {
    bool any_left = false;
    for (const auto& cs : samplers) any_left = any_left || !cs.exhausted;
    if (!any_left) {
      return InvalidArgument("scene " + scene_id + ": only " +
                             std::to_string(config.episodes - deficit) + " of " + std::to_string(config.episodes) +
                             " episodes satisfy the rules (start draws rejected: " +
                             std::to_string(st.rejected_island) + " small island, " +
                             std::to_string(st.rejected_unreachable) + " unreachable, " +
                             std::to_string(st.rejected_too_near) + " nearer than " +
                             std::to_string(config.min_geodesic_m) + " m, " + std::to_string(st.rejected_too_far) +
                             " farther than " + std::to_string(config.max_geodesic_m) + " m, " +
                             std::to_string(st.rejected_easy) + " too straight)");
    }
    CategorySampler& cs = samplers[static_cast<size_t>(c)];
    if (cs.exhausted) continue;
    if (place(static_cast<size_t>(c))) {
      --deficit;
    } else {
      cs.exhausted = true;
    }
  }
  for (const CategoryGoals& cg : categories) {
    Episode key_of;
    key_of.scene_id = scene_id;
    key_of.object_category = cg.category;
    dataset->goals_by_category[GoalsKey(key_of)] = cg.goals;
  }
  return Status::Ok();
}

}  // namespace bn
