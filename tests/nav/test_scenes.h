#pragma once
// Hand-built scene meshes for the navmesh tests (y up, metres). Floors are quads facing +y; walls and
// obstacles are closed boxes.
#include <string>

#include "src/scene/scene_mesh.h"

namespace bn::test {

class MeshBuilder {
 public:
  // Horizontal floor over [x0, x1] x [z0, z1] at height y, facing up.
  void Floor(float x0, float z0, float x1, float z1, float y = 0.f);
  // Closed axis-aligned box.
  void Box(const Vec3f& min, const Vec3f& max);
  // A quad a-b-c-d (counter-clockwise seen from the side it faces).
  void Quad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d);
  SceneMesh Finish(const std::string& name);

 private:
  SceneMesh mesh_;
};

// 10 x 10 m floor at y = 0 over [0, 10]^2.
SceneMesh FloorScene();
// Floor [0, 10] x [0, 6]; a 0.2 m wall at x = 4.9..5.1 (2.5 m high) with a 1 m door at z = 2.5..3.5.
SceneMesh TwoRoomScene();
constexpr float kDoorZ0 = 2.5f, kDoorZ1 = 3.5f, kWallX0 = 4.9f, kWallX1 = 5.1f;
// 10 x 10 m floor with a 2 x 2 x 2 m box in the middle ([4, 6] x [4, 6]).
SceneMesh BoxObstacleScene();
// Two 4 x 4 m floors 2 m apart: [0, 4] x [0, 4] and [6, 10] x [0, 4].
SceneMesh TwoFloorScene();
// A 10 x 10 m house: outer walls, four rooms joined by four doors, and a few furniture boxes.
SceneMesh HouseScene();
// A 60 degree ramp and walls only: nothing walkable for a 45 degree agent.
SceneMesh SteepScene();

}  // namespace bn::test
