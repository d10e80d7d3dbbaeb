#include "tests/nav/test_scenes.h"

namespace bn::test {

void MeshBuilder::Quad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d) {
  const uint32_t base = static_cast<uint32_t>(mesh_.vertices.size());
  for (const Vec3f& v : {a, b, c, d}) {
    mesh_.vertices.push_back(v);
    mesh_.bounds.Extend(v);
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh_.indices.push_back(base + i);
  for (int t = 0; t < 2; ++t) {
    mesh_.triangle_object.push_back(-1);
    mesh_.triangle_color.push_back({200, 200, 200});
  }
}

void MeshBuilder::Floor(float x0, float z0, float x1, float z1, float y) {
  Quad({x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0});
}

void MeshBuilder::Box(const Vec3f& lo, const Vec3f& hi) {
  const Vec3f p000{lo.x, lo.y, lo.z}, p001{lo.x, lo.y, hi.z}, p010{lo.x, hi.y, lo.z}, p011{lo.x, hi.y, hi.z};
  const Vec3f p100{hi.x, lo.y, lo.z}, p101{hi.x, lo.y, hi.z}, p110{hi.x, hi.y, lo.z}, p111{hi.x, hi.y, hi.z};
  Quad(p010, p011, p111, p110);  // top (+y)
  Quad(p000, p100, p101, p001);  // bottom (-y)
  Quad(p000, p001, p011, p010);  // -x
  Quad(p100, p110, p111, p101);  // +x
  Quad(p000, p010, p110, p100);  // -z
  Quad(p001, p101, p111, p011);  // +z
}

SceneMesh MeshBuilder::Finish(const std::string& name) {
  mesh_.source_path = name;
  SceneMesh out = std::move(mesh_);
  mesh_ = SceneMesh();
  return out;
}

SceneMesh FloorScene() {
  MeshBuilder b;
  b.Floor(0, 0, 10, 10);
  return b.Finish("floor");
}

SceneMesh TwoRoomScene() {
  MeshBuilder b;
  b.Floor(0, 0, 10, 6);
  b.Box({kWallX0, 0, 0}, {kWallX1, 2.5f, kDoorZ0});
  b.Box({kWallX0, 0, kDoorZ1}, {kWallX1, 2.5f, 6});
  return b.Finish("two_rooms");
}

SceneMesh BoxObstacleScene() {
  MeshBuilder b;
  b.Floor(0, 0, 10, 10);
  b.Box({4, 0, 4}, {6, 2, 6});
  return b.Finish("box_obstacle");
}

SceneMesh TwoFloorScene() {
  MeshBuilder b;
  b.Floor(0, 0, 4, 4);
  b.Floor(6, 0, 10, 4);
  return b.Finish("two_floors");
}

SceneMesh HouseScene() {
  MeshBuilder b;
  const float h = 2.5f, t = 0.1f;
  b.Floor(0, 0, 10, 10);
  // Outer walls.
  b.Box({-t, 0, -t}, {10 + t, h, 0});
  b.Box({-t, 0, 10}, {10 + t, h, 10 + t});
  b.Box({-t, 0, 0}, {0, h, 10});
  b.Box({10, 0, 0}, {10 + t, h, 10});
  // Wall at x = 5 with doors at z in [2, 3] and [7, 8].
  b.Box({5 - t, 0, 0}, {5 + t, h, 2});
  b.Box({5 - t, 0, 3}, {5 + t, h, 7});
  b.Box({5 - t, 0, 8}, {5 + t, h, 10});
  // Wall at z = 5, doors at x in [2, 3] (west) and [7.5, 8.5] (east).
  b.Box({0, 0, 5 - t}, {2, h, 5 + t});
  b.Box({3, 0, 5 - t}, {5 - t, h, 5 + t});
  b.Box({5 + t, 0, 5 - t}, {7.5f, h, 5 + t});
  b.Box({8.5f, 0, 5 - t}, {10, h, 5 + t});
  // Furniture: a bed, a table, a sofa, a cabinet.
  b.Box({0.5f, 0, 0.5f}, {2.5f, 0.5f, 2.0f});
  b.Box({6.5f, 0, 1.5f}, {8.0f, 0.75f, 2.5f});
  b.Box({1.0f, 0, 8.8f}, {3.5f, 0.8f, 9.7f});
  b.Box({9.2f, 0, 6.0f}, {9.9f, 1.8f, 7.5f});
  return b.Finish("house");
}

SceneMesh SteepScene() {
  MeshBuilder b;
  // Rises 60 degrees: tan(60) = 1.732 m per metre.
  b.Quad({0, 0, 0}, {0, 0, 4}, {2, 3.464f, 4}, {2, 3.464f, 0});
  b.Box({3, 0, 0}, {3.2f, 2.5f, 4});
  return b.Finish("steep");
}

}  // namespace bn::test
