#pragma once
// ObjectNav episode generation for any loaded scene, following Habitat's generator (house-generation.md §4):
//
// View points. For each instance of a goal category: a candidate grid over the object's bounding box grown by
// view_point_max_distance_m (1.0 m) on every side, spacing view_point_spacing_m (0.09 m = agent radius / 2).
// A candidate is kept when (a) the navmesh lies under it (it snaps within 1 cm in xz), (b) its horizontal
// distance to the object's box is at most 1.0 m, (c) its island radius is >= 1.5 m (Habitat's
// ISLAND_RADIUS_LIMIT) and (d) the object is visible from the camera there: of `visibility_rays` rays from the
// camera position (view point + camera height) to sample points spread over the object's triangles (area
// weighted, deterministic), at least one first hits the object itself. The hit fraction is stored as `iou`.
// An object without view points is not a goal.
//
// Episodes. The budget is shared evenly over the goal categories with at least one goal. A start is a uniformly
// (by area) drawn navmesh point with island radius >= 1.5 m, its geodesic distance d to the nearest view point
// of the category must lie in [min_geodesic_m, max_geodesic_m] (1-30 m, GEN-v2's HM3D limits), and with
// r = d / Euclidean distance to the nearest goal's centre, an episode with r < 1.05 is kept only with
// probability 20 (r - 0.98)^2 (Habitat's easy-episode filter). Start yaw is uniform. A category whose draws
// run dry (max_attempts_per_episode rejected draws for one episode) gives the rest of its share to the other
// categories, so small open-plan houses still get their episodes. Every draw comes from a
// CounterRng keyed by (seed, scene, category, episode, attempt), so the dataset depends on the seed only.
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
  int episodes = 100;                       // episodes for this scene
  uint64_t seed = 0;
  std::vector<std::string> categories = {"chair", "bed", "plant", "toilet", "tv_monitor", "sofa"};
  float view_point_max_distance_m = 1.0f;
  float view_point_spacing_m = 0.09f;
  float island_radius_min_m = 1.5f;
  int visibility_rays = 48;
  float camera_height_m = 0.88f;
  float min_geodesic_m = 1.0f;
  float max_geodesic_m = 30.0f;
  float easy_ratio = 1.05f;                 // r below this is kept with probability 20 (r - 0.98)^2
  int max_attempts_per_episode = 2000;
};

struct EpisodeGenStats {
  int goals = 0, view_points = 0, dropped_goals = 0, attempts = 0;
  // Why start draws were rejected.
  int rejected_island = 0, rejected_unreachable = 0, rejected_too_near = 0, rejected_too_far = 0,
      rejected_easy = 0;
};

// Appends the scene's goals (to dataset->goals_by_category) and episodes (to dataset->episodes). `scene_id` is
// stored in the episodes as given. Category ids come from dataset->category_to_task_category_id (categories not
// in it are added). Fails when no goal category has a goal with a view point, or when episodes cannot be
// drawn within the attempt budget (names the scene and says which rules rejected the draws).
Status GenerateEpisodes(const SceneMesh& mesh, const RenderScene& render, const NavMesh& navmesh,
                        const std::string& scene_id, const EpisodeGenConfig& config, Dataset* dataset,
                        EpisodeGenStats* stats = nullptr);

}  // namespace bn
