#include <DetourCommon.h>
#include <DetourNavMeshBuilder.h>
#include <Recast.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include "src/nav/navmesh_impl.h"
#include "src/scene/scene_mesh.h"

namespace bn {

using namespace navmesh_detail;

namespace {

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

}  // namespace

Result<std::shared_ptr<NavMesh>> NavMesh::Build(const SceneMesh& mesh, const NavMeshSettings& s) {
  const std::string name = mesh.source_path.empty() ? std::string("scene mesh") : mesh.source_path;
  BN_RETURN_IF_ERROR(ValidateNavMeshSettings(s, name + " navmesh settings"));
  if (s.verts_per_poly > DT_VERTS_PER_POLYGON) {
    return InvalidArgument(name + ": navmesh setting 'verts_per_poly' = " + std::to_string(int(s.verts_per_poly)) +
                           " exceeds Detour's limit of " + std::to_string(DT_VERTS_PER_POLYGON));
  }
  const size_t num_verts = mesh.vertices.size();
  if (mesh.indices.empty() || num_verts == 0)
    return InvalidArgument(name + ": cannot build a navmesh from an empty mesh");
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
    return InvalidArgument(name + ": navmesh grid of " + std::to_string(cfg.width) + " x " +
                           std::to_string(cfg.height) + " cells is too large (scene extent / cell_size_m)");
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
  // navmesh.non_walkable: still rasterised (solid, so it blocks and bounds), never a walkable surface.
  if (mesh.triangle_non_walkable.size() == static_cast<size_t>(num_tris)) {
    for (int t = 0; t < num_tris; ++t) {
      if (mesh.triangle_non_walkable[static_cast<size_t>(t)]) areas[static_cast<size_t>(t)] = RC_NULL_AREA;
    }
  }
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
  if (!ws.dmesh ||
      !rcBuildPolyMeshDetail(&ctx, *ws.pmesh, *ws.chf, cfg.detailSampleDist, cfg.detailSampleMaxError, *ws.dmesh))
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
  if (!(impl->total_area > 0))
    return InvalidArgument(name + ": navmesh has no navigable area (all polygons degenerate)");
  return std::shared_ptr<NavMesh>(new NavMesh(std::move(impl)));
}

}  // namespace bn
