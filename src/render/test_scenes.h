#pragma once
// Synthetic scenes built in code: analytic fixtures for the renderer tests and the benchmark apartment used
// by `batchnav bench sensor` until procedural houses are available. All geometry is closed boxes with
// counter-clockwise outward faces, so a ray that hits a back face started inside a solid.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/core/vec.h"
#include "src/render/renderer.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// Appends the 12+ triangles of an axis-aligned box with outward faces, each face split into
// subdivisions x subdivisions quads. With jitter_m > 0 the interior grid vertices of each face move along
// its normal by a uniform offset in [-jitter_m, jitter_m] (keyed by jitter_seed), so the box stays crack-free.
void AppendBox(const Aabb& box, int32_t object_id, std::array<uint8_t, 3> color, SceneMesh* mesh, int subdivisions = 1,
               float jitter_m = 0.f, uint64_t jitter_seed = 0);

// Registers object `id` in mesh->objects (bounds and centroid are filled in by FinishObjects).
void AddObject(int32_t id, const std::string& category, SceneMesh* mesh);

// Sorts mesh->objects by id and computes each object's bounds and area-weighted centroid from its
// triangles, and mesh->bounds from all vertices.
void FinishObjects(SceneMesh* mesh);

// A closed room: six slabs of thickness wall_m around `interior` (floor id 1, ceiling id 2, walls 3..6,
// x-min, x-max, z-min, z-max). The slabs overlap at the edges, so every interior face is an exact plane.
SceneMesh MakeBoxRoom(const Aabb& interior, float wall_m = 0.1f);

struct ApartmentOptions {
  uint64_t seed = 1;
  int subdivisions = 3;  // per box face; 3 gives 6,696 triangles
  float jitter_m = 0.005f;
  int furniture = 48;
};

// A 10 m x 10 m apartment (x, z in [0, 10], floor at y = 0, ceiling 2.6 m): floor, ceiling and 4 outer
// slabs, 8 interior wall segments with door gaps, and `furniture` boxes (80 % 0.4-1.0 m tall, 20 % 1.5-2.2 m
// wardrobes) with object categories. Deterministic in options.seed.
SceneMesh MakeSyntheticApartment(const ApartmentOptions& options = {});

// `count` agent poses on the floor plane y = floor_y with at least 0.25 m of free space around the agent
// (horizontal probe rays at several heights hit only front faces, no nearer than that) and uniform yaw.
// Works on any closed, consistently wound mesh; deterministic in seed. Returns fewer poses when 200 * count
// attempts do not find enough.
std::vector<AgentPose> SampleViewPoses(const RenderScene& scene, float floor_y, int count, uint64_t seed);

}  // namespace bn
