#include "src/scene/scene_edits.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <unordered_map>

namespace bn {

namespace {

struct CompiledPatterns {
  std::vector<std::regex> regex;
  std::vector<ScenePatternMatch> matches;
};

Result<CompiledPatterns> Compile(const std::vector<std::string>& patterns, const char* option) {
  CompiledPatterns c;
  for (const std::string& p : patterns) {
    try {
      c.regex.emplace_back(p, std::regex::ECMAScript | std::regex::icase);
    } catch (const std::regex_error& e) {
      return InvalidArgument(std::string(option) + ": pattern '" + p + "' is not a valid regular expression (" +
                             e.what() + ")");
    }
    ScenePatternMatch m;
    m.pattern = p;
    c.matches.push_back(m);
  }
  return c;
}

// marked[p][t]: triangle t is matched by pattern p (through its node's subtree or its object's category).
std::vector<std::vector<uint8_t>> MatchTriangles(const SceneMesh& mesh, const SceneNodeTable* nodes,
                                                 CompiledPatterns* c) {
  const size_t t_count = mesh.NumTriangles();
  const bool have_nodes = nodes != nullptr && nodes->triangle_node.size() == t_count;
  std::vector<std::vector<uint8_t>> marked(c->regex.size());
  for (size_t p = 0; p < c->regex.size(); ++p) {
    ScenePatternMatch& m = c->matches[p];
    std::vector<uint8_t> node_hit;
    if (nodes != nullptr) {
      node_hit.assign(nodes->names.size(), 0);
      for (size_t n = 0; n < nodes->names.size(); ++n) {
        const bool own = std::regex_search(nodes->names[n], c->regex[p]);
        m.nodes += own ? 1 : 0;
        const int32_t parent = nodes->parent[n];
        node_hit[n] = own || (parent >= 0 && node_hit[static_cast<size_t>(parent)]);
      }
    }
    std::unordered_map<int32_t, bool> object_hit;
    for (const SceneObject& o : mesh.objects) {
      const bool hit = std::regex_search(o.category, c->regex[p]);
      object_hit.emplace(o.id, hit);
      m.objects += hit ? 1 : 0;
    }
    std::vector<uint8_t>& out = marked[p];
    out.assign(t_count, 0);
    for (size_t t = 0; t < t_count; ++t) {
      bool hit = have_nodes && node_hit[static_cast<size_t>(nodes->triangle_node[t])];
      if (!hit && mesh.triangle_object[t] >= 0) {
        auto it = object_hit.find(mesh.triangle_object[t]);
        hit = it != object_hit.end() && it->second;
      }
      out[t] = hit;
      m.triangles += hit ? 1 : 0;
    }
  }
  return marked;
}

std::vector<uint8_t> AnyOf(const std::vector<std::vector<uint8_t>>& marked, size_t t_count) {
  std::vector<uint8_t> any(t_count, 0);
  for (const auto& m : marked) {
    for (size_t t = 0; t < t_count; ++t) any[t] |= m[t];
  }
  return any;
}

template <class T>
void KeepWhere(std::vector<T>* v, const std::vector<uint8_t>& drop) {
  if (v->empty()) return;
  size_t w = 0;
  for (size_t t = 0; t < drop.size(); ++t) {
    if (!drop[t]) (*v)[w++] = (*v)[t];
  }
  v->resize(w);
}

void RemoveTriangles(SceneMesh* mesh, const std::vector<uint8_t>& drop) {
  const size_t t_count = mesh->NumTriangles();
  std::unordered_map<int32_t, size_t> before, after;
  for (size_t t = 0; t < t_count; ++t) {
    const int32_t id = mesh->triangle_object[t];
    if (id < 0) continue;
    ++before[id];
    if (!drop[t]) ++after[id];
  }
  std::vector<uint32_t> indices;
  indices.reserve(mesh->indices.size());
  for (size_t t = 0; t < t_count; ++t) {
    if (!drop[t]) indices.insert(indices.end(), mesh->indices.begin() + 3 * t, mesh->indices.begin() + 3 * t + 3);
  }
  KeepWhere(&mesh->triangle_object, drop);
  KeepWhere(&mesh->triangle_color, drop);
  KeepWhere(&mesh->triangle_texture, drop);
  KeepWhere(&mesh->triangle_non_walkable, drop);
  // Compact the vertices (bounds, the navmesh grid and the BVH follow the kept geometry only).
  constexpr uint32_t kUnused = UINT32_MAX;
  std::vector<uint32_t> remap(mesh->vertices.size(), kUnused);
  uint32_t next = 0;
  for (uint32_t& i : indices) {
    if (remap[i] == kUnused) remap[i] = next++;
    i = remap[i];
  }
  std::vector<Vec3f> vertices(next);
  std::vector<std::array<float, 2>> uvs(mesh->uvs.empty() ? 0 : next);
  for (size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == kUnused) continue;
    vertices[remap[v]] = mesh->vertices[v];
    if (!uvs.empty()) uvs[remap[v]] = mesh->uvs[v];
  }
  mesh->vertices = std::move(vertices);
  mesh->uvs = std::move(uvs);
  mesh->indices = std::move(indices);
  auto& objects = mesh->objects;
  objects.erase(std::remove_if(objects.begin(), objects.end(),
                               [&](const SceneObject& o) { return before.count(o.id) && !after.count(o.id); }),
                objects.end());
}

}  // namespace

Status ApplySceneEdits(SceneMesh* mesh, const SceneNodeTable* nodes, const std::vector<std::string>& remove,
                       const std::vector<std::string>& non_walkable, SceneLoadReport* report) {
  BN_ASSIGN_OR_RETURN(CompiledPatterns removing, Compile(remove, "scene.remove"));
  BN_ASSIGN_OR_RETURN(CompiledPatterns marking, Compile(non_walkable, "navmesh.non_walkable"));
  const size_t t_count = mesh->NumTriangles();
  const std::vector<uint8_t> drop = AnyOf(MatchTriangles(*mesh, nodes, &removing), t_count);
  std::vector<uint8_t> flat = AnyOf(MatchTriangles(*mesh, nodes, &marking), t_count);
  size_t removed = 0, marked = 0;
  for (size_t t = 0; t < t_count; ++t) {
    removed += drop[t];
    marked += flat[t] && !drop[t];
  }
  if (marked > 0) {
    mesh->triangle_non_walkable = std::move(flat);
  } else {
    mesh->triangle_non_walkable.clear();
  }
  if (removed > 0) RemoveTriangles(mesh, drop);
  if (report != nullptr) {
    report->remove = std::move(removing.matches);
    report->non_walkable = std::move(marking.matches);
    report->removed_triangles = removed;
    report->non_walkable_triangles = marked;
  }
  return Status::Ok();
}

double UpFacingArea(const SceneMesh& mesh, const Vec3f& up, float max_slope_deg) {
  const double min_cos = std::cos(static_cast<double>(max_slope_deg) * M_PI / 180.0);
  double area = 0;
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3f& a = mesh.vertices[mesh.indices[3 * t]];
    const Vec3f& b = mesh.vertices[mesh.indices[3 * t + 1]];
    const Vec3f& c = mesh.vertices[mesh.indices[3 * t + 2]];
    const Vec3f n = (b - a).Cross(c - a);
    const double twice = n.Norm();
    if (twice <= 0) continue;
    if (n.Dot(up) >= min_cos * twice) area += 0.5 * twice;
  }
  return area;
}

}  // namespace bn
