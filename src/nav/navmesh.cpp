#include "src/nav/navmesh.h"

#include <DetourCommon.h>
#include <DetourNavMesh.h>
#include <DetourNavMeshBuilder.h>
#include <DetourNavMeshQuery.h>
#include <Recast.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>

#include "src/core/parallel.h"
#include "src/scene/scene_mesh.h"

namespace bn {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// habitat-sim's polygon flags; the query filter includes WALK and excludes nothing.
constexpr unsigned short kPolyFlagWalk = 0x01;
constexpr unsigned short kPolyFlagDisabled = 0x04;
constexpr unsigned char kPolyAreaGround = 0;

// habitat's projection box (half extents, metres).
constexpr float kPolyPickExt[3] = {2.f, 4.f, 2.f};

// `.navmesh` container (habitat-sim PathFinder.cpp): 'MSET', version 1 (no settings) or 2.
constexpr int32_t kNavMeshSetMagic = 'M' << 24 | 'S' << 16 | 'E' << 8 | 'T';
constexpr int32_t kNavMeshSetVersion = 2;
constexpr size_t kSetHeaderBytes = 12 + 28;  // magic, version, numTiles + dtNavMeshParams
constexpr size_t kSettingsBytes = 13 * 4 + 4;
constexpr size_t kTileHeaderBytes = 8;        // uint32 tileRef, int32 dataSize

static_assert(sizeof(dtNavMeshParams) == 28, "dtNavMeshParams layout differs from habitat's files");
static_assert(sizeof(dtPolyRef) == 4, "habitat files need 32-bit poly refs (DT_POLYREF64 off)");

Vec3f ToVec(const float* p) { return {p[0], p[1], p[2]}; }
void ToArr(const Vec3f& v, float* p) {
  p[0] = v.x;
  p[1] = v.y;
  p[2] = v.z;
}

float PolyDetailArea(const dtMeshTile* tile, const dtPoly* poly) {
  const dtPolyDetail& pd = tile->detailMeshes[poly - tile->polys];
  float area = 0;
  for (int j = 0; j < pd.triCount; ++j) {
    const unsigned char* t = &tile->detailTris[(pd.triBase + j) * 4];
    Vec3f v[3];
    for (int k = 0; k < 3; ++k) {
      v[k] = t[k] < poly->vertCount ? ToVec(&tile->verts[poly->verts[t[k]] * 3])
                                    : ToVec(&tile->detailVerts[(pd.vertBase + (t[k] - poly->vertCount)) * 3]);
    }
    area += 0.5f * (v[1] - v[0]).Cross(v[2] - v[1]).Norm();
  }
  return area;
}

// Area of the polygon's xz projection: what Detour's findRandomPoint weights polygons by.
float PolyAreaXz(const dtMeshTile* tile, const dtPoly* poly) {
  float area = 0;
  const float* va = &tile->verts[poly->verts[0] * 3];
  for (int j = 2; j < poly->vertCount; ++j) {
    area += dtTriArea2D(va, &tile->verts[poly->verts[j - 1] * 3], &tile->verts[poly->verts[j] * 3]);
  }
  return std::fabs(area);
}

// Keeps Recast's error messages so a failed build can say why.
class BuildContext : public rcContext {
 public:
  BuildContext() : rcContext(true) {}
  std::string errors;

 protected:
  void doLog(const rcLogCategory category, const char* msg, const int len) override {
    if (category == RC_LOG_ERROR) errors += (errors.empty() ? "" : "; ") + std::string(msg, len);
  }
};

// Every Recast intermediate of one build, freed together.
struct RecastWorkspace {
  rcHeightfield* solid = nullptr;
  rcCompactHeightfield* chf = nullptr;
  rcContourSet* cset = nullptr;
  rcPolyMesh* pmesh = nullptr;
  rcPolyMeshDetail* dmesh = nullptr;
  ~RecastWorkspace() {
    rcFreeHeightField(solid);
    rcFreeCompactHeightfield(chf);
    rcFreeContourSet(cset);
    rcFreePolyMesh(pmesh);
    rcFreePolyMeshDetail(dmesh);
  }
};

size_t Align4(size_t x) { return (x + 3) & ~size_t(3); }

// Detour trusts a tile blob's counts completely; check them so a corrupt file is an error, not a crash.
Status ValidateTileBlob(const uint8_t* data, size_t size, const std::string& where) {
  if (size < sizeof(dtMeshHeader)) return ParseError(where + ": tile data is shorter than its header");
  dtMeshHeader h;
  std::memcpy(&h, data, sizeof(h));
  if (h.magic != DT_NAVMESH_MAGIC) return ParseError(where + ": tile data has bad magic (expected 'DNAV')");
  if (h.version != DT_NAVMESH_VERSION) {
    return ParseError(where + ": tile data version " + std::to_string(h.version) + ", Detour reads version " +
                      std::to_string(DT_NAVMESH_VERSION));
  }
  const int counts[] = {h.polyCount,      h.vertCount,   h.maxLinkCount,    h.detailMeshCount,
                        h.detailVertCount, h.detailTriCount, h.bvNodeCount, h.offMeshConCount};
  for (int c : counts) {
    if (c < 0 || c > (1 << 24)) return ParseError(where + ": tile data has an invalid element count");
  }
  if (h.offMeshBase < 0 || h.offMeshBase > h.polyCount || h.detailMeshCount > h.polyCount)
    return ParseError(where + ": tile data has inconsistent polygon counts");
  const size_t need = Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount)) +
                      Align4(sizeof(dtPoly) * size_t(h.polyCount)) + Align4(sizeof(dtLink) * size_t(h.maxLinkCount)) +
                      Align4(sizeof(dtPolyDetail) * size_t(h.detailMeshCount)) +
                      Align4(sizeof(float) * 3 * size_t(h.detailVertCount)) + Align4(4 * size_t(h.detailTriCount)) +
                      Align4(sizeof(dtBVNode) * size_t(h.bvNodeCount)) +
                      Align4(sizeof(dtOffMeshConnection) * size_t(h.offMeshConCount));
  if (need > size) {
    return ParseError(where + ": tile data is truncated (" + std::to_string(size) + " bytes, its header needs " +
                      std::to_string(need) + ")");
  }
  const uint8_t* p = data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount));
  for (int i = 0; i < h.polyCount; ++i) {
    dtPoly poly;
    std::memcpy(&poly, p + sizeof(dtPoly) * i, sizeof(poly));
    if (poly.vertCount > DT_VERTS_PER_POLYGON) return ParseError(where + ": polygon with too many vertices");
    for (int k = 0; k < poly.vertCount; ++k) {
      if (poly.verts[k] >= h.vertCount) return ParseError(where + ": polygon vertex index out of range");
      const unsigned short nei = poly.neis[k];
      if (!(nei & DT_EXT_LINK) && nei != 0 && nei - 1 >= h.polyCount)
        return ParseError(where + ": polygon neighbour index out of range");
    }
  }
  p += Align4(sizeof(dtPoly) * size_t(h.polyCount)) + Align4(sizeof(dtLink) * size_t(h.maxLinkCount));
  for (int i = 0; i < h.detailMeshCount; ++i) {
    dtPolyDetail pd;
    std::memcpy(&pd, p + sizeof(dtPolyDetail) * i, sizeof(pd));
    if (size_t(pd.vertBase) + pd.vertCount > size_t(h.detailVertCount) ||
        size_t(pd.triBase) + pd.triCount > size_t(h.detailTriCount))
      return ParseError(where + ": detail mesh range out of bounds");
    dtPoly poly;
    std::memcpy(&poly, data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount)) +
                           sizeof(dtPoly) * i,
                sizeof(poly));
    const uint8_t* tris = data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount)) +
                          Align4(sizeof(dtPoly) * size_t(h.polyCount)) +
                          Align4(sizeof(dtLink) * size_t(h.maxLinkCount)) +
                          Align4(sizeof(dtPolyDetail) * size_t(h.detailMeshCount)) +
                          Align4(sizeof(float) * 3 * size_t(h.detailVertCount));
    for (int j = 0; j < pd.triCount; ++j) {
      for (int k = 0; k < 3; ++k) {
        if (tris[(pd.triBase + j) * 4 + k] >= poly.vertCount + pd.vertCount)
          return ParseError(where + ": detail triangle index out of range");
      }
    }
  }
  p += Align4(sizeof(dtPolyDetail) * size_t(h.detailMeshCount)) + Align4(sizeof(float) * 3 * size_t(h.detailVertCount)) +
       Align4(4 * size_t(h.detailTriCount));
  for (int i = 0; i < h.bvNodeCount; ++i) {
    dtBVNode node;
    std::memcpy(&node, p + sizeof(dtBVNode) * i, sizeof(node));
    if (node.i >= 0 ? node.i >= h.polyCount : i - node.i > h.bvNodeCount)
      return ParseError(where + ": bounding-volume tree index out of range");
  }
  p += Align4(sizeof(dtBVNode) * size_t(h.bvNodeCount));
  for (int i = 0; i < h.offMeshConCount; ++i) {
    dtOffMeshConnection con;
    std::memcpy(&con, p + sizeof(dtOffMeshConnection) * i, sizeof(con));
    if (con.poly >= h.polyCount) return ParseError(where + ": off-mesh connection polygon out of range");
  }
  return Status::Ok();
}

template <class T>
void Append(std::vector<uint8_t>* out, const T& v) {
  const auto* b = reinterpret_cast<const uint8_t*>(&v);
  out->insert(out->end(), b, b + sizeof(T));
}

// Little-endian reader over a byte buffer; every read is bounds-checked.
struct Reader {
  const std::vector<uint8_t>& bytes;
  size_t pos = 0;
  template <class T>
  bool Read(T* v) {
    if (bytes.size() - pos < sizeof(T)) return false;
    std::memcpy(v, bytes.data() + pos, sizeof(T));
    pos += sizeof(T);
    return true;
  }
};

void PutSettings(std::vector<uint8_t>* out, const NavMeshSettings& s) {
  const float floats[13] = {s.cell_size_m,      s.cell_height_m,      s.agent_height_m,   s.agent_radius_m,
                            s.agent_max_climb_m, s.agent_max_slope_deg, s.region_min_size, s.region_merge_size,
                            s.edge_max_len,      s.edge_max_error,      s.verts_per_poly,  s.detail_sample_dist,
                            s.detail_sample_max_error};
  for (float f : floats) Append(out, f);
  const uint8_t bools[4] = {s.filter_low_hanging_obstacles, s.filter_ledge_spans, s.filter_walkable_low_height_spans,
                            s.include_static_objects};
  for (uint8_t b : bools) Append(out, b);
}

bool GetSettings(Reader* r, NavMeshSettings* s) {
  float* floats[13] = {&s->cell_size_m,      &s->cell_height_m,      &s->agent_height_m,   &s->agent_radius_m,
                       &s->agent_max_climb_m, &s->agent_max_slope_deg, &s->region_min_size, &s->region_merge_size,
                       &s->edge_max_len,      &s->edge_max_error,      &s->verts_per_poly,  &s->detail_sample_dist,
                       &s->detail_sample_max_error};
  for (float* f : floats) {
    if (!r->Read(f)) return false;
  }
  bool* bools[4] = {&s->filter_low_hanging_obstacles, &s->filter_ledge_spans, &s->filter_walkable_low_height_spans,
                    &s->include_static_objects};
  for (bool* b : bools) {
    uint8_t v = 0;
    if (!r->Read(&v)) return false;
    *b = v != 0;
  }
  return true;
}

}  // namespace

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
  std::vector<double> sample_cdf;          // [k] sum of xz areas of sample_ref[0..k]
  std::vector<size_t> island_sample_begin; // [islands + 1]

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
    const dtStatus st = q->findNearestPoly(p, kPolyPickExt, &filter, ref, out);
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

Status NavMesh::Impl::Finalize() {
  const dtNavMesh* cn = cnav();
  const int max_tiles = cn->getMaxTiles();
  tile_base.assign(max_tiles, 0);
  num_polys = num_vertices = num_detail_tris = num_tiles = 0;
  bounds = Aabb();
  for (int it = 0; it < max_tiles; ++it) {
    const dtMeshTile* tile = cn->getTile(it);
    tile_base[it] = num_polys;
    if (!tile || !tile->header) continue;
    ++num_tiles;
    num_polys += tile->header->polyCount;
    num_vertices += tile->header->vertCount;
    num_detail_tris += tile->header->detailTriCount;
    bounds.Extend(ToVec(tile->header->bmin));
    bounds.Extend(ToVec(tile->header->bmax));
  }

  // habitat's removeZeroAreaPolys: polygons whose detail mesh has (almost) no area become DISABLED,
  // which also drops their WALK flag. Done before the islands so Build and Load agree.
  for (int it = 0; it < max_tiles; ++it) {
    const dtMeshTile* tile = cn->getTile(it);
    if (!tile || !tile->header) continue;
    for (int ip = 0; ip < tile->header->polyCount; ++ip) {
      const dtPoly* poly = &tile->polys[ip];
      if (poly->getType() == DT_POLYTYPE_OFFMESH_CONNECTION) continue;
      if (PolyDetailArea(tile, poly) < 1e-5f) nav->setPolyFlags(cn->getPolyRefBase(tile) | ip, kPolyFlagDisabled);
    }
  }

  // Islands: connected components of walkable polygons over Detour's links, numbered in polygon order.
  poly_island.assign(num_polys, -1);
  island_radius.clear();
  island_area.clear();
  std::vector<dtPolyRef> stack;
  std::vector<Vec3f> island_verts;
  for (int it = 0; it < max_tiles; ++it) {
    const dtMeshTile* tile = cn->getTile(it);
    if (!tile || !tile->header) continue;
    for (int ip = 0; ip < tile->header->polyCount; ++ip) {
      const dtPolyRef seed = cn->getPolyRefBase(tile) | ip;
      if (poly_island[tile_base[it] + ip] >= 0 || !Passes(&tile->polys[ip])) continue;
      const int island = static_cast<int>(island_radius.size());
      poly_island[tile_base[it] + ip] = island;
      stack.assign(1, seed);
      island_verts.clear();
      float area = 0;
      while (!stack.empty()) {
        const dtPolyRef ref = stack.back();
        stack.pop_back();
        const dtMeshTile* t = nullptr;
        const dtPoly* p = nullptr;
        cn->getTileAndPolyByRefUnsafe(ref, &t, &p);
        for (int k = 0; k < p->vertCount; ++k) island_verts.push_back(ToVec(&t->verts[p->verts[k] * 3]));
        if (p->getType() != DT_POLYTYPE_OFFMESH_CONNECTION) area += PolyDetailArea(t, p);
        for (unsigned int l = p->firstLink; l != DT_NULL_LINK; l = t->links[l].next) {
          const dtPolyRef nref = t->links[l].ref;
          if (!nref || poly_island[PolyIndex(nref)] >= 0) continue;
          const dtMeshTile* nt = nullptr;
          const dtPoly* np = nullptr;
          cn->getTileAndPolyByRefUnsafe(nref, &nt, &np);
          if (!Passes(np)) continue;
          poly_island[PolyIndex(nref)] = island;
          stack.push_back(nref);
        }
      }
      Vec3f centroid;
      for (const Vec3f& v : island_verts) centroid = centroid + v;
      centroid = centroid * (1.f / static_cast<float>(island_verts.size()));
      float radius = 0;
      for (const Vec3f& v : island_verts) radius = std::max(radius, Distance(v, centroid));
      island_radius.push_back(radius);
      island_area.push_back(area);
    }
  }
  total_area = 0;
  for (float a : island_area) total_area += a;

  // Sampling table, island by island.
  const int num_islands = static_cast<int>(island_radius.size());
  std::vector<std::vector<dtPolyRef>> by_island(num_islands);
  for (int it = 0; it < max_tiles; ++it) {
    const dtMeshTile* tile = cn->getTile(it);
    if (!tile || !tile->header) continue;
    for (int ip = 0; ip < tile->header->polyCount; ++ip) {
      const int island = poly_island[tile_base[it] + ip];
      if (island >= 0 && tile->polys[ip].getType() == DT_POLYTYPE_GROUND) {
        by_island[island].push_back(cn->getPolyRefBase(tile) | ip);
      }
    }
  }
  sample_ref.clear();
  sample_cdf.clear();
  island_sample_begin.assign(1, 0);
  double running = 0;
  for (const auto& refs : by_island) {
    for (dtPolyRef ref : refs) {
      const dtMeshTile* t = nullptr;
      const dtPoly* p = nullptr;
      cn->getTileAndPolyByRefUnsafe(ref, &t, &p);
      const float a = PolyAreaXz(t, p);
      if (!(a > 0)) continue;
      running += a;
      sample_ref.push_back(ref);
      sample_cdf.push_back(running);
    }
    island_sample_begin.push_back(sample_ref.size());
  }

  // Queries.
  spare.reset(dtAllocNavMeshQuery());
  BN_RETURN_IF_ERROR(ValidateQuery(spare.get()));
  num_slots = static_cast<size_t>(ThreadIndexBound());
  slots.reset(new Slot[num_slots]);
  return Status::Ok();
}

// The patched moveAlongSurface habitat-sim uses with allowSliding = false (Debian's Detour has no such
// flag): a breadth-first walk over the polygons the 2-D segment start->end actually enters. A polygon
// containing `end` ends the walk at `end`; otherwise the candidate is where the segment meets a wall
// edge, and the candidate nearest to `end` wins. Same search limits as Detour's (64 nodes, queue of 48,
// a circle around the segment). Returns the number of polygons on the way to the result (0 = none).
int NavMesh::Impl::MoveNoSliding(dtPolyRef start_ref, const float* start, const float* end, float* result,
                                 dtPolyRef* visited, int max_visited) const {
  constexpr int kMaxNodes = 64;
  constexpr int kMaxQueue = 48;
  dtPolyRef node_ref[kMaxNodes];
  int node_parent[kMaxNodes];
  bool node_closed[kMaxNodes];
  int num_nodes = 0;
  auto node_of = [&](dtPolyRef ref) -> int {
    for (int i = 0; i < num_nodes; ++i) {
      if (node_ref[i] == ref) return i;
    }
    if (num_nodes == kMaxNodes) return -1;
    node_ref[num_nodes] = ref;
    node_parent[num_nodes] = -1;
    node_closed[num_nodes] = false;
    return num_nodes++;
  };

  int queue[kMaxQueue];
  int head = 0, count = 0;
  const int start_node = node_of(start_ref);
  node_closed[start_node] = true;
  queue[0] = start_node;
  count = 1;

  float best_pos[3];
  dtVcopy(best_pos, start);
  float best_dist = FLT_MAX;
  int best_node = -1;

  float search_pos[3];
  dtVlerp(search_pos, start, end, 0.5f);
  const float search_rad_sqr = dtSqr(dtVdist(start, end) / 2.0f + 0.001f);

  const dtNavMesh* cn = cnav();
  float verts[DT_VERTS_PER_POLYGON * 3];
  while (count > 0) {
    const int cur = queue[head];
    head = (head + 1) % kMaxQueue;
    --count;
    const dtMeshTile* tile = nullptr;
    const dtPoly* poly = nullptr;
    cn->getTileAndPolyByRefUnsafe(node_ref[cur], &tile, &poly);
    const int nv = poly->vertCount;
    for (int i = 0; i < nv; ++i) dtVcopy(&verts[i * 3], &tile->verts[poly->verts[i] * 3]);

    if (dtPointInPolygon(end, verts, nv)) {
      best_node = cur;
      dtVcopy(best_pos, end);
      break;
    }

    for (int i = 0, j = nv - 1; i < nv; j = i++) {
      // Walkable neighbours across edge j -> i.
      constexpr int kMaxNeis = 8;
      dtPolyRef neis[kMaxNeis];
      int nneis = 0;
      if (poly->neis[j] & DT_EXT_LINK) {
        for (unsigned int k = poly->firstLink; k != DT_NULL_LINK; k = tile->links[k].next) {
          const dtLink& link = tile->links[k];
          if (link.edge != j || link.ref == 0) continue;
          const dtMeshTile* nt = nullptr;
          const dtPoly* np = nullptr;
          cn->getTileAndPolyByRefUnsafe(link.ref, &nt, &np);
          if (Passes(np) && nneis < kMaxNeis) neis[nneis++] = link.ref;
        }
      } else if (poly->neis[j]) {
        const unsigned int idx = static_cast<unsigned int>(poly->neis[j] - 1);
        const dtPolyRef ref = cn->getPolyRefBase(tile) | idx;
        if (Passes(&tile->polys[idx])) neis[nneis++] = ref;
      }

      const float* vj = &verts[j * 3];
      const float* vi = &verts[i * 3];
      float s = 0, t = 0;
      const bool crosses = dtIntersectSegSeg2D(vj, vi, start, end, s, t) && t >= 0 && t <= 1 && s >= 0 && s <= 1;
      if (nneis == 0) {
        // A wall: the move stops where the segment meets it.
        if (crosses) {
          float hit[3];
          dtVlerp(hit, vj, vi, s);
          const float d = dtVdist2DSqr(hit, end);
          if (d < best_dist) {
            dtVcopy(best_pos, hit);
            best_dist = d;
            best_node = cur;
          }
        }
        continue;
      }
      for (int k = 0; k < nneis; ++k) {
        const int node = node_of(neis[k]);
        if (node < 0 || node_closed[node]) continue;
        float tseg;
        if (dtDistancePtSegSqr2D(search_pos, vj, vi, tseg) > search_rad_sqr) continue;
        // Without sliding the segment itself must pass through this edge.
        if (!crosses) continue;
        if (count < kMaxQueue) {
          node_parent[node] = cur;
          node_closed[node] = true;
          queue[(head + count) % kMaxQueue] = node;
          ++count;
        }
      }
    }
  }

  int n = 0;
  if (best_node >= 0) {
    int chain[kMaxNodes];
    int len = 0;
    for (int node = best_node; node >= 0 && len < kMaxNodes; node = node_parent[node]) chain[len++] = node;
    for (int k = len - 1; k >= 0 && n < max_visited; --k) visited[n++] = node_ref[chain[k]];
  }
  dtVcopy(result, best_pos);
  return n;
}

float NavMesh::Impl::PathLength(const dtNavMeshQuery* q, const float* start, dtPolyRef start_ref,
                                const float* path_start, const float* end, dtPolyRef end_ref, const float* path_end,
                                std::vector<Vec3f>* points) const {
  if (path_start[0] == path_end[0] && path_start[1] == path_end[1] && path_start[2] == path_end[2]) {
    if (points) *points = {ToVec(path_start), ToVec(path_end)};
    return 0.f;
  }
  const int island = IslandOf(start_ref);
  if (island < 0 || island != IslandOf(end_ref)) return kInf;

  dtPolyRef polys[kMaxPathPolys];
  int num_polys = 0;
  dtStatus st = q->findPath(start_ref, end_ref, path_start, path_end, &filter, polys, &num_polys, kMaxPathPolys);
  // habitat: a partial path (node pool or 256-polygon buffer exhausted) counts as no path.
  if (st != DT_SUCCESS || num_polys == 0) return kInf;

  float straight[kMaxPathPolys * 3];
  int num_points = 0;
  st = q->findStraightPath(start, end, polys, num_polys, straight, nullptr, nullptr, &num_points, kMaxPathPolys, 0);
  if (st != DT_SUCCESS || num_points == 0) return kInf;

  float length = 0;
  for (int i = 1; i < num_points; ++i) length += Distance(ToVec(&straight[(i - 1) * 3]), ToVec(&straight[i * 3]));
  if (points) {
    points->resize(num_points);
    for (int i = 0; i < num_points; ++i) (*points)[i] = ToVec(&straight[i * 3]);
  }
  return length;
}

NavGoals NavMesh::Impl::PrepareGoals(const dtNavMeshQuery* q, const Vec3f* goals, size_t n) const {
  NavGoals g;
  g.requested.assign(goals, goals + n);
  g.poly.assign(n, 0);
  g.projected.assign(n, Vec3f{NAN, NAN, NAN});
  g.clamped.assign(n, Vec3f{NAN, NAN, NAN});
  g.island.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    float p[3], out[3];
    ToArr(goals[i], p);
    dtPolyRef ref = 0;
    if (!Project(q, p, &ref, out)) continue;
    g.poly[i] = ref;
    g.projected[i] = ToVec(out);
    g.island[i] = IslandOf(ref);
    float clamped[3];
    if (dtStatusSucceed(q->closestPointOnPolyBoundary(ref, p, clamped))) {
      g.clamped[i] = ToVec(clamped);
    } else {
      g.clamped[i] = g.projected[i];
    }
  }
  return g;
}

float NavMesh::Impl::Geodesic(const dtNavMeshQuery* q, const Vec3f& a, const NavGoals& goals, int* closest,
                              std::vector<Vec3f>* points) const {
  if (closest) *closest = -1;
  if (points) points->clear();
  float pa[3], start_pt[3];
  ToArr(a, pa);
  dtPolyRef start_ref = 0;
  if (!Project(q, pa, &start_ref, start_pt)) return kInf;
  const int island = IslandOf(start_ref);

  const size_t n = goals.size();
  // A goal that projects to the start's own point is at distance 0 (habitat's trivial path).
  for (size_t i = 0; i < n; ++i) {
    if (goals.poly[i] && goals.projected[i] == ToVec(start_pt)) {
      if (closest) *closest = static_cast<int>(i);
      if (points) *points = {ToVec(start_pt), ToVec(start_pt)};
      return 0.f;
    }
  }

  // Lower bound per goal: the straight path runs from `a` clamped onto the start polygon to the goal
  // clamped onto its polygon, so it is at least as long as the chord between those two points. Goals are
  // tried nearest-bound first and skipped once their bound exceeds the best length (with a margin far
  // above float rounding), which makes the pruning exact: the result is the minimum over all goals.
  float clamped_start[3];
  if (!dtStatusSucceed(q->closestPointOnPolyBoundary(start_ref, pa, clamped_start))) dtVcopy(clamped_start, start_pt);
  const Vec3f cs = ToVec(clamped_start);
  struct Candidate {
    float bound;
    uint32_t index;
  };
  Candidate stack_buf[16];
  std::vector<Candidate> heap_buf;
  Candidate* cand = stack_buf;
  if (n > 16) {
    heap_buf.resize(n);
    cand = heap_buf.data();
  }
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!goals.poly[i] || goals.island[i] != island || island < 0) continue;
    cand[m++] = {Distance(cs, goals.clamped[i]), static_cast<uint32_t>(i)};
  }
  std::sort(cand, cand + m, [](const Candidate& x, const Candidate& y) {
    return x.bound < y.bound || (x.bound == y.bound && x.index < y.index);
  });

  float best = kInf;
  std::vector<Vec3f> path_points;
  for (size_t k = 0; k < m; ++k) {
    if (cand[k].bound > best * (1.f + 1e-4f) + 1e-6f) break;
    const size_t i = cand[k].index;
    float pe[3], pp[3];
    ToArr(goals.requested[i], pe);
    ToArr(goals.projected[i], pp);
    const float len = PathLength(q, pa, start_ref, start_pt, pe, goals.poly[i], pp, points ? &path_points : nullptr);
    if (len < best) {
      best = len;
      if (closest) *closest = static_cast<int>(i);
      if (points) points->swap(path_points);
    }
  }
  return best;
}

NavMesh::NavMesh(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NavMesh::~NavMesh() = default;

Result<std::shared_ptr<NavMesh>> NavMesh::Build(const SceneMesh& mesh, const NavMeshSettings& s) {
  const std::string name = mesh.source_path.empty() ? std::string("scene mesh") : mesh.source_path;
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(s, name + " navmesh settings"));
  if (s.verts_per_poly > DT_VERTS_PER_POLYGON) {
    return InvalidArgument(name + ": navmesh setting 'verts_per_poly' = " + std::to_string(int(s.verts_per_poly)) +
                           " exceeds Detour's limit of " + std::to_string(DT_VERTS_PER_POLYGON));
  }
  const size_t num_verts = mesh.vertices.size();
  if (mesh.indices.empty() || num_verts == 0) return InvalidArgument(name + ": cannot build a navmesh from an empty mesh");
  if (mesh.indices.size() % 3 != 0) return InvalidArgument(name + ": index count is not a multiple of 3");
  if (num_verts > static_cast<size_t>(std::numeric_limits<int>::max() / 3) ||
      mesh.indices.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    return InvalidArgument(name + ": mesh too large for Recast");

  std::vector<float> verts(num_verts * 3);
  float bmin[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, bmax[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
  for (size_t i = 0; i < num_verts; ++i) {
    const Vec3f& v = mesh.vertices[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      return InvalidArgument(name + ": vertex " + std::to_string(i) + " is not finite");
    ToArr(v, &verts[i * 3]);
    dtVmin(bmin, &verts[i * 3]);
    dtVmax(bmax, &verts[i * 3]);
  }
  std::vector<int> tris(mesh.indices.size());
  for (size_t i = 0; i < tris.size(); ++i) {
    if (mesh.indices[i] >= num_verts) return InvalidArgument(name + ": triangle index out of range");
    tris[i] = static_cast<int>(mesh.indices[i]);
  }
  const int num_tris = static_cast<int>(tris.size() / 3);

  // habitat-sim's settings -> rcConfig mapping.
  rcConfig cfg;
  std::memset(&cfg, 0, sizeof(cfg));
  cfg.cs = s.cell_size_m;
  cfg.ch = s.cell_height_m;
  cfg.walkableSlopeAngle = s.agent_max_slope_deg;
  cfg.walkableHeight = static_cast<int>(std::ceil(s.agent_height_m / cfg.ch));
  cfg.walkableClimb = static_cast<int>(std::floor(s.agent_max_climb_m / cfg.ch));
  cfg.walkableRadius = static_cast<int>(std::ceil(s.agent_radius_m / cfg.cs));
  cfg.maxEdgeLen = static_cast<int>(s.edge_max_len / s.cell_size_m);
  cfg.maxSimplificationError = s.edge_max_error;
  cfg.minRegionArea = static_cast<int>(rcSqr(s.region_min_size));
  cfg.mergeRegionArea = static_cast<int>(rcSqr(s.region_merge_size));
  cfg.maxVertsPerPoly = static_cast<int>(s.verts_per_poly);
  cfg.detailSampleDist = s.detail_sample_dist < 0.9f ? 0 : s.cell_size_m * s.detail_sample_dist;
  cfg.detailSampleMaxError = s.cell_height_m * s.detail_sample_max_error;
  rcVcopy(cfg.bmin, bmin);
  rcVcopy(cfg.bmax, bmax);
  rcCalcGridSize(cfg.bmin, cfg.bmax, cfg.cs, &cfg.width, &cfg.height);
  // The heightfield keeps one span pointer per column; refuse grids that would take gigabytes.
  if (static_cast<double>(cfg.width) * cfg.height > 64e6) {
    return InvalidArgument(name + ": navmesh grid of " + std::to_string(cfg.width) + " x " + std::to_string(cfg.height) +
                           " cells is too large (scene extent / cell_size_m)");
  }

  BuildContext ctx;
  RecastWorkspace ws;
  auto fail = [&](const char* step) {
    return Internal(name + ": Recast " + step + " failed" + (ctx.errors.empty() ? "" : " (" + ctx.errors + ")"));
  };
  ws.solid = rcAllocHeightfield();
  if (!ws.solid || !rcCreateHeightfield(&ctx, *ws.solid, cfg.width, cfg.height, cfg.bmin, cfg.bmax, cfg.cs, cfg.ch))
    return fail("heightfield allocation");
  std::vector<unsigned char> areas(num_tris, 0);
  rcMarkWalkableTriangles(&ctx, cfg.walkableSlopeAngle, verts.data(), static_cast<int>(num_verts), tris.data(),
                          num_tris, areas.data());
  if (!rcRasterizeTriangles(&ctx, verts.data(), static_cast<int>(num_verts), tris.data(), areas.data(), num_tris,
                            *ws.solid, cfg.walkableClimb))
    return fail("rasterisation");
  if (s.filter_low_hanging_obstacles) rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *ws.solid);
  if (s.filter_ledge_spans) rcFilterLedgeSpans(&ctx, cfg.walkableHeight, cfg.walkableClimb, *ws.solid);
  if (s.filter_walkable_low_height_spans) rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *ws.solid);

  ws.chf = rcAllocCompactHeightfield();
  if (!ws.chf || !rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *ws.solid, *ws.chf))
    return fail("compact heightfield");
  if (!rcErodeWalkableArea(&ctx, cfg.walkableRadius, *ws.chf)) return fail("erosion");
  if (!rcBuildDistanceField(&ctx, *ws.chf)) return fail("distance field");
  if (!rcBuildRegions(&ctx, *ws.chf, 0, cfg.minRegionArea, cfg.mergeRegionArea)) return fail("watershed regions");
  ws.cset = rcAllocContourSet();
  if (!ws.cset || !rcBuildContours(&ctx, *ws.chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *ws.cset))
    return fail("contours");
  ws.pmesh = rcAllocPolyMesh();
  if (!ws.pmesh || !rcBuildPolyMesh(&ctx, *ws.cset, cfg.maxVertsPerPoly, *ws.pmesh)) return fail("polygon mesh");
  if (ws.pmesh->npolys == 0) {
    return InvalidArgument(name + ": no navigable area for an agent of radius " + std::to_string(s.agent_radius_m) +
                           " m, height " + std::to_string(s.agent_height_m) + " m, max climb " +
                           std::to_string(s.agent_max_climb_m) + " m, max slope " +
                           std::to_string(s.agent_max_slope_deg) + " deg");
  }
  ws.dmesh = rcAllocPolyMeshDetail();
  if (!ws.dmesh || !rcBuildPolyMeshDetail(&ctx, *ws.pmesh, *ws.chf, cfg.detailSampleDist, cfg.detailSampleMaxError,
                                          *ws.dmesh))
    return fail("detail mesh");

  for (int i = 0; i < ws.pmesh->npolys; ++i) {
    if (ws.pmesh->areas[i] == RC_WALKABLE_AREA) ws.pmesh->areas[i] = kPolyAreaGround;
    if (ws.pmesh->areas[i] == kPolyAreaGround) ws.pmesh->flags[i] = kPolyFlagWalk;
  }
  dtNavMeshCreateParams params;
  std::memset(&params, 0, sizeof(params));
  params.verts = ws.pmesh->verts;
  params.vertCount = ws.pmesh->nverts;
  params.polys = ws.pmesh->polys;
  params.polyAreas = ws.pmesh->areas;
  params.polyFlags = ws.pmesh->flags;
  params.polyCount = ws.pmesh->npolys;
  params.nvp = ws.pmesh->nvp;
  params.detailMeshes = ws.dmesh->meshes;
  params.detailVerts = ws.dmesh->verts;
  params.detailVertsCount = ws.dmesh->nverts;
  params.detailTris = ws.dmesh->tris;
  params.detailTriCount = ws.dmesh->ntris;
  params.walkableHeight = s.agent_height_m;
  params.walkableRadius = s.agent_radius_m;
  params.walkableClimb = s.agent_max_climb_m;
  rcVcopy(params.bmin, ws.pmesh->bmin);
  rcVcopy(params.bmax, ws.pmesh->bmax);
  params.cs = cfg.cs;
  params.ch = cfg.ch;
  params.buildBvTree = true;
  unsigned char* data = nullptr;
  int data_size = 0;
  if (!dtCreateNavMeshData(&params, &data, &data_size)) {
    return Internal(name + ": Detour could not create navmesh data (" + std::to_string(ws.pmesh->nverts) +
                    " vertices, " + std::to_string(ws.pmesh->npolys) + " polygons; Detour allows < 65535 vertices)");
  }

  auto impl = std::make_unique<Impl>();
  impl->filter.setIncludeFlags(kPolyFlagWalk);
  impl->filter.setExcludeFlags(0);
  impl->settings = s;
  impl->nav.reset(dtAllocNavMesh());
  if (!impl->nav || dtStatusFailed(impl->nav->init(data, data_size, DT_TILE_FREE_DATA))) {
    dtFree(data);
    return Internal(name + ": Detour could not initialise the navmesh");
  }
  BN_RETURN_IF_ERROR(impl->Finalize());
  if (!(impl->total_area > 0)) return InvalidArgument(name + ": navmesh has no navigable area (all polygons degenerate)");
  return std::shared_ptr<NavMesh>(new NavMesh(std::move(impl)));
}

std::vector<uint8_t> NavMesh::Serialize() const {
  const dtNavMesh* cn = impl_->cnav();
  std::vector<uint8_t> out;
  int32_t num_tiles = 0;
  for (int i = 0; i < cn->getMaxTiles(); ++i) {
    const dtMeshTile* tile = cn->getTile(i);
    if (tile && tile->header && tile->dataSize) ++num_tiles;
  }
  Append(&out, kNavMeshSetMagic);
  Append(&out, kNavMeshSetVersion);
  Append(&out, num_tiles);
  Append(&out, *cn->getParams());
  PutSettings(&out, impl_->settings);
  for (int i = 0; i < cn->getMaxTiles(); ++i) {
    const dtMeshTile* tile = cn->getTile(i);
    if (!tile || !tile->header || !tile->dataSize) continue;
    Append(&out, static_cast<uint32_t>(cn->getTileRef(tile)));
    Append(&out, static_cast<int32_t>(tile->dataSize));
    out.insert(out.end(), tile->data, tile->data + tile->dataSize);
  }
  return out;
}

Status NavMesh::Save(const std::string& path) const {
  const std::vector<uint8_t> bytes = Serialize();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return IoError(path + ": cannot open for writing");
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return IoError(path + ": write failed");
  return Status::Ok();
}

Result<std::shared_ptr<NavMesh>> NavMesh::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot open navmesh file");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return IoError(path + ": read failed");

  Reader r{bytes};
  int32_t magic = 0, version = 0, num_tiles = 0;
  dtNavMeshParams params;
  if (!r.Read(&magic) || !r.Read(&version) || !r.Read(&num_tiles) || !r.Read(&params))
    return ParseError(path + ": file is shorter than a .navmesh header (" + std::to_string(bytes.size()) + " bytes)");
  if (magic != kNavMeshSetMagic) return ParseError(path + ": not a habitat .navmesh file (bad magic, expected 'MSET')");
  if (version < 1 || version > kNavMeshSetVersion) {
    return ParseError(path + ": unsupported .navmesh version " + std::to_string(version) + " (supported: 1, 2)");
  }
  auto impl = std::make_unique<Impl>();
  impl->filter.setIncludeFlags(kPolyFlagWalk);
  impl->filter.setExcludeFlags(0);
  impl->source = path;
  if (version >= 2) {
    if (!GetSettings(&r, &impl->settings)) return ParseError(path + ": truncated navmesh settings block");
    impl->settings_known = true;
  } else {
    impl->settings = HabitatDefaultNavMeshSettings();
    impl->settings_known = false;
  }
  if (params.maxTiles < 1 || params.maxTiles > (1 << 16) || params.maxPolys < 1 || num_tiles < 0 ||
      num_tiles > params.maxTiles)
    return ParseError(path + ": invalid navmesh parameters (" + std::to_string(num_tiles) + " tiles, max tiles " +
                      std::to_string(params.maxTiles) + ")");
  impl->nav.reset(dtAllocNavMesh());
  if (!impl->nav || dtStatusFailed(impl->nav->init(&params)))
    return ParseError(path + ": Detour rejected the navmesh parameters");

  for (int i = 0; i < num_tiles; ++i) {
    const std::string where = path + ": tile " + std::to_string(i);
    uint32_t tile_ref = 0;
    int32_t data_size = 0;
    if (!r.Read(&tile_ref) || !r.Read(&data_size)) return ParseError(where + ": truncated tile header");
    if (tile_ref == 0 || data_size == 0) break;  // habitat stops reading at an empty tile entry
    if (data_size < 0 || static_cast<size_t>(data_size) > bytes.size() - r.pos)
      return ParseError(where + ": tile data size " + std::to_string(data_size) + " exceeds the file");
    BN_RETURN_IF_ERROR(ValidateTileBlob(bytes.data() + r.pos, static_cast<size_t>(data_size), where));
    auto* data = static_cast<unsigned char*>(dtAlloc(data_size, DT_ALLOC_PERM));
    if (!data) return Internal(where + ": out of memory");
    std::memcpy(data, bytes.data() + r.pos, data_size);
    r.pos += data_size;
    const dtStatus st = impl->nav->addTile(data, data_size, DT_TILE_FREE_DATA, tile_ref, nullptr);
    if (dtStatusFailed(st)) {
      dtFree(data);
      const char* why = dtStatusDetail(st, DT_WRONG_MAGIC)     ? "wrong magic"
                        : dtStatusDetail(st, DT_WRONG_VERSION) ? "wrong version"
                        : dtStatusDetail(st, DT_OUT_OF_MEMORY) ? "out of memory"
                                                               : "invalid tile or duplicate tile position";
      return ParseError(where + ": Detour rejected the tile (" + why + ")");
    }
  }
  BN_RETURN_IF_ERROR(impl->Finalize().With(path));
  if (impl->num_polys == 0) return ParseError(path + ": navmesh has no polygons");
  return std::shared_ptr<NavMesh>(new NavMesh(std::move(impl)));
}

const NavMeshSettings& NavMesh::settings() const { return impl_->settings; }
bool NavMesh::settings_known() const { return impl_->settings_known; }
const std::string& NavMesh::source() const { return impl_->source; }
Aabb NavMesh::bounds() const { return impl_->bounds; }

NavMeshStats NavMesh::Stats() const {
  NavMeshStats s;
  s.num_tiles = impl_->num_tiles;
  s.num_polys = impl_->num_polys;
  s.num_vertices = impl_->num_vertices;
  s.num_detail_triangles = impl_->num_detail_tris;
  s.num_islands = NumIslands();
  s.navigable_area_m2 = impl_->total_area;
  return s;
}

std::optional<Vec3f> NavMesh::Snap(const Vec3f& p) const {
  Impl::Lease q(*impl_);
  float in[3], out[3];
  ToArr(p, in);
  dtPolyRef ref = 0;
  if (!impl_->Project(q.get(), in, &ref, out)) return std::nullopt;
  return ToVec(out);
}

int NavMesh::IslandId(const Vec3f& p) const {
  Impl::Lease q(*impl_);
  float in[3], out[3];
  ToArr(p, in);
  dtPolyRef ref = 0;
  if (!impl_->Project(q.get(), in, &ref, out)) return -1;
  return impl_->IslandOf(ref);
}

int NavMesh::NumIslands() const { return static_cast<int>(impl_->island_radius.size()); }

float NavMesh::IslandRadius(int island) const {
  return island >= 0 && island < NumIslands() ? impl_->island_radius[island] : 0.f;
}

float NavMesh::NavigableArea(int island) const {
  if (island < 0) return impl_->total_area;
  return island < NumIslands() ? impl_->island_area[island] : 0.f;
}

bool NavMesh::IsNavigable(const Vec3f& p, float max_y_delta_m) const {
  Impl::Lease q(*impl_);
  float in[3], out[3];
  ToArr(p, in);
  dtPolyRef ref = 0;
  if (!impl_->Project(q.get(), in, &ref, out)) return false;
  const float dx = p.x - out[0], dz = p.z - out[2];
  return std::fabs(out[1] - p.y) <= max_y_delta_m && std::sqrt(dx * dx + dz * dz) <= 1e-2f;
}

NavGoals NavMesh::PrepareGoals(const Vec3f* goals, size_t num_goals) const {
  Impl::Lease q(*impl_);
  return impl_->PrepareGoals(q.get(), goals, num_goals);
}

float NavMesh::GeodesicDistance(const Vec3f& a, const NavGoals& goals, int* closest_goal) const {
  Impl::Lease q(*impl_);
  return impl_->Geodesic(q.get(), a, goals, closest_goal, nullptr);
}

float NavMesh::GeodesicDistance(const Vec3f& a, const Vec3f* goals, size_t num_goals, int* closest_goal) const {
  Impl::Lease q(*impl_);
  const NavGoals g = impl_->PrepareGoals(q.get(), goals, num_goals);
  return impl_->Geodesic(q.get(), a, g, closest_goal, nullptr);
}

float NavMesh::GeodesicDistance(const Vec3f& a, const Vec3f& b) const { return GeodesicDistance(a, &b, 1); }

std::vector<Vec3f> NavMesh::StraightPath(const Vec3f& a, const Vec3f& b) const {
  Impl::Lease q(*impl_);
  const NavGoals g = impl_->PrepareGoals(q.get(), &b, 1);
  std::vector<Vec3f> points;
  impl_->Geodesic(q.get(), a, g, nullptr, &points);
  return points;
}

StepResult NavMesh::TryStep(const Vec3f& from, const Vec3f& to) const {
  Impl::Lease lease(*impl_);
  const dtNavMeshQuery* q = lease.get();
  const Impl& im = *impl_;
  auto finish = [&](const Vec3f& end) {
    const Vec3f before = to - from, after = end - from;
    return StepResult{end, after.Dot(after) + 1e-5f < before.Dot(before)};
  };

  float start[3], target[3], path_start[3], end_proj[3];
  ToArr(from, start);
  ToArr(to, target);
  dtPolyRef start_ref = 0, end_ref = 0;
  if (!im.Project(q, start, &start_ref, path_start) || !im.Project(q, target, &end_ref, end_proj)) return finish(from);
  const int island = im.IslandOf(start_ref);
  if (island < 0 || island != im.IslandOf(end_ref)) return finish(from);

  float end_point[3];
  dtPolyRef visited[kMaxPathPolys];
  const int num_visited = im.MoveNoSliding(start_ref, path_start, target, end_point, visited, kMaxPathPolys);
  if (num_visited == 0) return finish(from);
  const dtPolyRef last = visited[num_visited - 1];
  float h = 0;
  if (dtStatusSucceed(q->getPolyHeight(last, end_point, &h))) end_point[1] = h;

  // habitat's fix for zero-width walls between islands: a point that projects onto another island is
  // nudged 0.1 mm towards the centre of the polygon the move ended in.
  dtPolyRef check_ref = 0;
  float check_pt[3];
  im.Project(q, end_point, &check_ref, check_pt);
  if (im.IslandOf(check_ref) != island) {
    const dtMeshTile* tile = nullptr;
    const dtPoly* poly = nullptr;
    im.cnav()->getTileAndPolyByRefUnsafe(last, &tile, &poly);
    Vec3f centre;
    for (int k = 0; k < poly->vertCount; ++k) centre = centre + ToVec(&tile->verts[poly->verts[k] * 3]);
    centre = centre * (1.f / poly->vertCount);
    const Vec3f dir = centre - ToVec(end_point);
    const float len = dir.Norm();
    if (len > 0) ToArr(ToVec(end_point) + dir * (1e-4f / len), end_point);
  }
  return finish(ToVec(end_point));
}

float NavMesh::DistanceToObstacle(const Vec3f& p, float max_search_radius_m) const {
  Impl::Lease q(*impl_);
  float in[3], proj[3];
  ToArr(p, in);
  dtPolyRef ref = 0;
  if (!impl_->Project(q.get(), in, &ref, proj)) return kInf;
  float dist = kInf, hit_pos[3], hit_normal[3];
  if (dtStatusFailed(q.get()->findDistanceToWall(ref, proj, max_search_radius_m, &impl_->filter, &dist, hit_pos,
                                                 hit_normal)))
    return kInf;
  return dist;
}

std::optional<Vec3f> NavMesh::RandomNavigablePoint(CounterRng& rng, int island) const {
  const Impl& im = *impl_;
  if (island >= NumIslands()) return std::nullopt;
  const size_t begin = island < 0 ? 0 : im.island_sample_begin[island];
  const size_t end = island < 0 ? im.sample_ref.size() : im.island_sample_begin[island + 1];
  if (begin == end) return std::nullopt;
  const double lo = begin == 0 ? 0.0 : im.sample_cdf[begin - 1];
  const double hi = im.sample_cdf[end - 1];
  const double u = lo + rng.Uniform() * (hi - lo);
  size_t k = static_cast<size_t>(std::upper_bound(im.sample_cdf.begin() + begin, im.sample_cdf.begin() + end, u) -
                                 im.sample_cdf.begin());
  k = std::min(k, end - 1);
  const dtPolyRef ref = im.sample_ref[k];
  const dtMeshTile* tile = nullptr;
  const dtPoly* poly = nullptr;
  im.cnav()->getTileAndPolyByRefUnsafe(ref, &tile, &poly);
  float verts[DT_VERTS_PER_POLYGON * 3], areas[DT_VERTS_PER_POLYGON];
  for (int i = 0; i < poly->vertCount; ++i) dtVcopy(&verts[i * 3], &tile->verts[poly->verts[i] * 3]);
  const float below_one = std::nextafter(1.f, 0.f);
  const float s = std::min(static_cast<float>(rng.Uniform()), below_one);
  const float t = std::min(static_cast<float>(rng.Uniform()), below_one);
  float pt[3];
  dtRandomPointInConvexPoly(verts, poly->vertCount, areas, s, t, pt);
  Impl::Lease q(*impl_);
  float h = 0;
  if (dtStatusSucceed(q.get()->getPolyHeight(ref, pt, &h))) pt[1] = h;
  return ToVec(pt);
}

NavMeshTriangles NavMesh::Triangles() const {
  NavMeshTriangles out;
  const dtNavMesh* cn = impl_->cnav();
  for (int it = 0; it < cn->getMaxTiles(); ++it) {
    const dtMeshTile* tile = cn->getTile(it);
    if (!tile || !tile->header) continue;
    for (int ip = 0; ip < tile->header->polyCount; ++ip) {
      const int island = impl_->poly_island[impl_->tile_base[it] + ip];
      const dtPoly* poly = &tile->polys[ip];
      if (island < 0 || poly->getType() != DT_POLYTYPE_GROUND) continue;
      const dtPolyDetail& pd = tile->detailMeshes[ip];
      for (int j = 0; j < pd.triCount; ++j) {
        const unsigned char* t = &tile->detailTris[(pd.triBase + j) * 4];
        for (int k = 0; k < 3; ++k) {
          out.vertices.push_back(t[k] < poly->vertCount
                                     ? ToVec(&tile->verts[poly->verts[t[k]] * 3])
                                     : ToVec(&tile->detailVerts[(pd.vertBase + (t[k] - poly->vertCount)) * 3]));
        }
        out.triangle_island.push_back(island);
      }
    }
  }
  return out;
}

}  // namespace bn
