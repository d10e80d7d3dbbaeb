#include "src/gen/episode_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <utility>

#include "src/core/rng.h"
#include "src/gen/walkable_areas.h"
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
    const size_t k =
        std::min(static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()),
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

std::string Num(float v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", static_cast<double>(v));
  return buf;
}

double ShortestRepr(double v) {
  // Keep 6 decimals (micrometres): enough for navigation and short in the files.
  return std::round(v * 1e6) / 1e6;
}

}  // namespace

double EasyEpisodeKeepProbability(double r, double easy_ratio) {
  if (!(r < easy_ratio)) return 1.0;
  return std::min(1.0, 20.0 * (r - 0.98) * (r - 0.98));
}

namespace {

// Each rejection rule once: its count, how Describe names the draws it rejected, how Dominant names the rule.
struct RejectionRule {
  int count;
  std::string draws, rule;
};

std::vector<RejectionRule> RejectionRules(const DrawRejections& r, const EpisodeGenConfig& c) {
  return {
      {r.island, "on an island that is no storey floor of " + Num(c.island_min_area_m2) + " m2",
       "the island rule (--island-min-area, " + Num(c.island_min_area_m2) + " m2)"},
      {r.outdoor, "outdoors (nothing above)", "the indoor rule (starts need a roof or ceiling above)"},
      {r.not_floor, "off a floor level (stairs, steps)", "the floor-level rule (starts off stairs and steps)"},
      {r.unreachable, "with no path to a view point", "reachability (no navmesh path to a view point)"},
      {r.too_near, "nearer than " + Num(c.min_geodesic_m) + " m", "--min-geodesic (" + Num(c.min_geodesic_m) + " m)"},
      {r.too_far, "farther than " + Num(c.max_geodesic_m) + " m", "--max-geodesic (" + Num(c.max_geodesic_m) + " m)"},
      {r.easy, "too straight (easy-episode filter, ratio < " + Num(c.easy_ratio) + ")",
       "the easy-episode filter (--easy-ratio " + Num(c.easy_ratio) + ")"},
      {r.other_storey, "on another storey than the one being filled", "storey sampling"}};
}

}  // namespace

std::string DrawRejections::Describe(const EpisodeGenConfig& config) const {
  std::string out;
  for (const RejectionRule& r : RejectionRules(*this, config)) {
    if (r.count > 0) out += (out.empty() ? "" : ", ") + std::to_string(r.count) + " " + r.draws;
  }
  return out.empty() ? "none" : out;
}

std::string DrawRejections::Dominant(const EpisodeGenConfig& config) const {
  int best = 0;
  std::string what;
  for (const RejectionRule& r : RejectionRules(*this, config)) {
    if (r.count > best) {
      best = r.count;
      what = r.rule;
    }
  }
  return what;
}

std::vector<std::string> EpisodeGenStats::CategoryLines(const EpisodeGenConfig& config) const {
  std::vector<std::string> lines;
  for (const CategoryGenStats& c : categories) {
    std::string line = c.category + ": ";
    if (c.objects == 0) {
      line += "no object in the scene";
    } else if (c.goals == 0) {
      line += std::to_string(c.objects) + (c.objects == 1 ? " object" : " objects") +
              ", none with a view point (a navigable spot of a storey floor within " +
              Num(config.view_point_max_distance_m) + " m from which it is visible)";
    } else {
      line += std::to_string(c.episodes) + (c.episodes < c.requested ? " of " + std::to_string(c.requested) : "") +
              " episodes (" + std::to_string(c.goals) + (c.goals == 1 ? " goal, " : " goals, ") +
              std::to_string(c.view_points) + " view points";
      if (c.storeys.size() > 1) {
        line += ", storeys";
        for (size_t k = 0; k < c.storeys.size(); ++k) line += (k ? "," : " ") + std::to_string(c.storeys[k]);
      }
      line += ")";
      if (c.episodes < c.requested) {
        line += "; " + std::to_string(c.rejected.Total()) + " start draws rejected: " + c.rejected.Describe(config) +
                " - mostly by " + c.rejected.Dominant(config);
      }
    }
    lines.push_back(line);
  }
  return lines;
}

bool EpisodeGenStats::ShortOfRequest() const {
  for (const CategoryGenStats& c : categories) {
    if (c.goals > 0 && c.episodes < c.requested) return true;
  }
  return false;
}

Status GenerateEpisodes(const SceneMesh& mesh, const RenderScene& render, const NavMesh& nav,
                        const std::string& scene_id, const EpisodeGenConfig& config, Dataset* dataset,
                        EpisodeGenStats* stats) {
  EpisodeGenStats local;
  EpisodeGenStats& st = stats ? *stats : local;
  st = EpisodeGenStats();
  const std::string scene_name = SceneName(scene_id);
  const uint64_t scene_key = HashString(scene_name);

  WalkableAreaOptions area_options;
  area_options.island_min_area_m2 = config.island_min_area_m2;
  const WalkableAreas areas = AnalyzeWalkableAreas(nav, render, area_options);
  st.storeys = DescribeStoreys(areas);
  st.islands = DescribeIslands(areas);
  auto counts = [&](int island) {
    return island >= 0 && static_cast<size_t>(island) < areas.islands.size() &&
           areas.islands[static_cast<size_t>(island)].eligible;
  };

  // Triangles of each object.
  std::map<int32_t, std::vector<uint32_t>> object_triangles;
  for (size_t t = 0; t < mesh.triangle_object.size(); ++t) {
    if (mesh.triangle_object[t] >= 0) object_triangles[mesh.triangle_object[t]].push_back(static_cast<uint32_t>(t));
  }

  struct CategoryGoals {
    std::string category;
    size_t stats_index = 0;
    std::vector<ObjectGoal> goals;
    std::vector<Vec3f> view_points;       // all view points of the category
    std::vector<size_t> view_point_goal;  // goal index of each view point
  };
  std::vector<CategoryGoals> categories;
  for (const std::string& category : config.categories) {
    CategoryGoals cg;
    cg.category = category;
    cg.stats_index = st.categories.size();
    CategoryGenStats cs;
    cs.category = category;
    for (const SceneObject& object : mesh.objects) {
      if (object.category != category) continue;
      ++st.goals;
      ++cs.objects;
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
          if (!counts(island) || nav.IslandRadius(island) < config.island_radius_min_m) continue;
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
      cs.view_points += static_cast<int>(goal.view_points.size());
      ++cs.goals;
      cg.goals.push_back(std::move(goal));
    }
    st.categories.push_back(cs);
    if (!cg.goals.empty()) categories.push_back(std::move(cg));
  }
  if (categories.empty()) {
    std::string detail;
    for (const std::string& line : st.CategoryLines(config)) detail += "; " + line;
    return InvalidArgument("scene " + scene_id + ": no object of the goal categories has a view point" + detail);
  }

  for (const CategoryGoals& cg : categories) {
    if (!dataset->category_to_task_category_id.Find(cg.category)) {
      const int64_t id = static_cast<int64_t>(dataset->category_to_task_category_id.entries.size());
      dataset->category_to_task_category_id.entries.push_back({cg.category, id});
      dataset->category_to_scene_annotation_category_id.entries.push_back({cg.category, id});
    }
  }

  int64_t next_id = 0;
  for (const auto& e : dataset->episodes) {
    if (SceneName(e.scene_id) == scene_name) ++next_id;
  }
  const size_t first_new = dataset->episodes.size();
  // Per new episode: (its ordinal within its category, the category): the file order, see the end.
  std::vector<std::pair<int, size_t>> order_key;
  std::vector<int> placed_of(categories.size(), 0);
  // One sampler per category, or per (category, storey) when its view points lie on several storeys, so that
  // every storey with goals gets episodes. Starts are drawn on the islands holding the category's view points
  // (area weighted): elsewhere no episode can be solved.
  struct Sampler {
    size_t category = 0;
    int storey = -1;  // -1: any
    std::vector<int> islands;
    std::vector<double> cumulative_area;
    uint64_t key = 0;
    int drawn = 0;           // episode draws so far (keys the random streams)
    bool exhausted = false;  // a draw ran out of attempts: its remaining budget goes to the others
  };
  std::vector<NavGoals> targets(categories.size());
  std::vector<Sampler> samplers;
  std::vector<std::vector<size_t>> samplers_of(categories.size());
  for (size_t c = 0; c < categories.size(); ++c) {
    targets[c] = nav.PrepareGoals(categories[c].view_points.data(), categories[c].view_points.size());
    const uint64_t key = scene_key ^ (HashString(categories[c].category) * 31);
    std::vector<int> islands, storeys;
    for (const Vec3f& vp : categories[c].view_points) {
      const int island = nav.IslandId(vp);
      if (island >= 0 && std::find(islands.begin(), islands.end(), island) == islands.end()) islands.push_back(island);
      const int storey = areas.StoreyOf(vp.y);
      if (storey >= 0 && std::find(storeys.begin(), storeys.end(), storey) == storeys.end()) storeys.push_back(storey);
    }
    std::sort(storeys.begin(), storeys.end());
    st.categories[categories[c].stats_index].storeys = storeys;
    auto add = [&](int storey) {
      Sampler s;
      s.category = c;
      s.storey = storey;
      s.key = storey < 0 ? key : key ^ (HashString("storey " + std::to_string(storey)) * 131);
      for (int island : islands) {
        if (storey >= 0) {
          const auto& on = areas.storeys[static_cast<size_t>(storey)].islands;
          if (std::find(on.begin(), on.end(), island) == on.end()) continue;
        }
        s.islands.push_back(island);
        s.cumulative_area.push_back(static_cast<double>(nav.NavigableArea(island)) +
                                    (s.cumulative_area.empty() ? 0.0 : s.cumulative_area.back()));
      }
      if (s.islands.empty()) return;
      samplers_of[c].push_back(samplers.size());
      samplers.push_back(std::move(s));
    };
    if (storeys.size() <= 1) {
      add(-1);
    } else {
      for (int storey : storeys) add(storey);
    }
  }

  // One episode from sampler s, or false when max_attempts_per_episode draws all fail the rules.
  auto place = [&](Sampler& s) -> bool {
    const CategoryGoals& cg = categories[s.category];
    CategoryGenStats& cs = st.categories[cg.stats_index];
    const int k = s.drawn++;
    for (int attempt = 0; attempt < config.max_attempts_per_episode; ++attempt) {
      ++st.attempts;
      ++cs.attempts;
      CounterRng rng(config.seed, s.key + static_cast<uint64_t>(k), static_cast<uint64_t>(attempt));
      const double pick = rng.Uniform() * s.cumulative_area.back();
      const size_t which =
          std::min(static_cast<size_t>(std::upper_bound(s.cumulative_area.begin(), s.cumulative_area.end(), pick) -
                                       s.cumulative_area.begin()),
                   s.islands.size() - 1);
      auto start = nav.RandomNavigablePoint(rng, s.islands[which]);
      if (!start) continue;
      const int island = nav.IslandId(*start);
      int* rejected = nullptr;
      if (!counts(island)) {
        rejected = &cs.rejected.island;
      } else if (areas.roofed && !IsIndoor(render, *start, area_options.max_ceiling_m)) {
        rejected = &cs.rejected.outdoor;
      } else if (!areas.OnIslandLevel(island, start->y)) {
        rejected = &cs.rejected.not_floor;
      } else if (s.storey >= 0 && areas.StoreyOf(start->y) != s.storey) {
        rejected = &cs.rejected.other_storey;
      }
      if (rejected != nullptr) {
        ++*rejected;
        continue;
      }
      int closest = -1;
      const float d = nav.GeodesicDistance(*start, targets[s.category], &closest);
      if (!std::isfinite(d) || closest < 0) {
        ++cs.rejected.unreachable;
        continue;
      }
      if (d < config.min_geodesic_m || d > config.max_geodesic_m) {
        ++(d < config.min_geodesic_m ? cs.rejected.too_near : cs.rejected.too_far);
        continue;
      }
      const ObjectGoal& goal = cg.goals[cg.view_point_goal[static_cast<size_t>(closest)]];
      const float euclid_centre = Distance(*start, ToVec3f(goal.position));
      const float r = euclid_centre > 0 ? d / euclid_centre : INFINITY;
      if (r < config.reject_ratio_below ||
          (r < config.easy_ratio && rng.Uniform() > EasyEpisodeKeepProbability(r, config.easy_ratio))) {
        ++cs.rejected.easy;
        continue;
      }
      const double yaw = rng.Uniform(-M_PI, M_PI);
      Episode e;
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
      order_key.emplace_back(placed_of[s.category]++, s.category);
      ++cs.episodes;
      return true;
    }
    return false;
  };

  // Even shares first (per category, then per storey); a sampler whose draws run dry hands the rest of its
  // share to the samplers after it, round robin.
  const int n_categories = static_cast<int>(categories.size());
  int deficit = 0;
  for (int c = 0; c < n_categories; ++c) {
    const int budget = config.episodes / n_categories + (c < config.episodes % n_categories ? 1 : 0);
    st.categories[categories[static_cast<size_t>(c)].stats_index].requested = budget;
    const std::vector<size_t>& mine = samplers_of[static_cast<size_t>(c)];
    for (size_t j = 0; j < mine.size(); ++j) {
      Sampler& s = samplers[mine[j]];
      const int n = static_cast<int>(mine.size());
      const int share = budget / n + (static_cast<int>(j) < budget % n ? 1 : 0);
      for (int k = 0; k < share; ++k) {
        if (s.exhausted || !place(s)) {
          s.exhausted = true;
          ++deficit;
        }
      }
    }
  }
  for (size_t i = 0; deficit > 0 && !samplers.empty(); i = (i + 1) % samplers.size()) {
    bool any_left = false;
    for (const Sampler& s : samplers) any_left = any_left || !s.exhausted;
    if (!any_left) break;
    Sampler& s = samplers[i];
    if (s.exhausted) continue;
    if (place(s)) {
      --deficit;
    } else {
      s.exhausted = true;
    }
  }
  // The scene's episodes are written with the categories interleaved (the first of each category, then the
  // second of each, ...), so the first N of a scene, the paper's reduced splits, cover its categories rather than
  // only the first. Only the order and the ids depend on this: every episode was drawn from its own sampler's
  // stream above.
  std::vector<size_t> order(order_key.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return order_key[a] < order_key[b]; });
  std::vector<Episode> drawn(
      std::make_move_iterator(dataset->episodes.begin() + static_cast<std::ptrdiff_t>(first_new)),
      std::make_move_iterator(dataset->episodes.end()));
  dataset->episodes.resize(first_new);
  for (size_t i : order) {
    drawn[i].episode_id = std::to_string(next_id++);
    dataset->episodes.push_back(std::move(drawn[i]));
  }

  int made = 0;
  for (const CategoryGenStats& cs : st.categories) {
    made += cs.episodes;
    st.rejected.island += cs.rejected.island;
    st.rejected.outdoor += cs.rejected.outdoor;
    st.rejected.not_floor += cs.rejected.not_floor;
    st.rejected.unreachable += cs.rejected.unreachable;
    st.rejected.too_near += cs.rejected.too_near;
    st.rejected.too_far += cs.rejected.too_far;
    st.rejected.easy += cs.rejected.easy;
    st.rejected.other_storey += cs.rejected.other_storey;
  }
  if (made == 0) {
    return InvalidArgument("scene " + scene_id + ": no start satisfies the rules (" + std::to_string(st.attempts) +
                           " draws rejected: " + st.rejected.Describe(config) + "; mostly by " +
                           st.rejected.Dominant(config) + ")");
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
