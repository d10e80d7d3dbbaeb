#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "src/nav/navmesh_impl.h"

namespace bn {

using namespace navmesh_detail;

namespace {

// `.navmesh` container (habitat-sim PathFinder.cpp): 'MSET', version 1 (no settings) or 2.
constexpr int32_t kNavMeshSetMagic = 'M' << 24 | 'S' << 16 | 'E' << 8 | 'T';
constexpr int32_t kNavMeshSetVersion = 2;
constexpr size_t kSetHeaderBytes = 12 + 28;  // magic, version, numTiles + dtNavMeshParams
constexpr size_t kSettingsBytes = 13 * 4 + 4;
constexpr size_t kTileHeaderBytes = 8;  // uint32 tileRef, int32 dataSize

static_assert(sizeof(dtNavMeshParams) == 28, "dtNavMeshParams layout differs from habitat's files");
static_assert(sizeof(dtPolyRef) == 4, "habitat files need 32-bit poly refs (DT_POLYREF64 off)");

size_t Align4(size_t x) { return (x + 3) & ~size_t(3); }

bool AllFinite(const uint8_t* floats, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    float f;
    std::memcpy(&f, floats + sizeof(float) * i, sizeof(f));
    if (!std::isfinite(f)) return false;
  }
  return true;
}

// dtPolyDetail triangles keep a 2-bit flag per edge in their fourth byte; DT_DETAIL_EDGE_BOUNDARY marks the edges
// on the polygon's outline.
constexpr int kAnyBoundaryEdge = DT_DETAIL_EDGE_BOUNDARY | DT_DETAIL_EDGE_BOUNDARY << 2 | DT_DETAIL_EDGE_BOUNDARY << 4;

// Far larger than any building; small enough that Detour's squared distances stay finite floats.
constexpr float kMaxCoordinateM = 1e6f;

bool AllWithin(const uint8_t* floats, size_t n, float bound) {
  for (size_t i = 0; i < n; ++i) {
    float f;
    std::memcpy(&f, floats + sizeof(float) * i, sizeof(f));
    if (!(std::fabs(f) <= bound)) return false;
  }
  return true;
}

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
  const int counts[] = {h.polyCount,       h.vertCount,      h.maxLinkCount, h.detailMeshCount,
                        h.detailVertCount, h.detailTriCount, h.bvNodeCount,  h.offMeshConCount};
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
  // Detour's funnel (findStraightPath) never advances past a NaN or infinite corner: it loops forever. Coordinates
  // beyond kMaxCoordinateM make Detour's squared distances overflow to infinity, which it does not expect either.
  if (!AllFinite(data + Align4(sizeof(dtMeshHeader)), 3 * size_t(h.vertCount)))
    return ParseError(where + ": tile has a vertex that is not a finite number");
  // The tile's bounds become the navmesh's bounds (and query boxes): the same limits as the vertices.
  float box[6];
  std::memcpy(box, h.bmin, sizeof(h.bmin));
  std::memcpy(box + 3, h.bmax, sizeof(h.bmax));
  if (!AllWithin(reinterpret_cast<const uint8_t*>(box), 6, kMaxCoordinateM) || box[0] > box[3] || box[1] > box[4] ||
      box[2] > box[5]) {
    return ParseError(where + ": tile bounds are not finite, ordered and within " +
                      std::to_string(int(kMaxCoordinateM)) + " m");
  }
  if (!AllWithin(data + Align4(sizeof(dtMeshHeader)), 3 * size_t(h.vertCount), kMaxCoordinateM))
    return ParseError(where + ": tile has a vertex farther than " + std::to_string(int(kMaxCoordinateM)) +
                      " m from the origin");
  const uint8_t* p = data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount));
  for (int i = 0; i < h.polyCount; ++i) {
    dtPoly poly;
    std::memcpy(&poly, p + sizeof(dtPoly) * i, sizeof(poly));
    if (poly.vertCount > DT_VERTS_PER_POLYGON) return ParseError(where + ": polygon with too many vertices");
    // Detour reads a ground polygon's detail mesh by polygon index and an off-mesh connection's two end points
    // without looking at the counts.
    // Detour knows two polygon types and reads every other as ground (then by its detail mesh).
    if (poly.getType() > DT_POLYTYPE_OFFMESH_CONNECTION) {
      return ParseError(where + ": polygon " + std::to_string(i) + " has an unknown type");
    }
    if (poly.getType() == DT_POLYTYPE_GROUND) {
      if (poly.vertCount < 3) return ParseError(where + ": polygon with fewer than 3 vertices");
      if (i >= h.detailMeshCount) return ParseError(where + ": polygon " + std::to_string(i) + " has no detail mesh");
    } else if (poly.vertCount != 2) {
      return ParseError(where + ": off-mesh connection polygon without exactly 2 end points");
    }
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
    std::memcpy(
        &poly,
        data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount)) + sizeof(dtPoly) * i,
        sizeof(poly));
    const uint8_t* tris = data + Align4(sizeof(dtMeshHeader)) + Align4(sizeof(float) * 3 * size_t(h.vertCount)) +
                          Align4(sizeof(dtPoly) * size_t(h.polyCount)) +
                          Align4(sizeof(dtLink) * size_t(h.maxLinkCount)) +
                          Align4(sizeof(dtPolyDetail) * size_t(h.detailMeshCount)) +
                          Align4(sizeof(float) * 3 * size_t(h.detailVertCount));
    // getPolyHeight falls back to the nearest detail edge, and finds none (then reads through a null pointer) when
    // the polygon has no detail triangle or only degenerate ones.
    if (poly.getType() == DT_POLYTYPE_GROUND && pd.triCount == 0)
      return ParseError(where + ": polygon " + std::to_string(i) + " has an empty detail mesh");
    int boundary = 0;
    for (int j = 0; j < pd.triCount; ++j) {
      const uint8_t* t = tris + (size_t(pd.triBase) + j) * 4;
      for (int k = 0; k < 3; ++k) {
        if (t[k] >= poly.vertCount + pd.vertCount) return ParseError(where + ": detail triangle index out of range");
      }
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        return ParseError(where + ": polygon " + std::to_string(i) + " has a degenerate detail triangle");
      boundary |= t[3] & kAnyBoundaryEdge;
    }
    // closestPointOnPoly snaps a point outside the polygon to its detail mesh's boundary edges, and reads
    // through a null pointer when there are none.
    if (poly.getType() == DT_POLYTYPE_GROUND && boundary == 0)
      return ParseError(where + ": polygon " + std::to_string(i) + " has no boundary edge in its detail mesh");
  }
  p += Align4(sizeof(dtPolyDetail) * size_t(h.detailMeshCount));
  if (!AllFinite(p, 3 * size_t(h.detailVertCount)))
    return ParseError(where + ": tile has a detail vertex that is not a finite number");
  if (!AllWithin(p, 3 * size_t(h.detailVertCount), kMaxCoordinateM))
    return ParseError(where + ": tile has a detail vertex farther than " + std::to_string(int(kMaxCoordinateM)) +
                      " m from the origin");
  p += Align4(sizeof(float) * 3 * size_t(h.detailVertCount)) + Align4(4 * size_t(h.detailTriCount));
  for (int i = 0; i < h.bvNodeCount; ++i) {
    dtBVNode node;
    std::memcpy(&node, p + sizeof(dtBVNode) * i, sizeof(node));
    // A negative index is an escape offset: the subtree it skips must end inside the tree (int64: -node.i can be 2^31).
    if (node.i >= 0 ? node.i >= h.polyCount : int64_t{i} - node.i > h.bvNodeCount)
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
  const float floats[13] = {
      s.cell_size_m,         s.cell_height_m,      s.agent_height_m,         s.agent_radius_m, s.agent_max_climb_m,
      s.agent_max_slope_deg, s.region_min_size,    s.region_merge_size,      s.edge_max_len,   s.edge_max_error,
      s.verts_per_poly,      s.detail_sample_dist, s.detail_sample_max_error};
  for (float f : floats) Append(out, f);
  const uint8_t bools[4] = {s.filter_low_hanging_obstacles, s.filter_ledge_spans, s.filter_walkable_low_height_spans,
                            s.include_static_objects};
  for (uint8_t b : bools) Append(out, b);
}

bool GetSettings(Reader* r, NavMeshSettings* s) {
  float* floats[13] = {&s->cell_size_m,
                       &s->cell_height_m,
                       &s->agent_height_m,
                       &s->agent_radius_m,
                       &s->agent_max_climb_m,
                       &s->agent_max_slope_deg,
                       &s->region_min_size,
                       &s->region_merge_size,
                       &s->edge_max_len,
                       &s->edge_max_error,
                       &s->verts_per_poly,
                       &s->detail_sample_dist,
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
  return Deserialize(bytes, path);
}

Result<std::shared_ptr<NavMesh>> NavMesh::Deserialize(const std::vector<uint8_t>& bytes, const std::string& path) {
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
  // A 32-bit poly ref holds salt, tile and polygon bits; Detour needs at least 10 salt bits and does not check.
  auto bits = [](int n) {
    int b = 0;
    while (b < 31 && (1 << b) < n) ++b;
    return b;
  };
  if (params.maxTiles < 1 || params.maxTiles > (1 << 16) || params.maxPolys < 1 || num_tiles < 0 ||
      num_tiles > params.maxTiles || bits(params.maxTiles) + bits(params.maxPolys) > 22)
    return ParseError(path + ": invalid navmesh parameters (" + std::to_string(num_tiles) + " tiles, max tiles " +
                      std::to_string(params.maxTiles) + ", max polygons per tile " + std::to_string(params.maxPolys) +
                      ")");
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

}  // namespace bn
