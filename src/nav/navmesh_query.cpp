#include <DetourCommon.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "src/nav/navmesh_impl.h"

namespace bn {

using namespace navmesh_detail;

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
  if (dtStatusFailed(
          q.get()->findDistanceToWall(ref, proj, max_search_radius_m, &impl_->filter, &dist, hit_pos, hit_normal)))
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

}  // namespace bn
