#include "src/render/renderer.h"

#include <embree3/rtcore.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "src/core/config_keys.h"
#include "src/core/parallel.h"
#include "src/render/headlight.h"

namespace bn {

namespace {

// ---------------------------------------------------------------------------------------------------------
// The Embree device: one per process, created by the first scene or renderer and released with the last.

// Embree reports errors through a callback that may run on one of its build threads, so the last message is
// kept in a process-wide slot rather than a thread-local one.
std::mutex& ErrorMutex() {
  static std::mutex mutex;
  return mutex;
}
std::string& ErrorSlot() {
  static std::string message;
  return message;
}
std::string LastEmbreeError() {
  std::lock_guard<std::mutex> lock(ErrorMutex());
  return ErrorSlot();
}
void ClearEmbreeError() {
  std::lock_guard<std::mutex> lock(ErrorMutex());
  ErrorSlot().clear();
}

void OnEmbreeError(void*, RTCError code, const char* message) {
  std::lock_guard<std::mutex> lock(ErrorMutex());
  ErrorSlot() = "embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
}

struct Device {
  RTCDevice handle = nullptr;
  ~Device() {
    if (handle) rtcReleaseDevice(handle);
  }
};

Result<std::shared_ptr<Device>> AcquireDevice() {
  static std::mutex mutex;
  static std::weak_ptr<Device> current;
  std::lock_guard<std::mutex> lock(mutex);
  if (std::shared_ptr<Device> device = current.lock()) return device;
  auto device = std::make_shared<Device>();
  device->handle = rtcNewDevice(nullptr);
  if (!device->handle) {
    return Internal("embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  }
  rtcSetDeviceErrorFunction(device->handle, &OnEmbreeError, nullptr);
  current = device;
  return device;
}

// Flush-to-zero and denormals-are-zero while tracing (Embree's advice); the caller's MXCSR is restored,
// so code that later runs on the same worker thread sees the default floating-point mode.
class FlushToZeroScope {
 public:
  FlushToZeroScope() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }
  ~FlushToZeroScope() { _mm_setcsr(saved_); }
  FlushToZeroScope(const FlushToZeroScope&) = delete;
  FlushToZeroScope& operator=(const FlushToZeroScope&) = delete;

 private:
  unsigned int saved_;
};

std::string MeshName(const SceneMesh& mesh) {
  return mesh.source_path.empty() ? std::string("<in-memory mesh>") : mesh.source_path;
}

Status ValidateMesh(const SceneMesh& mesh) {
  const std::string name = MeshName(mesh);
  const size_t num_vertices = mesh.vertices.size();
  if (mesh.indices.size() % 3 != 0) {
    return InvalidArgument(name + ": index count " + std::to_string(mesh.indices.size()) + " is not a multiple of 3");
  }
  const size_t num_triangles = mesh.NumTriangles();
  if (num_triangles == 0) return InvalidArgument(name + ": mesh has no triangles");
  for (size_t v = 0; v < num_vertices; ++v) {
    const Vec3f& p = mesh.vertices[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return InvalidArgument(name + ": vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (size_t i = 0; i < mesh.indices.size(); ++i) {
    if (mesh.indices[i] >= num_vertices) {
      return InvalidArgument(name + ": triangle " + std::to_string(i / 3) + " references vertex " +
                             std::to_string(mesh.indices[i]) + " but the mesh has " + std::to_string(num_vertices) +
                             " vertices");
    }
  }
  if (mesh.triangle_object.size() != num_triangles) {
    return InvalidArgument(name + ": triangle_object has " + std::to_string(mesh.triangle_object.size()) +
                           " entries for " + std::to_string(num_triangles) + " triangles");
  }
  if (!mesh.triangle_color.empty() && mesh.triangle_color.size() != num_triangles) {
    return InvalidArgument(name + ": triangle_color has " + std::to_string(mesh.triangle_color.size()) +
                           " entries for " + std::to_string(num_triangles) + " triangles");
  }
  if (!mesh.uvs.empty() && mesh.uvs.size() != num_vertices) {
    return InvalidArgument(name + ": uvs has " + std::to_string(mesh.uvs.size()) + " entries for " +
                           std::to_string(num_vertices) + " vertices");
  }
  for (size_t t = 0; t < mesh.textures.size(); ++t) {
    const Texture& tex = mesh.textures[t];
    if (tex.width <= 0 || tex.height <= 0 ||
        tex.rgb.size() != static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height) * 3) {
      return InvalidArgument(name + ": texture " + std::to_string(t) + " is " + std::to_string(tex.width) + "x" +
                             std::to_string(tex.height) + " with " + std::to_string(tex.rgb.size()) + " bytes of RGB");
    }
  }
  if (!mesh.triangle_texture.empty()) {
    if (mesh.triangle_texture.size() != num_triangles) {
      return InvalidArgument(name + ": triangle_texture has " + std::to_string(mesh.triangle_texture.size()) +
                             " entries for " + std::to_string(num_triangles) + " triangles");
    }
    for (size_t t = 0; t < num_triangles; ++t) {
      const int32_t tex = mesh.triangle_texture[t];
      if (tex < -1 || tex >= static_cast<int32_t>(mesh.textures.size())) {
        return InvalidArgument(name + ": triangle " + std::to_string(t) + " uses texture " + std::to_string(tex) +
                               " but the mesh has " + std::to_string(mesh.textures.size()) + " textures");
      }
      if (tex >= 0 && mesh.uvs.empty()) {
        return InvalidArgument(name + ": triangle " + std::to_string(t) + " is textured but the mesh has no uvs");
      }
    }
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------------------
// Per-pixel work shared by the packet and single-ray paths, so both produce the same images.

// Everything the inner loops need about one slot of one Render call.
struct SlotFrame {
  RTCScene scene;
  const SceneMesh* mesh;
  const Vec3f* unit_normals;      // [T]
  const uint32_t* packed_colors;  // [T] r | g << 8 | b << 16, or nullptr when a triangle is textured
  float org_x, org_y, org_z;
  float cos_yaw, sin_yaw;
  float* depth;       // [H][W]
  int32_t* semantic;  // [H][W]
  uint8_t* rgb;       // [H][W][3] or nullptr
};

struct FrameConstants {
  int width, height;
  float min_depth_m, max_depth_m;
  const float* ray_dx;  // [W + 4], edge-padded
  const float* ray_dy;  // [H + 4], edge-padded
};

// World-frame direction of the camera ray with camera-frame (dx, dy, -1): dx * right + dy * up + forward,
// with right = (cos, 0, -sin) and forward = ForwardOf(yaw). The forward component stays 1, so tfar is z-depth.
inline void RayDirection(const SlotFrame& s, float dx, float dy, float* x, float* y, float* z) {
  *x = s.cos_yaw * dx - s.sin_yaw;
  *y = dy;
  *z = -s.sin_yaw * dx - s.cos_yaw;
}

constexpr std::array<uint8_t, 3> kDefaultColor = {180, 180, 180};

// unit_normals: per-triangle unit geometric normals, precomputed at Build so shading reads one vector instead of
// three vertices.
inline void ShadeRgb(const SceneMesh& mesh, const Vec3f* unit_normals, unsigned prim, float u, float v, float dir_x,
                     float dir_y, float dir_z, uint8_t* out) {
  std::array<uint8_t, 3> base = mesh.triangle_color.empty() ? kDefaultColor : mesh.triangle_color[prim];
  if (!mesh.triangle_texture.empty() && mesh.triangle_texture[prim] >= 0) {
    // Nearest texel at the interpolated UV, wrapping (glTF REPEAT); v = 0 is the top row.
    const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(prim)];
    const Texture& tex = mesh.textures[mesh.triangle_texture[prim]];
    const auto& uv0 = mesh.uvs[tri[0]];
    const auto& uv1 = mesh.uvs[tri[1]];
    const auto& uv2 = mesh.uvs[tri[2]];
    const float w0 = 1.f - u - v;
    float tu = w0 * uv0[0] + u * uv1[0] + v * uv2[0];
    float tv = w0 * uv0[1] + u * uv1[1] + v * uv2[1];
    tu -= std::floor(tu);
    tv -= std::floor(tv);
    const int col = std::min(static_cast<int>(tu * static_cast<float>(tex.width)), tex.width - 1);
    const int row = std::min(static_cast<int>(tv * static_cast<float>(tex.height)), tex.height - 1);
    const uint8_t* texel = &tex.rgb[(static_cast<size_t>(row) * tex.width + col) * 3];
    base = {texel[0], texel[1], texel[2]};
  }
  const Vec3f& n = unit_normals[prim];
  const float shade = HeadlightShade(n.x, n.y, n.z, dir_x, dir_y, dir_z);
  for (int k = 0; k < 3; ++k) out[k] = static_cast<uint8_t>(ShadedChannel(base[k], shade));
}

// The headlight colours of a packet's lanes on a mesh without textures, r | g << 8 | b << 16 (0 for a miss):
// the triangles' normals and colours fetched lane by lane (GCC emits no gathers for this machine), then
// ShadeRgb's arithmetic on all lanes at once. A miss reads triangle 0 (every scene has one) and shades colour
// 0, which gives 0.
template <int K, class RayHitK>
void ShadePackedColors(const SlotFrame& s, const RayHitK& rays, uint32_t* out) {
  alignas(64) float nx[K], ny[K], nz[K];
  alignas(64) uint32_t color[K];
  for (int i = 0; i < K; ++i) {
    const bool hit = rays.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    const unsigned prim = hit ? rays.hit.primID[i] : 0u;
    const Vec3f& n = s.unit_normals[prim];
    nx[i] = n.x;
    ny[i] = n.y;
    nz[i] = n.z;
    color[i] = hit ? s.packed_colors[prim] : 0u;
  }
  ShadeHeadlightLanes(K, nx, ny, nz, rays.ray.dir_x, rays.ray.dir_y, rays.ray.dir_z, color, out);
}

// std::min(std::max(t, min), max) spelled out by value (the same selects, NaN passes through): GCC does not
// vectorise loads made through std::max's references.
inline float ClampDepth(float t, float min_depth_m, float max_depth_m) {
  const float at_least_min = t < min_depth_m ? min_depth_m : t;
  return max_depth_m < at_least_min ? max_depth_m : at_least_min;
}

inline void StorePixel(const FrameConstants& fc, const SlotFrame& s, size_t pixel, unsigned geom_id, unsigned prim,
                       float tfar, float u, float v, float dir_x, float dir_y, float dir_z) {
  if (geom_id == RTC_INVALID_GEOMETRY_ID) {
    s.depth[pixel] = 0.f;
    s.semantic[pixel] = -1;
    if (s.rgb) std::memset(s.rgb + 3 * pixel, 0, 3);
    return;
  }
  s.depth[pixel] = ClampDepth(tfar, fc.min_depth_m, fc.max_depth_m);
  s.semantic[pixel] = s.mesh->triangle_object[prim];
  if (s.rgb) ShadeRgb(*s.mesh, s.unit_normals, prim, u, v, dir_x, dir_y, dir_z, s.rgb + 3 * pixel);
}

inline void Intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRayHit8* rays) {
  rtcIntersect8(valid, scene, ctx, rays);
}
inline void Intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRayHit16* rays) {
  rtcIntersect16(valid, scene, ctx, rays);
}

// One band of kTileH rows traced as coherent K-wide packets over kTileW x kTileH tiles. Lanes past the
// right or bottom edge are masked off; the direction tables are padded (edge values repeated) so those
// lanes still read defined values. Embree writes only tfar and the hit fields, so origin, dir_y and the
// other per-band constants are filled once per band.
template <int K, int kTileW, class RayHitK>
void TracePacketBand(const FrameConstants& fc, const SlotFrame& s, int band) {
  constexpr int kTileH = K / kTileW;
  static_assert(kTileW * kTileH == K, "tile must fill the packet");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) int valid[K];
  alignas(64) RayHitK rays;
  const int width = fc.width;
  const int y0 = band * kTileH;
  const int rows = std::min(kTileH, fc.height - y0);
  const float min_depth_m = fc.min_depth_m, max_depth_m = fc.max_depth_m;
  const float* ray_dx = fc.ray_dx;
  const int32_t* triangle_object = s.mesh->triangle_object.data();
  int row_valid[K];
  for (int i = 0; i < K; ++i) {
    float unused_x, dy, unused_z;
    RayDirection(s, 0.f, fc.ray_dy[y0 + i / kTileW], &unused_x, &dy, &unused_z);
    rays.ray.org_x[i] = s.org_x;
    rays.ray.org_y[i] = s.org_y;
    rays.ray.org_z[i] = s.org_z;
    rays.ray.tnear[i] = 0.f;
    rays.ray.dir_y[i] = dy;
    rays.ray.time[i] = 0.f;
    rays.ray.mask[i] = 0xFFFFFFFFu;
    rays.ray.id[i] = static_cast<unsigned>(i);
    rays.ray.flags[i] = 0;
    row_valid[i] = i / kTileW < rows ? -1 : 0;
  }
  for (int x0 = 0; x0 < width; x0 += kTileW) {
    const int cols = std::min(kTileW, width - x0);
    // The tile's kTileW column directions, repeated down its rows: whole-row copies instead of K scalar stores
    // (which also keeps Embree's vector loads of the packet from waiting on many small stores).
    float col_dx[kTileW], col_dz[kTileW];
    for (int c = 0; c < kTileW; ++c) {
      float unused_y;
      RayDirection(s, ray_dx[x0 + c], 0.f, &col_dx[c], &unused_y, &col_dz[c]);
    }
    for (int j = 0; j < kTileH; ++j) {
      std::memcpy(rays.ray.dir_x + j * kTileW, col_dx, sizeof(col_dx));
      std::memcpy(rays.ray.dir_z + j * kTileW, col_dz, sizeof(col_dz));
    }
    for (int i = 0; i < K; ++i) {
      rays.ray.tfar[i] = INFINITY;
      rays.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      valid[i] = (i % kTileW < cols) ? row_valid[i] : 0;
    }
    Intersect(valid, s.scene, &context, &rays);
    // Depth and ids of the whole packet first, then row copies: the depth loop vectorises (every lane clamps,
    // a select keeps the hits'), the ids are one load per hit.
    alignas(64) float tile_depth[K];
    alignas(64) int32_t tile_id[K];
    for (int i = 0; i < K; ++i) {
      const float depth_m = ClampDepth(rays.ray.tfar[i], min_depth_m, max_depth_m);
      tile_depth[i] = rays.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID ? depth_m : 0.f;
    }
    for (int i = 0; i < K; ++i) {
      tile_id[i] = rays.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID ? triangle_object[rays.hit.primID[i]] : -1;
    }
    alignas(64) uint32_t tile_rgb[K];
    if (s.rgb && s.packed_colors) ShadePackedColors<K>(s, rays, tile_rgb);
    for (int j = 0; j < rows; ++j) {
      const size_t row_start = static_cast<size_t>(y0 + j) * width + x0;
      if (cols == kTileW) {  // a constant size: plain moves, not a memcpy call per row
        std::memcpy(s.depth + row_start, tile_depth + j * kTileW, kTileW * sizeof(float));
        std::memcpy(s.semantic + row_start, tile_id + j * kTileW, kTileW * sizeof(int32_t));
      } else {
        std::memcpy(s.depth + row_start, tile_depth + j * kTileW, static_cast<size_t>(cols) * sizeof(float));
        std::memcpy(s.semantic + row_start, tile_id + j * kTileW, static_cast<size_t>(cols) * sizeof(int32_t));
      }
      if (!s.rgb) continue;
      if (s.packed_colors) {
        for (int c = 0; c < cols; ++c) std::memcpy(s.rgb + 3 * (row_start + c), &tile_rgb[j * kTileW + c], 3);
        continue;
      }
      for (int c = 0; c < cols; ++c) {
        const int i = j * kTileW + c;
        uint8_t* out = s.rgb + 3 * (row_start + c);
        if (rays.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
          out[0] = out[1] = out[2] = 0;
          continue;
        }
        ShadeRgb(*s.mesh, s.unit_normals, rays.hit.primID[i], rays.hit.u[i], rays.hit.v[i], rays.ray.dir_x[i],
                 rays.ray.dir_y[i], rays.ray.dir_z[i], out);
      }
    }
  }
}

// One ray from org along dir, up to t_far, every geometry mask, no hit yet.
RTCRayHit SingleRay(float org_x, float org_y, float org_z, float dir_x, float dir_y, float dir_z, float t_far) {
  RTCRayHit rh;
  rh.ray.org_x = org_x;
  rh.ray.org_y = org_y;
  rh.ray.org_z = org_z;
  rh.ray.tnear = 0.f;
  rh.ray.dir_x = dir_x;
  rh.ray.dir_y = dir_y;
  rh.ray.dir_z = dir_z;
  rh.ray.time = 0.f;
  rh.ray.tfar = t_far;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// The same band, one rtcIntersect1 per pixel in row-major order.
void TraceSingleBand(const FrameConstants& fc, const SlotFrame& s, int band, int band_rows) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  const int y_end = std::min(fc.height, (band + 1) * band_rows);
  for (int py = band * band_rows; py < y_end; ++py) {
    for (int px = 0; px < fc.width; ++px) {
      float dx, dy, dz;
      RayDirection(s, fc.ray_dx[px], fc.ray_dy[py], &dx, &dy, &dz);
      RTCRayHit rh = SingleRay(s.org_x, s.org_y, s.org_z, dx, dy, dz, INFINITY);
      rtcIntersect1(s.scene, &context, &rh);
      StorePixel(fc, s, static_cast<size_t>(py) * fc.width + px, rh.hit.geomID, rh.hit.primID, rh.ray.tfar, rh.hit.u,
                 rh.hit.v, rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Camera

const KeyTable<CameraSpec>& CameraSpecKeys() {
  static const KeyTable<CameraSpec> keys =
      KeyTable<CameraSpec>("CameraSpec")
          .Number("camera.width", &CameraSpec::width, ConfigRange::Closed(1, 8192), "image width, pixels")
          .Number("camera.height", &CameraSpec::height, ConfigRange::Closed(1, 8192), "image height, pixels")
          .Number("camera.hfov_deg", &CameraSpec::hfov_deg, ConfigRange::Open(0, 180), "horizontal field of view")
          .Number("camera.height_m", &CameraSpec::height_m, ConfigRange::Closed(0, 10),
                  "camera height above the agent base")
          .Number("camera.min_depth_m", &CameraSpec::min_depth_m, ConfigRange::ClosedOpen(0, 1000),
                  "depth is clipped to [min, max]")
          .Number("camera.max_depth_m", &CameraSpec::max_depth_m, ConfigRange::OpenClosed(0, 1000),
                  "depth is clipped to [min, max]")
          .Require([](const ConfigValues& c) -> std::string {
            if (c.get<double>("camera.min_depth_m") < c.get<double>("camera.max_depth_m")) return "";
            return "camera.min_depth_m (" + c.ValueText("camera.min_depth_m") + ", " + c.Origin("camera.min_depth_m") +
                   ") must be less than camera.max_depth_m (" + c.ValueText("camera.max_depth_m") + ", " +
                   c.Origin("camera.max_depth_m") + ")";
          });
  return keys;
}

Status ValidateCamera(const CameraSpec& c) {
  // The table's ranges are finite: they also keep [H][W] pixel indices and per-slot buffers far from overflow.
  return CameraSpecKeys().Validate(c);
}

// ---------------------------------------------------------------------------------------------------------
// RenderScene

struct RenderScene::Impl {
  std::shared_ptr<const SceneMesh> mesh;
  std::vector<Vec3f> unit_normals;      // [T] for RGB shading
  std::vector<uint32_t> packed_colors;  // [T] for RGB shading of a mesh without textured triangles, else empty
  std::shared_ptr<Device> device;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

RenderScene::RenderScene() : impl_(std::make_unique<Impl>()) {}
RenderScene::~RenderScene() = default;

Result<std::shared_ptr<const RenderScene>> RenderScene::Build(std::shared_ptr<const SceneMesh> mesh) {
  if (!mesh) return InvalidArgument("RenderScene::Build: null mesh");
  BN_RETURN_IF_ERROR(ValidateMesh(*mesh));
  BN_ASSIGN_OR_RETURN(std::shared_ptr<Device> device, AcquireDevice());
  std::shared_ptr<RenderScene> result(new RenderScene());
  Impl& impl = *result->impl_;
  impl.mesh = mesh;
  impl.device = device;
  const std::string name = MeshName(*mesh);
  ClearEmbreeError();

  // Embree copies the buffers: its own allocations carry the tail padding its SIMD vertex loads need.
  impl.scene = rtcNewScene(device->handle);
  RTCGeometry geometry = rtcNewGeometry(device->handle, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!impl.scene || !geometry) return Internal(name + ": embree could not create the scene: " + LastEmbreeError());
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh->vertices.size()));
  auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(uint32_t), mesh->NumTriangles()));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geometry);
    return Internal(name + ": embree could not allocate geometry buffers: " + LastEmbreeError());
  }
  for (size_t v = 0; v < mesh->vertices.size(); ++v) {
    vertices[3 * v + 0] = mesh->vertices[v].x;
    vertices[3 * v + 1] = mesh->vertices[v].y;
    vertices[3 * v + 2] = mesh->vertices[v].z;
  }
  std::memcpy(indices, mesh->indices.data(), mesh->indices.size() * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl.scene, geometry);  // geomID 0: the only geometry, so primID indexes the mesh
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl.scene);
  impl.unit_normals.resize(mesh->NumTriangles());
  for (size_t t = 0; t < mesh->NumTriangles(); ++t) {
    const Vec3f& p0 = mesh->vertices[mesh->indices[3 * t]];
    const Vec3f n =
        (mesh->vertices[mesh->indices[3 * t + 1]] - p0).Cross(mesh->vertices[mesh->indices[3 * t + 2]] - p0);
    const float length = n.Norm();
    impl.unit_normals[t] = length > 0.f ? n * (1.f / length) : Vec3f{};
  }
  if (std::none_of(mesh->triangle_texture.begin(), mesh->triangle_texture.end(), [](int t) { return t >= 0; })) {
    impl.packed_colors.resize(mesh->NumTriangles());
    for (size_t t = 0; t < mesh->NumTriangles(); ++t) {
      const std::array<uint8_t, 3> c = mesh->triangle_color.empty() ? kDefaultColor : mesh->triangle_color[t];
      impl.packed_colors[t] = c[0] | static_cast<uint32_t>(c[1]) << 8 | static_cast<uint32_t>(c[2]) << 16;
    }
  }
  const RTCError error = rtcGetDeviceError(device->handle);
  if (error != RTC_ERROR_NONE) {
    const std::string message = LastEmbreeError();
    return Internal(name +
                    ": embree scene build failed: " + (message.empty() ? "error " + std::to_string(error) : message));
  }
  return std::shared_ptr<const RenderScene>(std::move(result));
}

const SceneMesh& RenderScene::mesh() const { return *impl_->mesh; }
const std::shared_ptr<const SceneMesh>& RenderScene::mesh_ptr() const { return impl_->mesh; }

RenderScene::Hit RenderScene::CastRay(const Vec3f& origin, const Vec3f& dir, float t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = SingleRay(origin.x, origin.y, origin.z, dir.x, dir.y, dir.z, t_max);
  rtcIntersect1(impl_->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.triangle = static_cast<int32_t>(rh.hit.primID);
  hit.object_id = impl_->mesh->triangle_object[rh.hit.primID];
  hit.point = origin + dir * rh.ray.tfar;
  return hit;
}

bool RenderScene::Occluded(const Vec3f& from, const Vec3f& to) const {
  constexpr float kEndMarginM = 1e-3f;
  const Vec3f d = to - from;
  const float length = d.Norm();
  if (!(length > kEndMarginM)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = from.x;
  ray.org_y = from.y;
  ray.org_z = from.z;
  ray.tnear = 0.f;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.time = 0.f;
  ray.tfar = 1.f - kEndMarginM / length;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.f;  // Embree marks an occluded ray with tfar = -inf
}

// ---------------------------------------------------------------------------------------------------------
// BatchRenderer

Result<std::unique_ptr<BatchRenderer>> BatchRenderer::Create(const CameraSpec& camera, int num_slots, bool rgb,
                                                             int packet_width) {
  BN_RETURN_IF_ERROR(ValidateCamera(camera));
  if (num_slots <= 0) {
    return InvalidArgument("BatchRenderer: num_slots must be positive (got " + std::to_string(num_slots) + ")");
  }
  if (packet_width != 0 && packet_width != 8 && packet_width != 16) {
    return InvalidArgument("BatchRenderer: packet_width must be 0 (auto), 8 or 16 (got " +
                           std::to_string(packet_width) + ")");
  }
  BN_ASSIGN_OR_RETURN(std::shared_ptr<Device> device, AcquireDevice());
  std::unique_ptr<BatchRenderer> r(new BatchRenderer());
  r->camera_ = camera;
  r->intrinsics_ = IntrinsicsOf(camera);
  r->num_slots_ = num_slots;
  r->rgb_enabled_ = rgb;
  if (packet_width == 0) {
    // 16-wide packets only pay off where Embree traces them natively (AVX-512); otherwise 8 (4x2 tiles).
    packet_width = rtcGetDeviceProperty(device->handle, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) ? 16 : 8;
  }
  r->packet_width_ = packet_width;
  r->device_ = device;
  const CameraIntrinsics& k = r->intrinsics_;
  // Padded by one tile (4 columns or rows) with the edge value, so masked packet lanes read defined values.
  r->ray_dx_.resize(camera.width + 4);
  r->ray_dy_.resize(camera.height + 4);
  for (int c = 0; c < camera.width + 4; ++c) {
    r->ray_dx_[c] = (static_cast<float>(std::min(c, camera.width - 1)) - k.cx) / k.f_px;
  }
  for (int row = 0; row < camera.height + 4; ++row) {
    r->ray_dy_[row] = (k.cy - static_cast<float>(std::min(row, camera.height - 1))) / k.f_px;
  }
  const size_t pixels = static_cast<size_t>(num_slots) * camera.width * camera.height;
  r->depth_.assign(pixels, 0.f);
  r->semantic_.assign(pixels, -1);
  if (rgb) r->rgb_.assign(3 * pixels, 0);
  r->work_slots_.reserve(num_slots);
  return r;
}

BatchRenderer::~BatchRenderer() = default;

Status BatchRenderer::Render(const RenderScene* const* scenes, const AgentPose* poses, const uint8_t* active, int n,
                             SensorMode mode, const uint8_t* rgb_wanted) {
  if (n < 0 || n > num_slots_) {
    return InvalidArgument("BatchRenderer::Render: " + std::to_string(n) + " slots requested but the renderer has " +
                           std::to_string(num_slots_));
  }
  work_slots_.clear();
  for (int i = 0; i < n; ++i) {
    if (active && !active[i]) continue;
    if (!scenes[i]) {
      return InvalidArgument("BatchRenderer::Render: slot " + std::to_string(i) + " is active but has no scene");
    }
    work_slots_.push_back(i);
  }
  if (work_slots_.empty()) return Status::Ok();

  const int width = camera_.width;
  const int height = camera_.height;
  const FrameConstants fc{width, height, camera_.min_depth_m, camera_.max_depth_m, ray_dx_.data(), ray_dy_.data()};
  // A work item is one band of tile rows of one slot: small enough to balance two threads over a few slots,
  // large enough (a 640-pixel band is 160 packets) that scheduling costs nothing.
  const int band_rows = packet_width_ == 16 ? 4 : 2;
  const int bands = (height + band_rows - 1) / band_rows;
  const size_t pixels_per_slot = static_cast<size_t>(width) * height;
  const size_t items = work_slots_.size() * static_cast<size_t>(bands);
  const int packet_width = packet_width_;

  ParallelFor(items, [&](size_t begin, size_t end) {
    FlushToZeroScope ftz;
    for (size_t item = begin; item < end; ++item) {
      const int slot = work_slots_[item / bands];
      const int band = static_cast<int>(item % bands);
      const float cos_yaw = std::cos(poses[slot].yaw_rad);
      const float sin_yaw = std::sin(poses[slot].yaw_rad);
      const Vec3f origin = CameraPositionOf(camera_, poses[slot]);
      const RenderScene::Impl& scene = *scenes[slot]->impl_;
      const SlotFrame s{
          scene.scene,
          scene.mesh.get(),
          scene.unit_normals.data(),
          scene.packed_colors.empty() ? nullptr : scene.packed_colors.data(),
          origin.x,
          origin.y,
          origin.z,
          cos_yaw,
          sin_yaw,
          depth_.data() + slot * pixels_per_slot,
          semantic_.data() + slot * pixels_per_slot,
          rgb_enabled_ && (!rgb_wanted || rgb_wanted[slot]) ? rgb_.data() + 3 * slot * pixels_per_slot : nullptr};
      if (mode == SensorMode::kSingle) {
        TraceSingleBand(fc, s, band, band_rows);
      } else if (packet_width == 16) {
        TracePacketBand<16, 4, RTCRayHit16>(fc, s, band);
      } else {
        TracePacketBand<8, 4, RTCRayHit8>(fc, s, band);
      }
    }
  });
  return Status::Ok();
}

const float* BatchRenderer::depth(int slot) const {
  return depth_.data() + static_cast<size_t>(slot) * camera_.width * camera_.height;
}
const int32_t* BatchRenderer::semantic(int slot) const {
  return semantic_.data() + static_cast<size_t>(slot) * camera_.width * camera_.height;
}
const uint8_t* BatchRenderer::rgb(int slot) const {
  return rgb_enabled_ ? rgb_.data() + 3 * static_cast<size_t>(slot) * camera_.width * camera_.height : nullptr;
}

}  // namespace bn
