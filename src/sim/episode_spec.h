#pragma once
// What the simulator needs of one episode and of one loaded scene, independent of the dataset format.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/core/vec.h"

namespace bn {

struct SceneMesh;
class RenderScene;
class NavMesh;

// A loaded scene: immutable, shared read-only by every episode in it.
struct SceneResources {
  std::string scene_id;  // as the episodes name it
  std::shared_ptr<const SceneMesh> mesh;
  std::shared_ptr<const RenderScene> render;  // Embree BVH
  std::shared_ptr<const NavMesh> navmesh;
  std::vector<int32_t> object_category;     // [max object id + 1] dense id -> index into category_names, -1 none
  std::vector<std::string> category_names;  // distinct object categories of the scene
};

struct EpisodeSpec {
  std::string scene_id;
  std::string episode_id;                // the id results are keyed by
  std::string object_category;           // goal category, e.g. "chair"
  int32_t object_goal = -1;              // task category id (the ObjectGoal sensor's value)
  AgentPose start;                       // start pose (the position is snapped onto the navmesh at reset)
  std::vector<Vec3f> view_points;        // every view point of every goal instance: the DistanceToGoal targets
  std::vector<int32_t> goal_object_ids;  // scene instance ids of the goal objects
  uint64_t key = 0;                      // HashString(scene_id + "/" + episode_id): keys every random stream
};

// Builds the dense id -> category table of SceneResources from its mesh.
void IndexSceneCategories(SceneResources* scene);

}  // namespace bn
