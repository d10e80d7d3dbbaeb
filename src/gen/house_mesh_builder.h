#pragma once
// Appends simple solids (boxes, cylinders, ellipsoids) to a SceneMesh, each triangle tagged with the
// current object id and a flat colour. Every face gets its own vertices, so a vertex belongs to exactly
// one colour and one object (the glTF writers rely on that for flat per-vertex colours).
// Used by the house generator only.
#include <array>
#include <cstdint>

#include "src/core/vec.h"
#include "src/scene/scene_mesh.h"

namespace bn::house {

using Rgb = std::array<uint8_t, 3>;

// Local frame of one piece of furniture: origin on its support surface at the centre of its footprint,
// local +x along its width, local +z towards its front, +y up. `quarter_turns` (0..3) rotates it about +y;
// the front then faces +z, +x, -z, -x in the world.
struct Frame {
  Vec3f origin;
  int quarter_turns = 0;
  Vec3f ToWorld(const Vec3f& p) const;
  Vec3f DirToWorld(const Vec3f& d) const;
};

enum class Axis { kX = 0, kY = 1, kZ = 2 };

class MeshBuilder {
 public:
  explicit MeshBuilder(SceneMesh* mesh) : mesh_(mesh) {}

  void SetObject(int32_t id) { object_ = id; }
  // Detail (HM3D-sized meshes for benchmarks): > 0 splits every quad into a grid of cells with edges of at
  // most max_edge_m and gives curved parts at least one segment per max_edge_m of circumference (up to
  // kMaxDetailSegments). 0 (the default) builds the plain shapes.
  void SetDetail(float max_edge_m) { max_edge_m_ = max_edge_m; }
  void SetFrame(const Frame& frame) { frame_ = frame; }
  const Frame& frame() const { return frame_; }

  // Face bits for Box(..., skip): faces listed are not emitted (hidden faces against a wall or floor).
  enum Face : int { kNegX = 1, kPosX = 2, kNegY = 4, kPosY = 8, kNegZ = 16, kPosZ = 32 };

  // Axis-aligned box in the local frame.
  void Box(const Vec3f& lo, const Vec3f& hi, const Rgb& color, int skip = 0);
  // Four corners of a planar quad in the local frame; winding is fixed so the front faces `normal`.
  void Quad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, const Vec3f& normal, const Rgb& color);
  // Elliptic cylinder along `axis`: `base` is the centre of the low end, `length` its extent along the
  // axis, r0/r1 the radii along the two other axes (in x,y,z order). With caps on both ends.
  void Cylinder(const Vec3f& base, Axis axis, float length, float r0, float r1, int sides, const Rgb& color);
  // Truncated cone along +y: radius r_bottom at base, r_top at base + height.
  void Cone(const Vec3f& base, float height, float r_bottom, float r_top, int sides, const Rgb& color);
  // Ellipsoid as a UV sphere.
  void Ellipsoid(const Vec3f& center, const Vec3f& radii, int slices, int stacks, const Rgb& color);

 private:
  void Triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Rgb& color);  // world coords
  // Segments for a curved part of radius r with `segments` plain segments (more with detail).
  int Segments(int segments, float radius) const;

  SceneMesh* mesh_;
  int32_t object_ = -1;
  Frame frame_;
  float max_edge_m_ = 0;
};

constexpr int kMaxDetailSegments = 128;

// Recomputes mesh.bounds and every object's bounds and area-weighted centroid from its triangles.
// Objects without triangles keep an empty box and a zero centroid.
void FinalizeObjectGeometry(SceneMesh* mesh);

}  // namespace bn::house
