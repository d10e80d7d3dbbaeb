#include "src/gen/house_mesh_builder.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bn::house {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// cos/sin of quarter turns, exact (no trigonometry) so positions are bit-identical across platforms.
constexpr int kCos[4] = {1, 0, -1, 0};
constexpr int kSin[4] = {0, 1, 0, -1};

}  // namespace

Vec3f Frame::DirToWorld(const Vec3f& d) const {
  const int q = quarter_turns & 3;
  // Rotation about +y by q * 90 degrees: local +z maps to +x for q = 1.
  return {d.x * kCos[q] + d.z * kSin[q], d.y, -d.x * kSin[q] + d.z * kCos[q]};
}

Vec3f Frame::ToWorld(const Vec3f& p) const { return origin + DirToWorld(p); }

void MeshBuilder::Triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Rgb& color) {
  const uint32_t base = static_cast<uint32_t>(mesh_->vertices.size());
  mesh_->vertices.push_back(a);
  mesh_->vertices.push_back(b);
  mesh_->vertices.push_back(c);
  mesh_->indices.insert(mesh_->indices.end(), {base, base + 1, base + 2});
  mesh_->triangle_object.push_back(object_);
  mesh_->triangle_color.push_back(color);
}

void MeshBuilder::Quad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, const Vec3f& normal,
                       const Rgb& color) {
  Vec3f wa = frame_.ToWorld(a), wb = frame_.ToWorld(b), wc = frame_.ToWorld(c), wd = frame_.ToWorld(d);
  const Vec3f wn = frame_.DirToWorld(normal);
  if ((wb - wa).Cross(wc - wa).Dot(wn) < 0) {
    std::swap(wb, wd);  // reverse the winding: a, d, c, b
  }
  // Quads share vertices between their two triangles (same colour, same object).
  const uint32_t base = static_cast<uint32_t>(mesh_->vertices.size());
  if (max_edge_m_ <= 0) {
    mesh_->vertices.insert(mesh_->vertices.end(), {wa, wb, wc, wd});
    mesh_->indices.insert(mesh_->indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    mesh_->triangle_object.insert(mesh_->triangle_object.end(), {object_, object_});
    mesh_->triangle_color.insert(mesh_->triangle_color.end(), {color, color});
    return;
  }
  // Detail: an nu x nv grid over the (bilinear) quad, sharing the grid's vertices, each cell two triangles
  // wound like the quad.
  auto cells = [&](float length) {
    return std::clamp(static_cast<int>(std::ceil(length / max_edge_m_)), 1, 4 * kMaxDetailSegments);
  };
  const int nu = cells(std::max((wb - wa).Norm(), (wc - wd).Norm()));
  const int nv = cells(std::max((wd - wa).Norm(), (wc - wb).Norm()));
  for (int j = 0; j <= nv; ++j) {
    const float v = static_cast<float>(j) / static_cast<float>(nv);
    const Vec3f left = wa + (wd - wa) * v, right = wb + (wc - wb) * v;
    for (int i = 0; i <= nu; ++i)
      mesh_->vertices.push_back(left + (right - left) * (static_cast<float>(i) / static_cast<float>(nu)));
  }
  const uint32_t row = static_cast<uint32_t>(nu + 1);
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const uint32_t p00 = base + static_cast<uint32_t>(j) * row + static_cast<uint32_t>(i), p10 = p00 + 1,
                     p11 = p10 + row, p01 = p00 + row;
      mesh_->indices.insert(mesh_->indices.end(), {p00, p10, p11, p00, p11, p01});
    }
  }
  const size_t triangles = 2 * static_cast<size_t>(nu) * static_cast<size_t>(nv);
  mesh_->triangle_object.insert(mesh_->triangle_object.end(), triangles, object_);
  mesh_->triangle_color.insert(mesh_->triangle_color.end(), triangles, color);
}

int MeshBuilder::Segments(int segments, float radius) const {
  if (max_edge_m_ <= 0) return segments;
  const int detailed = static_cast<int>(std::ceil(2 * kPi * radius / max_edge_m_));
  return std::max(segments, std::min(detailed, kMaxDetailSegments));
}

void MeshBuilder::Box(const Vec3f& lo, const Vec3f& hi, const Rgb& color, int skip) {
  const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  if (!(skip & kNegX)) Quad({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, {-1, 0, 0}, color);
  if (!(skip & kPosX)) Quad({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, {1, 0, 0}, color);
  if (!(skip & kNegY)) Quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, {0, -1, 0}, color);
  if (!(skip & kPosY)) Quad({x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {0, 1, 0}, color);
  if (!(skip & kNegZ)) Quad({x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, {0, 0, -1}, color);
  if (!(skip & kPosZ)) Quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, {0, 0, 1}, color);
}

void MeshBuilder::Cylinder(const Vec3f& base, Axis axis, float length, float r0, float r1, int sides,
                           const Rgb& color) {
  // Local basis: u, v span the cross-section, w is the axis.
  sides = Segments(sides, std::max(r0, r1));
  Vec3f u, v, w;
  switch (axis) {
    case Axis::kX:
      u = {0, 1, 0};
      v = {0, 0, 1};
      w = {1, 0, 0};
      break;
    case Axis::kY:
      u = {1, 0, 0};
      v = {0, 0, 1};
      w = {0, 1, 0};
      break;
    case Axis::kZ:
      u = {1, 0, 0};
      v = {0, 1, 0};
      w = {0, 0, 1};
      break;
  }
  std::vector<Vec3f> ring(sides);
  for (int i = 0; i < sides; ++i) {
    const float a = 2 * kPi * static_cast<float>(i) / static_cast<float>(sides);
    ring[i] = u * (r0 * std::cos(a)) + v * (r1 * std::sin(a));
  }
  const Vec3f top = base + w * length;
  for (int i = 0; i < sides; ++i) {
    const int j = (i + 1) % sides;
    const Vec3f mid = (ring[i] + ring[j]) * 0.5f;
    Quad(base + ring[i], base + ring[j], top + ring[j], top + ring[i], mid, color);
  }
  // Caps as triangle fans with the outward winding fixed by the quad helper's rule.
  const Vec3f wn = frame_.DirToWorld(w);
  for (int i = 1; i + 1 < sides; ++i) {
    Vec3f a = frame_.ToWorld(top + ring[0]), b = frame_.ToWorld(top + ring[i]), c = frame_.ToWorld(top + ring[i + 1]);
    if ((b - a).Cross(c - a).Dot(wn) < 0) std::swap(b, c);
    Triangle(a, b, c, color);
    a = frame_.ToWorld(base + ring[0]), b = frame_.ToWorld(base + ring[i]), c = frame_.ToWorld(base + ring[i + 1]);
    if ((b - a).Cross(c - a).Dot(wn) > 0) std::swap(b, c);
    Triangle(a, b, c, color);
  }
}

void MeshBuilder::Cone(const Vec3f& base, float height, float r_bottom, float r_top, int sides, const Rgb& color) {
  sides = Segments(sides, std::max(r_bottom, r_top));
  const Vec3f top = base + Vec3f{0, height, 0};
  for (int i = 0; i < sides; ++i) {
    const float a0 = 2 * kPi * static_cast<float>(i) / static_cast<float>(sides);
    const float a1 = 2 * kPi * static_cast<float>(i + 1) / static_cast<float>(sides);
    const Vec3f d0{std::cos(a0), 0, std::sin(a0)}, d1{std::cos(a1), 0, std::sin(a1)};
    const Vec3f outward = (d0 + d1) * 0.5f + Vec3f{0, (r_bottom - r_top) / std::max(height, 1e-3f), 0};
    Quad(base + d0 * r_bottom, base + d1 * r_bottom, top + d1 * r_top, top + d0 * r_top, outward, color);
  }
  const Vec3f up{0, 1, 0};
  const Vec3f wn = frame_.DirToWorld(up);
  for (int i = 1; i + 1 < sides; ++i) {
    auto ring = [&](float r, int k) {
      const float a = 2 * kPi * static_cast<float>(k) / static_cast<float>(sides);
      return Vec3f{std::cos(a) * r, 0, std::sin(a) * r};
    };
    Vec3f a = frame_.ToWorld(top + ring(r_top, 0)), b = frame_.ToWorld(top + ring(r_top, i)),
          c = frame_.ToWorld(top + ring(r_top, i + 1));
    if ((b - a).Cross(c - a).Dot(wn) < 0) std::swap(b, c);
    if (r_top > 0) Triangle(a, b, c, color);
    a = frame_.ToWorld(base + ring(r_bottom, 0)), b = frame_.ToWorld(base + ring(r_bottom, i)),
    c = frame_.ToWorld(base + ring(r_bottom, i + 1));
    if ((b - a).Cross(c - a).Dot(wn) > 0) std::swap(b, c);
    Triangle(a, b, c, color);
  }
}

void MeshBuilder::Ellipsoid(const Vec3f& center, const Vec3f& radii, int slices, int stacks, const Rgb& color) {
  const float radius = std::max({radii.x, radii.y, radii.z});
  slices = Segments(slices, radius);
  stacks = std::max(stacks, Segments(stacks, radius) / 2);
  auto point = [&](int i, int j) {
    const float theta = kPi * static_cast<float>(j) / static_cast<float>(stacks);  // 0 = top
    const float phi = 2 * kPi * static_cast<float>(i) / static_cast<float>(slices);
    return Vec3f{radii.x * std::sin(theta) * std::cos(phi), radii.y * std::cos(theta),
                 radii.z * std::sin(theta) * std::sin(phi)};
  };
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const Vec3f p00 = point(i, j), p10 = point(i + 1, j), p01 = point(i, j + 1), p11 = point(i + 1, j + 1);
      const Vec3f outward = (p00 + p10 + p01 + p11) * 0.25f;
      if (j == 0) {  // top cap: p00 == p10 (the pole)
        Vec3f a = frame_.ToWorld(center + p00), b = frame_.ToWorld(center + p01), c = frame_.ToWorld(center + p11);
        if ((b - a).Cross(c - a).Dot(frame_.DirToWorld(outward)) < 0) std::swap(b, c);
        Triangle(a, b, c, color);
      } else if (j == stacks - 1) {  // bottom cap: p01 == p11
        Vec3f a = frame_.ToWorld(center + p00), b = frame_.ToWorld(center + p10), c = frame_.ToWorld(center + p01);
        if ((b - a).Cross(c - a).Dot(frame_.DirToWorld(outward)) < 0) std::swap(b, c);
        Triangle(a, b, c, color);
      } else {
        Quad(center + p00, center + p10, center + p11, center + p01, outward, color);
      }
    }
  }
}

void FinalizeObjectGeometry(SceneMesh* mesh) {
  mesh->bounds = Aabb{};
  for (const Vec3f& v : mesh->vertices) mesh->bounds.Extend(v);
  std::vector<double> area(mesh->objects.size(), 0.0);
  std::vector<std::array<double, 3>> moment(mesh->objects.size(), {0, 0, 0});
  for (auto& o : mesh->objects) {
    o.bounds = Aabb{};
    o.centroid = {};
  }
  // Objects are sorted by id; look ids up by binary search once per run of equal ids.
  int32_t last_id = INT32_MIN;
  long last_index = -1;
  const size_t triangles = mesh->NumTriangles();
  for (size_t t = 0; t < triangles; ++t) {
    const int32_t id = mesh->triangle_object[t];
    if (id != last_id) {
      last_id = id;
      const SceneObject* o = mesh->FindObject(id);
      last_index = o ? static_cast<long>(o - mesh->objects.data()) : -1;
    }
    if (last_index < 0) continue;
    const Vec3f& a = mesh->vertices[mesh->indices[3 * t]];
    const Vec3f& b = mesh->vertices[mesh->indices[3 * t + 1]];
    const Vec3f& c = mesh->vertices[mesh->indices[3 * t + 2]];
    SceneObject& o = mesh->objects[last_index];
    o.bounds.Extend(a);
    o.bounds.Extend(b);
    o.bounds.Extend(c);
    const double w = 0.5 * (b - a).Cross(c - a).Norm();
    area[last_index] += w;
    moment[last_index][0] += w * (a.x + b.x + c.x) / 3.0;
    moment[last_index][1] += w * (a.y + b.y + c.y) / 3.0;
    moment[last_index][2] += w * (a.z + b.z + c.z) / 3.0;
  }
  for (size_t i = 0; i < mesh->objects.size(); ++i) {
    if (area[i] > 0) {
      mesh->objects[i].centroid = {static_cast<float>(moment[i][0] / area[i]),
                                   static_cast<float>(moment[i][1] / area[i]),
                                   static_cast<float>(moment[i][2] / area[i])};
    }
  }
}

}  // namespace bn::house
