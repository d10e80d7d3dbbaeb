#include <DetourCommon.h>

#include <algorithm>

#include "src/nav/navmesh_impl.h"

namespace bn {

using namespace navmesh_detail;

namespace {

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

}  // namespace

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

NavMesh::NavMesh(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NavMesh::~NavMesh() = default;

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

int NavMesh::NumIslands() const { return static_cast<int>(impl_->island_radius.size()); }

float NavMesh::IslandRadius(int island) const {
  return island >= 0 && island < NumIslands() ? impl_->island_radius[island] : 0.f;
}

float NavMesh::NavigableArea(int island) const {
  if (island < 0) return impl_->total_area;
  return island < NumIslands() ? impl_->island_area[island] : 0.f;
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
