#include "src/render/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "src/core/rng.h"

namespace bn {

namespace {

struct Face {
  Vec3f corner, a, b;  // a x b points outward, so (corner, +a, +a+b) is counter-clockwise seen from outside
};

bool Overlaps(const Aabb& p, const Aabb& q, float margin) {
  return p.min.x < q.max.x + margin && q.min.x < p.max.x + margin && p.min.z < q.max.z + margin &&
         q.min.z < p.max.z + margin && p.min.y < q.max.y + margin && q.min.y < p.max.y + margin;
}

Aabb Box(float x0, float y0, float z0, float x1, float y1, float z1) {
  Aabb box;
  box.min = {x0, y0, z0};
  box.max = {x1, y1, z1};
  return box;
}

std::array<uint8_t, 3> ColorFor(uint64_t seed, int32_t id) {
  CounterRng rng(seed, HashString("object_color"), static_cast<uint64_t>(id));
  return {static_cast<uint8_t>(60 + rng.UniformInt(180)), static_cast<uint8_t>(60 + rng.UniformInt(180)),
          static_cast<uint8_t>(60 + rng.UniformInt(180))};
}

// Floor (1), ceiling (2) and walls (3..6) around `interior`, overlapping at the edges.
void AppendRoomSlabs(const Aabb& in, float w, int subdivisions, float jitter_m, uint64_t seed, SceneMesh* mesh) {
  const Vec3f& lo = in.min;
  const Vec3f& hi = in.max;
  const Aabb slabs[6] = {
      Box(lo.x - w, lo.y - w, lo.z - w, hi.x + w, lo.y, hi.z + w),  // floor
      Box(lo.x - w, hi.y, lo.z - w, hi.x + w, hi.y + w, hi.z + w),  // ceiling
      Box(lo.x - w, lo.y - w, lo.z - w, lo.x, hi.y + w, hi.z + w),  // wall at x min
      Box(hi.x, lo.y - w, lo.z - w, hi.x + w, hi.y + w, hi.z + w),  // wall at x max
      Box(lo.x - w, lo.y - w, lo.z - w, hi.x + w, hi.y + w, lo.z),  // wall at z min
      Box(lo.x - w, lo.y - w, hi.z, hi.x + w, hi.y + w, hi.z + w),  // wall at z max
  };
  const char* categories[6] = {"floor", "ceiling", "wall", "wall", "wall", "wall"};
  for (int i = 0; i < 6; ++i) {
    AppendBox(slabs[i], i + 1, ColorFor(seed, i + 1), mesh, subdivisions, jitter_m, seed);
    AddObject(i + 1, categories[i], mesh);
  }
}

}  // namespace

void AppendBox(const Aabb& box, int32_t object_id, std::array<uint8_t, 3> color, SceneMesh* mesh, int subdivisions,
               float jitter_m, uint64_t jitter_seed) {
  const Vec3f lo = box.min;
  const Vec3f s = box.max - box.min;
  const Face faces[6] = {
      {{lo.x, lo.y, lo.z}, {0, 0, s.z}, {0, s.y, 0}},       // -x
      {{box.max.x, lo.y, lo.z}, {0, s.y, 0}, {0, 0, s.z}},  // +x
      {{lo.x, lo.y, lo.z}, {s.x, 0, 0}, {0, 0, s.z}},       // -y
      {{lo.x, box.max.y, lo.z}, {0, 0, s.z}, {s.x, 0, 0}},  // +y
      {{lo.x, lo.y, lo.z}, {0, s.y, 0}, {s.x, 0, 0}},       // -z
      {{lo.x, lo.y, box.max.z}, {s.x, 0, 0}, {0, s.y, 0}},  // +z
  };
  const int n = std::max(1, subdivisions);
  for (const Face& f : faces) {
    const Vec3f normal = f.a.Cross(f.b);
    const float normal_len = normal.Norm();
    const Vec3f unit_normal = normal_len > 0 ? normal * (1.f / normal_len) : Vec3f{};
    const uint32_t base = static_cast<uint32_t>(mesh->vertices.size());
    // Keyed by the first vertex index, which is unique per face within a mesh.
    CounterRng rng(jitter_seed, HashString("box_jitter"), base);
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        Vec3f p = f.corner + f.a * (static_cast<float>(i) / n) + f.b * (static_cast<float>(j) / n);
        if (jitter_m > 0 && i > 0 && i < n && j > 0 && j < n) {
          p = p + unit_normal * static_cast<float>(rng.Uniform(-jitter_m, jitter_m));
        }
        mesh->vertices.push_back(p);
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const uint32_t v00 = base + j * (n + 1) + i;
        const uint32_t v10 = v00 + 1;
        const uint32_t v01 = v00 + (n + 1);
        const uint32_t v11 = v01 + 1;
        const uint32_t tris[6] = {v00, v10, v11, v00, v11, v01};
        mesh->indices.insert(mesh->indices.end(), tris, tris + 6);
        for (int t = 0; t < 2; ++t) {
          mesh->triangle_object.push_back(object_id);
          mesh->triangle_color.push_back(color);
        }
      }
    }
  }
}

void AddObject(int32_t id, const std::string& category, SceneMesh* mesh) {
  SceneObject object;
  object.id = id;
  object.category = category;
  mesh->objects.push_back(object);
}

void FinishObjects(SceneMesh* mesh) {
  std::sort(mesh->objects.begin(), mesh->objects.end(),
            [](const SceneObject& a, const SceneObject& b) { return a.id < b.id; });
  std::unordered_map<int32_t, size_t> index;
  for (size_t i = 0; i < mesh->objects.size(); ++i) index[mesh->objects[i].id] = i;
  std::vector<double> area(mesh->objects.size(), 0.0);
  std::vector<Vec3f> weighted(mesh->objects.size());
  for (size_t t = 0; t < mesh->NumTriangles(); ++t) {
    auto it = index.find(mesh->triangle_object[t]);
    if (it == index.end()) continue;
    const Vec3f& p0 = mesh->vertices[mesh->indices[3 * t]];
    const Vec3f& p1 = mesh->vertices[mesh->indices[3 * t + 1]];
    const Vec3f& p2 = mesh->vertices[mesh->indices[3 * t + 2]];
    SceneObject& object = mesh->objects[it->second];
    object.bounds.Extend(p0);
    object.bounds.Extend(p1);
    object.bounds.Extend(p2);
    const float a = 0.5f * (p1 - p0).Cross(p2 - p0).Norm();
    area[it->second] += a;
    weighted[it->second] = weighted[it->second] + (p0 + p1 + p2) * (a / 3.f);
  }
  for (size_t i = 0; i < mesh->objects.size(); ++i) {
    SceneObject& object = mesh->objects[i];
    object.centroid = area[i] > 0 ? weighted[i] * static_cast<float>(1.0 / area[i]) : object.bounds.Center();
  }
  mesh->bounds = Aabb();
  for (const Vec3f& v : mesh->vertices) mesh->bounds.Extend(v);
}

SceneMesh MakeBoxRoom(const Aabb& interior, float wall_m) {
  SceneMesh mesh;
  mesh.source_path = "<box room>";
  AppendRoomSlabs(interior, wall_m, 1, 0.f, 0, &mesh);
  FinishObjects(&mesh);
  return mesh;
}

SceneMesh MakeSyntheticApartment(const ApartmentOptions& options) {
  constexpr float kSizeM = 10.f;
  constexpr float kCeilingM = 2.6f;
  SceneMesh mesh;
  mesh.source_path = "<synthetic apartment seed " + std::to_string(options.seed) + ">";
  AppendRoomSlabs(Box(0, 0, 0, kSizeM, kCeilingM, kSizeM), 0.2f, options.subdivisions, options.jitter_m, options.seed,
                  &mesh);

  // Interior walls, 0.1 m thick, with 1 m door gaps: x = 4 (three segments), z = 5 west of it (two),
  // z = 6 east of it (two) and a short wall piece at x = 7 in the south-east room.
  const std::vector<Aabb> walls = {
      Box(3.95f, 0, 0, 4.05f, kCeilingM, 2),        Box(3.95f, 0, 3, 4.05f, kCeilingM, 7),
      Box(3.95f, 0, 8, 4.05f, kCeilingM, 10),       Box(0, 0, 4.95f, 1.5f, kCeilingM, 5.05f),
      Box(2.5f, 0, 4.95f, 3.95f, kCeilingM, 5.05f), Box(4.05f, 0, 5.95f, 6, kCeilingM, 6.05f),
      Box(7, 0, 5.95f, kSizeM, kCeilingM, 6.05f),   Box(6.95f, 0, 0, 7.05f, kCeilingM, 3),
  };
  int32_t id = 7;
  for (const Aabb& wall : walls) {
    AppendBox(wall, id, ColorFor(options.seed, id), &mesh, options.subdivisions, options.jitter_m, options.seed);
    AddObject(id, "wall", &mesh);
    ++id;
  }

  static const char* kSmall[] = {"chair", "table", "sofa", "bed", "toilet", "plant", "tv_monitor", "stool"};
  std::vector<Aabb> placed;
  for (int i = 0; i < options.furniture; ++i) {
    CounterRng rng(options.seed, HashString("apartment_furniture"), static_cast<uint64_t>(i));
    const bool tall = rng.Uniform() < 0.2;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const float w = static_cast<float>(tall ? rng.Uniform(0.5, 1.2) : rng.Uniform(0.4, 1.8));
      const float d = static_cast<float>(tall ? rng.Uniform(0.4, 0.6) : rng.Uniform(0.4, 1.2));
      const float h = static_cast<float>(tall ? rng.Uniform(1.5, 2.2) : rng.Uniform(0.4, 1.0));
      const float x = static_cast<float>(rng.Uniform(0.05, kSizeM - 0.05 - w));
      const float z = static_cast<float>(rng.Uniform(0.05, kSizeM - 0.05 - d));
      const Aabb box = Box(x, 0, z, x + w, h, z + d);
      bool free = true;
      for (const Aabb& wall : walls) free = free && !Overlaps(box, wall, 0.05f);
      for (const Aabb& other : placed) free = free && !Overlaps(box, other, 0.2f);
      if (!free) continue;
      const int32_t object_id = 100 + i;
      AppendBox(box, object_id, ColorFor(options.seed, object_id), &mesh, options.subdivisions, options.jitter_m,
                options.seed);
      AddObject(object_id, tall ? "cabinet" : kSmall[rng.UniformInt(8)], &mesh);
      placed.push_back(box);
      break;
    }
  }
  FinishObjects(&mesh);
  return mesh;
}

std::vector<AgentPose> SampleViewPoses(const RenderScene& scene, float floor_y, int count, uint64_t seed) {
  constexpr float kClearanceM = 0.25f;
  constexpr float kProbeHeightsM[] = {0.1f, 0.5f, 0.85f};
  const SceneMesh& mesh = scene.mesh();
  // A hit is "outside" when the ray meets the triangle's front face.
  auto front_face = [&](const RenderScene::Hit& hit, const Vec3f& dir) {
    const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(hit.triangle)];
    const Vec3f& p0 = mesh.vertices[tri[0]];
    const Vec3f n = (mesh.vertices[tri[1]] - p0).Cross(mesh.vertices[tri[2]] - p0);
    return n.Dot(dir) < 0.f;
  };
  std::vector<AgentPose> poses;
  for (int attempt = 0; attempt < 200 * count && static_cast<int>(poses.size()) < count; ++attempt) {
    CounterRng rng(seed, HashString("view_pose"), static_cast<uint64_t>(attempt));
    const float x = static_cast<float>(rng.Uniform(mesh.bounds.min.x, mesh.bounds.max.x));
    const float z = static_cast<float>(rng.Uniform(mesh.bounds.min.z, mesh.bounds.max.z));
    const float yaw = static_cast<float>(rng.Uniform(0.0, 2.0 * M_PI));
    // The floor must be right below, seen from above.
    const Vec3f down{0, -1, 0};
    const RenderScene::Hit floor = scene.CastRay({x, floor_y + 0.5f, z}, down, 1.f);
    if (!floor.hit || std::fabs(floor.t - 0.5f) > 0.02f || !front_face(floor, down)) continue;
    bool free = true;
    for (float h : kProbeHeightsM) {
      for (int k = 0; k < 8 && free; ++k) {
        const float angle = static_cast<float>(k * M_PI / 4);
        const Vec3f dir{std::cos(angle), 0, std::sin(angle)};
        const RenderScene::Hit hit = scene.CastRay({x, floor_y + h, z}, dir);
        free = !hit.hit || (hit.t >= kClearanceM && front_face(hit, dir));
      }
    }
    if (!free) continue;
    AgentPose pose;
    pose.position = {x, floor_y, z};
    pose.yaw_rad = yaw;
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace bn
