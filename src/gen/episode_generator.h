#pragma once
// ObjectNav episode generation for any loaded scene, following Habitat's generator (house-generation.md §4):
//
// Where an agent may stand (walkable_areas.h): only islands that are floors of a storey with at least
// island_min_area_m2 of indoor area count, so site terrain, flat roofs and counter or table tops get neither
// starts nor view points.
//
// View points. For each instance of a goal category: a candidate grid over the object's bounding box grown by
// view_point_max_distance_m (1.0 m) on every side, spacing view_point_spacing_m (0.09 m = agent radius / 2).
// A candidate is kept when (a) the navmesh lies under it (it snaps within 1 cm in xz) on an island that counts,
// (b) its horizontal distance to the object's box is at most 1.0 m, (c) its island radius is >= 1.5 m
// (Habitat's ISLAND_RADIUS_LIMIT) and (d) the object is visible from the camera there: of `visibility_rays` rays
// from the camera position (view point + camera height) to sample points spread over the object's triangles
// (area weighted, deterministic), at least one first hits the object itself. The hit fraction is stored as
// `iou`. An object without view points is not a goal.
//
// Episodes. The budget is shared evenly over the goal categories with at least one goal, and within a category
// over the storeys that hold its view points. A start is a uniformly (by area) drawn navmesh point on an island
// with the category's view points that counts; it must be indoor and on one of its island's floor levels; its
// geodesic distance d to the nearest view point of the category must lie in [min_geodesic_m, max_geodesic_m]
// (1-30 m, GEN-v2's HM3D limits); and with r = d / Euclidean distance to that goal's centre, a draw with
// r < easy_ratio (1.05) is kept only with probability 20 (r - 0.98)^2, always when that is >= 1 (Habitat's
// easy-episode filter, habitat-lab datasets/pointnav/pointnav_generator.py `_ratio_sample_rate`; r < 1 happens
// when the view point is nearer than the object centre). Start yaw is uniform. A category (or storey) whose draws
// run dry (max_attempts_per_episode rejected draws for one episode) gives the rest of its share to the others,
// so small open-plan houses still get their episodes; what still falls short is reported per category with the
// rule that rejected its draws. Every draw comes from a CounterRng keyed by (seed, scene, category, storey,
// episode, attempt), so the dataset depends on the seed only.
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/data/episode.h"

namespace bn {

struct SceneMesh;
class RenderScene;
class NavMesh;

struct EpisodeGenConfig {
  int episodes = 100;  // episodes for this scene
  uint64_t seed = 0;
  std::vector<std::string> categories = {"chair", "bed", "plant", "toilet", "tv_monitor", "sofa"};
  float view_point_max_distance_m = 1.0f;
  float view_point_spacing_m = 0.09f;
  float island_radius_min_m = 1.5f;  // view points (Habitat's ISLAND_RADIUS_LIMIT)
  float island_min_area_m2 = 5.0f;   // islands that count (walkable_areas.h)
  int visibility_rays = 48;
  float camera_height_m = 0.88f;
  float min_geodesic_m = 1.0f;
  float max_geodesic_m = 30.0f;
  float easy_ratio = 1.05f;  // r below this is kept with probability min(1, 20 (r - 0.98)^2)
  // r below this is rejected outright. 0 = Habitat's rule. gen-houses sets 0.98: the rule its datasets have been
  // made with, so that a generator version and seed keep reproducing the same files (house_dataset.h).
  float reject_ratio_below = 0.0f;
  int max_attempts_per_episode = 2000;
};

// Habitat's easy-episode filter: the probability that a draw with geodesic/Euclidean ratio r is kept.
double EasyEpisodeKeepProbability(double r, double easy_ratio);

// Why start draws were rejected (one count per rule).
struct DrawRejections {
  int island = 0;       // the point's island does not count (not a storey floor, too small)
  int outdoor = 0;      // nothing above it (terrain, roof)
  int not_floor = 0;    // not on one of its island's floor levels (stairs, a step)
  int unreachable = 0;  // no path to a view point
  int too_near = 0, too_far = 0;
  int easy = 0;          // the easy-episode filter
  int other_storey = 0;  // landed on another storey than the one being filled (sampling, not a rule)
  int Total() const { return island + outdoor + not_floor + unreachable + too_near + too_far + easy + other_storey; }
  // "1200 farther than 30 m, 3 too straight" (rules with counts only).
  std::string Describe(const EpisodeGenConfig& config) const;
  // The rule that rejected most draws, as advice: "farther than max_geodesic_m = 30 m".
  std::string Dominant(const EpisodeGenConfig& config) const;
};

struct CategoryGenStats {
  std::string category;
  int objects = 0;  // instances in the scene
  int goals = 0;    // instances with view points
  int view_points = 0;
  std::vector<int> storeys;  // storeys holding its view points
  int requested = 0;         // its even share of the budget
  int episodes = 0;          // made (may exceed `requested` when it took over another's share)
  int attempts = 0;
  DrawRejections rejected;
};

struct EpisodeGenStats {
  int goals = 0, view_points = 0, dropped_goals = 0, attempts = 0;
  DrawRejections rejected;
  std::vector<CategoryGenStats> categories;  // in config order
  std::string storeys;                       // DescribeStoreys
  std::string islands;                       // DescribeIslands
  // One line per category: "chair: 17 episodes (3 goals, 412 view points)", "sofa: no object in the scene",
  // "toilet: 2 of 17 episodes; its draws were rejected: ...".
  std::vector<std::string> CategoryLines(const EpisodeGenConfig& config) const;
  bool ShortOfRequest() const;  // some category with goals made fewer than its share
};

// Appends the scene's goals (to dataset->goals_by_category) and episodes (to dataset->episodes). `scene_id` is
// stored in the episodes as given. Category ids come from dataset->category_to_task_category_id (categories not
// in it are added). Makes every episode the rules allow up to config.episodes; fails only when no goal category
// has a goal with a view point, or when no draw at all satisfies the rules (the message names the scene and
// says which rules rejected the draws). `stats` says per category what was made and why a share fell short.
// The scene's episodes are appended with the categories taking turns (the first episode of each category in
// config order, then the second of each, ...) and numbered in that order, so the first N episodes of a scene
// (dataset.episodes_per_scene, the paper's reduced splits) cover its categories.
Status GenerateEpisodes(const SceneMesh& mesh, const RenderScene& render, const NavMesh& navmesh,
                        const std::string& scene_id, const EpisodeGenConfig& config, Dataset* dataset,
                        EpisodeGenStats* stats = nullptr);

}  // namespace bn
