#pragma once
// Small value types shared by every module's public headers (no third-party types there).
#include <cmath>
#include <cstdint>

namespace bn {

struct Vec3f {
  float x = 0, y = 0, z = 0;
  Vec3f operator+(const Vec3f& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3f operator-(const Vec3f& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
  float Dot(const Vec3f& o) const { return x * o.x + y * o.y + z * o.z; }
  Vec3f Cross(const Vec3f& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
  float Norm() const { return std::sqrt(Dot(*this)); }
  bool operator==(const Vec3f& o) const { return x == o.x && y == o.y && z == o.z; }
};

inline float Distance(const Vec3f& a, const Vec3f& b) { return (a - b).Norm(); }

struct Aabb {
  Vec3f min{INFINITY, INFINITY, INFINITY};
  Vec3f max{-INFINITY, -INFINITY, -INFINITY};
  void Extend(const Vec3f& p) {
    min = {std::fmin(min.x, p.x), std::fmin(min.y, p.y), std::fmin(min.z, p.z)};
    max = {std::fmax(max.x, p.x), std::fmax(max.y, p.y), std::fmax(max.z, p.z)};
  }
  bool Empty() const { return !(min.x <= max.x); }
  Vec3f Center() const { return (min + max) * 0.5f; }
};

}  // namespace bn
