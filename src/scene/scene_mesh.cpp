#include "src/scene/scene_mesh.h"

#include <algorithm>

namespace bn {

const SceneObject* SceneMesh::FindObject(int32_t id) const {
  auto it =
      std::lower_bound(objects.begin(), objects.end(), id, [](const SceneObject& o, int32_t v) { return o.id < v; });
  return (it != objects.end() && it->id == id) ? &*it : nullptr;
}

}  // namespace bn
