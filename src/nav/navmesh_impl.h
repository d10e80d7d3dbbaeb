#pragma once
// NavMesh's private state (internal to src/nav: Detour types stay out of navmesh.h). The navmesh's code is split by
// stage: navmesh_build.cpp (Recast build), navmesh_io.cpp (habitat .navmesh files), navmesh.cpp (islands, area
// and the sampling table every navmesh gets after build or load) and navmesh_query.cpp (snap, geodesics, steps).
#include <DetourNavMesh.h>
#include <DetourNavMeshQuery.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "src/core/parallel.h"
#include "src/nav/navmesh.h"

namespace bn {

namespace navmesh_detail {

inline constexpr float kInf = std::numeric_limits<float>::infinity();

// habitat-sim's polygon flags; the query filter includes WALK and excludes nothing.
inline constexpr unsigned short kPolyFlagWalk = 0x01;
inline constexpr unsigned short kPolyFlagDisabled = 0x04;
inline constexpr unsigned char kPolyAreaGround = 0;

// habitat's projection box (half extents, metres).
inline constexpr float kPolyPickExt[3] = {2.f, 4.f, 2.f};

inline Vec3f ToVec(const float* p) { return {p[0], p[1], p[2]}; }
inline void ToArr(const Vec3f& v, float* p) {
  p[0] = v.x;
  p[1] = v.y;
  p[2] = v.z;
}

}  // namespace navmesh_detail

struct NavMesh::Impl {
  struct NavDeleter {
    void operator()(dtNavMesh* m) const { dtFreeNavMesh(m); }
  };
  struct QueryDeleter {
    void operator()(dtNavMeshQuery* q) const { dtFreeNavMeshQuery(q); }
  };

  std::unique_ptr<dtNavMesh, NavDeleter> nav;
  dtQueryFilter filter;
  NavMeshSettings settings;
  bool settings_known = true;
  std::string source = "built";
  Aabb bounds;

  // Per-polygon bookkeeping, indexed by tile_base[tile] + poly index within the tile.
  std::vector<int> tile_base;
  std::vector<int32_t> poly_island;  // -1 for polygons the filter rejects
  std::vector<float> island_radius;
  std::vector<float> island_area;
  float total_area = 0;
  int num_polys = 0, num_vertices = 0, num_detail_tris = 0, num_tiles = 0;

  // Area-weighted sampling: walkable polygons grouped by island, with a running sum of xz area.
  std::vector<dtPolyRef> sample_ref;
  std::vector<double> sample_cdf;           // [k] sum of xz areas of sample_ref[0..k]
  std::vector<size_t> island_sample_begin;  // [islands + 1]

  // One Detour query per worker thread (ThreadIndex), created on first use. The busy flag makes a slot
  // exclusive even if two threads report the same index (e.g. a non-TBB thread and the main thread both
  // map to 0); the loser, any index out of range and a failed allocation use the spare under a mutex.
  struct alignas(64) Slot {
    std::atomic<dtNavMeshQuery*> query{nullptr};
    std::atomic<bool> busy{false};
  };
  size_t num_slots = 0;
  std::unique_ptr<Slot[]> slots;
  std::unique_ptr<dtNavMeshQuery, QueryDeleter> spare;
  std::mutex spare_mutex;

  ~Impl() {
    for (size_t i = 0; i < num_slots; ++i) dtFreeNavMeshQuery(slots[i].query.load());
  }

  const dtNavMesh* cnav() const { return nav.get(); }

  int PolyIndex(dtPolyRef ref) const {
    unsigned int salt, it, ip;
    nav->decodePolyId(ref, salt, it, ip);
    return tile_base[it] + static_cast<int>(ip);
  }
  int IslandOf(dtPolyRef ref) const { return ref ? poly_island[PolyIndex(ref)] : -1; }
  // dtQueryFilter::passFilter for our filter (Debian's libDetour does not export that inline function).
  bool Passes(const dtPoly* poly) const {
    return (poly->flags & filter.getIncludeFlags()) != 0 && (poly->flags & filter.getExcludeFlags()) == 0;
  }

  Status Finalize();
  Status ValidateQuery(dtNavMeshQuery* q) const {
    if (!q || dtStatusFailed(q->init(nav.get(), kMaxQueryNodes))) return Internal("cannot allocate a Detour query");
    return Status::Ok();
  }

  // Scoped access to the calling thread's query object.
  class Lease {
   public:
    explicit Lease(Impl& impl) {
      const int index = ThreadIndex();
      if (index >= 0 && static_cast<size_t>(index) < impl.num_slots &&
          !impl.slots[index].busy.exchange(true, std::memory_order_acquire)) {
        slot_ = &impl.slots[index];
        q_ = slot_->query.load(std::memory_order_relaxed);
        if (!q_) {
          dtNavMeshQuery* fresh = dtAllocNavMeshQuery();
          if (fresh && dtStatusSucceed(fresh->init(impl.nav.get(), kMaxQueryNodes))) {
            slot_->query.store(fresh, std::memory_order_relaxed);
            q_ = fresh;
          } else {
            dtFreeNavMeshQuery(fresh);
            slot_->busy.store(false, std::memory_order_release);
            slot_ = nullptr;
          }
        }
      }
      if (!q_) {
        lock_ = std::unique_lock<std::mutex>(impl.spare_mutex);
        q_ = impl.spare.get();
      }
    }
    ~Lease() {
      if (slot_) slot_->busy.store(false, std::memory_order_release);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    dtNavMeshQuery* get() const { return q_; }

   private:
    Slot* slot_ = nullptr;
    dtNavMeshQuery* q_ = nullptr;
    std::unique_lock<std::mutex> lock_;
  };

  // habitat's projectToPoly: nearest polygon within the {2,4,2} box.
  bool Project(const dtNavMeshQuery* q, const float* p, dtPolyRef* ref, float* out) const {
    *ref = 0;
    out[0] = out[1] = out[2] = NAN;
    const dtStatus st = q->findNearestPoly(p, navmesh_detail::kPolyPickExt, &filter, ref, out);
    return dtStatusSucceed(st) && *ref != 0 && !std::isnan(out[0]);
  }

  NavGoals PrepareGoals(const dtNavMeshQuery* q, const Vec3f* goals, size_t n) const;
  float Geodesic(const dtNavMeshQuery* q, const Vec3f& a, const NavGoals& goals, int* closest,
                 std::vector<Vec3f>* points) const;
  float PathLength(const dtNavMeshQuery* q, const float* start, dtPolyRef start_ref, const float* path_start,
                   const float* end, dtPolyRef end_ref, const float* path_end, std::vector<Vec3f>* points) const;
  int MoveNoSliding(dtPolyRef start_ref, const float* start, const float* end, float* result, dtPolyRef* visited,
                    int max_visited) const;
};

}  // namespace bn
