#pragma once
// Scene setup the micro-benchmarks share. Header-only: every benchmark is an executable of its own and links
// only the libraries it needs (bench/CMakeLists.txt).
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/render/renderer.h"
#include "src/render/test_scenes.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// A scene and the view poses the benchmarks render it from.
struct SceneViews {
  std::shared_ptr<const RenderScene> scene;
  std::vector<AgentPose> poses;
};

// The synthetic apartment and `count` view poses on its floor (seed 1).
inline SceneViews ApartmentViews(int count, const ApartmentOptions& options = {}) {
  SceneViews views;
  views.scene = *RenderScene::Build(std::make_shared<const SceneMesh>(MakeSyntheticApartment(options)));
  views.poses = SampleViewPoses(*views.scene, 0.f, count, 1);
  return views;
}

// Dense instance id -> category index (-1: no object) and the category names in first-seen order, as the
// simulator builds them for an episode.
inline void BuildCategoryTable(const SceneMesh& mesh, std::vector<int32_t>* object_category,
                               std::vector<std::string>* category_names) {
  int32_t max_id = 0;
  for (const SceneObject& o : mesh.objects) max_id = std::max(max_id, o.id);
  object_category->assign(static_cast<size_t>(max_id) + 1, -1);
  for (const SceneObject& o : mesh.objects) {
    auto it = std::find(category_names->begin(), category_names->end(), o.category);
    if (it == category_names->end()) it = category_names->insert(category_names->end(), o.category);
    (*object_category)[static_cast<size_t>(o.id)] = static_cast<int32_t>(it - category_names->begin());
  }
}

}  // namespace bn
