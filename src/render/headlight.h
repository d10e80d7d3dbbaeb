#pragma once
// The renderer's headlight shading (a Lambert term with ambient, lit from the camera), shared by its per-pixel
// path and its per-packet lanes (headlight.cpp), which must give the same bytes.
#include <cmath>
#include <cstdint>

namespace bn {

constexpr float kHeadlightAmbient = 0.25f;  // ambient + (1 - ambient) * |cos(normal, view ray)|

// The factor of a hit on a triangle with unit normal n (zero: degenerate, shaded as if facing the camera) along
// the ray direction. No short-circuit, so that a loop over lanes vectorises (a && chain makes the later compares
// conditional loads). The fmas are spelled out as GCC contracts Vec3f's dot products in scalar code (the x
// product fused onto the y product, then z); vector code contracts in another order, which moves RGB bytes.
inline float HeadlightShade(float nx, float ny, float nz, float dir_x, float dir_y, float dir_z) {
  const bool degenerate = (nx == 0.f) & (ny == 0.f) & (nz == 0.f);
  const float dot = std::fma(nz, dir_z, std::fma(nx, dir_x, ny * dir_y));
  const float length2 = std::fma(dir_z, dir_z, std::fma(dir_x, dir_x, dir_y * dir_y));
  const float cos_angle = degenerate ? 1.f : std::fabs(dot) / std::sqrt(length2);
  return std::fma(1.f - kHeadlightAmbient, cos_angle, kHeadlightAmbient);
}

// One shaded channel: base * shade + 0.5 truncated and clamped. The sum is at least 0.5, so truncating before
// the clamp gives the same byte as clamping the float first, without a branch.
inline uint32_t ShadedChannel(uint32_t base, float shade) {
  const int v = static_cast<int>(std::fma(static_cast<float>(base), shade, 0.5f));
  return static_cast<uint32_t>(v < 255 ? v : 255);
}

// Packed colours (r | g << 8 | b << 16) of n lanes: out[i] = colour[i] shaded by the lane's normal and ray
// direction, channel by channel as ShadedChannel. Compiled without errno and trap semantics so that it
// vectorises (square root included); the values are IEEE's either way.
void ShadeHeadlightLanes(int n, const float* nx, const float* ny, const float* nz, const float* dir_x,
                         const float* dir_y, const float* dir_z, const uint32_t* color, uint32_t* out);

}  // namespace bn
