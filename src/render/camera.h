#pragma once
// The agent's pinhole depth/semantic/RGB camera (Habitat convention) and its intrinsics.
// Header-only and free of Embree, so mapping code can back-project with exactly the renderer's model.
#include <cmath>

#include "src/core/agent.h"
#include "src/core/status.h"
#include "src/core/vec.h"

namespace bn {

struct CameraSpec {
  int width = 640;           // pixels
  int height = 480;          // pixels
  float hfov_deg = 79.f;     // horizontal field of view; square pixels, so the vertical one follows
  float height_m = 0.88f;    // camera above the agent base
  float min_depth_m = 0.5f;  // hits nearer than this read min_depth_m
  float max_depth_m = 5.0f;  // hits farther than this read max_depth_m; misses read 0
};

// The camera.* keys' ranges and rule (CameraSpecKeys().Check): InvalidArgument naming the key, e.g.
// "camera.width = 0 is out of range: must be in [1, 8192]".
Status ValidateCamera(const CameraSpec& camera);

template <class S>
class KeyTable;
// camera.*
const KeyTable<CameraSpec>& CameraSpecKeys();

// Pixel (row r, column c), row 0 at the top, sees the camera-frame direction
//   ((c - cx) / f, (cy - r) / f, -1)        (+x right, +y up, looking along -z)
// so a pixel with z-depth d back-projects to (x, y_up, -d) = ((c - cx) d / f, ((H-1-r) - cy) d / f, -d),
// the seed code's convention (seed-code-facts.md §2). Pixel centres sit on integer coordinates.
struct CameraIntrinsics {
  float f_px = 0;  // fx = fy = (W/2) / tan(HFOV/2)
  float cx = 0;    // (W - 1) / 2
  float cy = 0;    // (H - 1) / 2
};

inline CameraIntrinsics IntrinsicsOf(const CameraSpec& camera) {
  const double half_fov_rad = 0.5 * static_cast<double>(camera.hfov_deg) * M_PI / 180.0;
  CameraIntrinsics k;
  k.f_px = static_cast<float>(0.5 * camera.width / std::tan(half_fov_rad));
  k.cx = 0.5f * static_cast<float>(camera.width - 1);
  k.cy = 0.5f * static_cast<float>(camera.height - 1);
  return k;
}

// World-frame camera position of an agent pose: the base plus (0, height_m, 0).
inline Vec3f CameraPositionOf(const CameraSpec& camera, const AgentPose& pose) {
  return {pose.position.x, pose.position.y + camera.height_m, pose.position.z};
}

}  // namespace bn
