#pragma once
// The "sense" stage: Embree scenes built from SceneMesh and a batch renderer that turns N agent poses into
// N depth / semantic-id / RGB images per call. Embree stays inside renderer.cpp.
//
// Thread-safety: a RenderScene is immutable after Build and may be queried from any thread.
// BatchRenderer::Render parallelises internally (bn::ParallelFor over (slot, tile row)); call it from one
// thread at a time. Its output buffers are reused by every call.
#include <cstdint>
#include <memory>
#include <vector>

#include "src/core/agent.h"
#include "src/core/status.h"
#include "src/core/vec.h"
#include "src/render/camera.h"
#include "src/scene/scene_mesh.h"

namespace bn {

// One Embree scene per loaded SceneMesh, shared read-only by every episode in that scene.
class RenderScene {
 public:
  // Validates the mesh (index range, per-triangle array sizes, texture references; errors name
  // mesh->source_path) and builds the BVH.
  static Result<std::shared_ptr<const RenderScene>> Build(std::shared_ptr<const SceneMesh> mesh);
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  struct Hit {
    bool hit = false;
    float t = 0;             // ray parameter of the hit, in units of |dir|
    int32_t triangle = -1;   // triangle index into the mesh, -1 on a miss
    int32_t object_id = -1;  // mesh.triangle_object[triangle], -1 on a miss or an unlabeled triangle
    Vec3f point;             // origin + t * dir
  };
  // Nearest hit with t in [0, t_max]; dir need not be unit length. Thread-safe.
  Hit CastRay(const Vec3f& origin, const Vec3f& dir, float t_max = INFINITY) const;
  // True when a triangle crosses the segment from -> to. A hit within 1 mm of `to` does not count, so `to`
  // may lie on the surface being tested for visibility. Thread-safe.
  bool Occluded(const Vec3f& from, const Vec3f& to) const;

  const SceneMesh& mesh() const;
  const std::shared_ptr<const SceneMesh>& mesh_ptr() const;

 private:
  RenderScene();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend class BatchRenderer;
};

enum class SensorMode {
  kPacket,  // coherent 16-wide (4x4 tile) or 8-wide (4x2) Embree packets: the fast path
  kSingle,  // one rtcIntersect1 per pixel: the reference path, same images
};

class BatchRenderer {
 public:
  // packet_width: 16 (4x4 tiles), 8 (4x2 tiles) or 0 = 16 when the CPU traces 16-wide packets natively
  // (AVX-512), else 8. Allocates [num_slots][H][W] depth and semantic buffers (and [..][3] RGB when rgb).
  static Result<std::unique_ptr<BatchRenderer>> Create(const CameraSpec& camera, int num_slots, bool rgb,
                                                       int packet_width = 0);
  ~BatchRenderer();
  BatchRenderer(const BatchRenderer&) = delete;
  BatchRenderer& operator=(const BatchRenderer&) = delete;

  // Renders slot i for every i < n with active[i] != 0 (active == nullptr: all n slots) from scenes[i]
  // and poses[i]: camera at pose.position + (0, height_m, 0), facing ForwardOf(pose.yaw_rad), no tilt.
  // Slots not rendered keep their previous contents. InvalidArgument when n > num_slots() or an active
  // slot has no scene. With RGB enabled, rgb_wanted (nullptr: every slot) limits the colour shading to the
  // slots with rgb_wanted[i] != 0; the other rendered slots keep their previous RGB (depth and ids are new).
  Status Render(const RenderScene* const* scenes, const AgentPose* poses, const uint8_t* active, int n,
                SensorMode mode = SensorMode::kPacket, const uint8_t* rgb_wanted = nullptr);

  // Per-slot images, row 0 at the top. The slots are contiguous: depth(0) is the whole [N][H][W] buffer.
  const float* depth(int slot) const;       // [H][W] z-depth in metres, hits clamped to [min, max], miss 0
  const int32_t* semantic(int slot) const;  // [H][W] object id of the hit triangle, -1 for miss/unlabeled
  const uint8_t* rgb(int slot) const;       // [H][W][3] sRGB, black on a miss; nullptr unless rgb enabled

  const CameraSpec& camera() const { return camera_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  int width() const { return camera_.width; }
  int height() const { return camera_.height; }
  int num_slots() const { return num_slots_; }
  bool rgb_enabled() const { return rgb_enabled_; }
  int packet_width() const { return packet_width_; }  // 16 or 8, as resolved at Create

 private:
  BatchRenderer() = default;

  CameraSpec camera_;
  CameraIntrinsics intrinsics_;
  int num_slots_ = 0;
  bool rgb_enabled_ = false;
  int packet_width_ = 16;
  std::shared_ptr<void> device_;   // keeps the shared Embree device alive
  std::vector<float> ray_dx_;      // [W + 4] camera-frame x of each column's ray (unit forward component)
  std::vector<float> ray_dy_;      // [H + 4] camera-frame y of each row's ray
  std::vector<float> depth_;       // [N][H][W]
  std::vector<int32_t> semantic_;  // [N][H][W]
  std::vector<uint8_t> rgb_;       // [N][H][W][3] or empty
  std::vector<int> work_slots_;    // scratch: active slots of the current Render call
};

}  // namespace bn
