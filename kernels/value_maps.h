#pragma once
// Value (affordance) maps over the navigable points, their fusion and the target p* (seed-code-facts §5,
// §5.1; SCR mapper.py@46b9ea8f:221-279, 376-411; paper §3-4, Algorithm 1). Plan stage. Pure.
//
// Every map is a float32 value per navigable point (one per navigable fine cell, CollectNavigableCells
// order), computed from d = the distance of the point to a source set (distance_transform.h / the gather
// helpers below). Arithmetic is float32 like the seed's torch/numpy code.
#include <cstdint>
#include <vector>

#include "kernels/distance_transform.h"
#include "kernels/grid.h"
#include "kernels/kernel_status.h"
#include "kernels/span.h"

namespace bn::kernels {

// Distance normalisation (the one paper-vs-code switch inside the maps).
enum class Normalization {
  kCodeMinMax,  // (d - min d) / (max d - min d + 1e-6) over all navigable points (seed, default)
  kPaperMax,    // d / max d (paper Algorithm 1)
};

// out[i] = normalised d[i] (float32). Entries with d = +inf are ignored for min/max and get 1.
// All-infinite input (an empty source set) gives all ones. out may alias d.
void NormalizeDistances(Span<const float> d, Normalization mode, Span<float> out);

// The proximity map V_x = 1 - norm(d) where d <= radius, else 0 (the seed zeroes d > radius). Returns zeros
// when every d is +inf (empty source set: "every branch returns zeros when its input cloud is empty").
// Used for: FPE action 'Explore' A (frontier points, r_FPE = 0.2 m), semantic S (landmark points, 1.5 m;
// 0.1 m when approaching). out must not alias distance_m.
void ProximityValueMap(Span<const float> distance_m, float radius_m, Normalization mode, Span<float> out);

// Trajectory map H = norm(d_traj) (far from visited places -> 1). Zeros when every d is +inf.
void TrajectoryValueMap(Span<const float> distance_m, Normalization mode, Span<float> out);

// Distances from navigable cells to a seed set, read off an EDT (distance_transform.h):
// out[i] = sqrt(dist2[cell_i]) * resolution_m.
void GatherPlanarDistances(ConstGridView<float> dist2, double resolution_m, Span<const int32_t> nav_cells,
                           Span<float> out);

// The same with the height difference to the nearest seed (the seed's 3-D pointcloud_distance, e.g. the
// trajectory map: camera positions at h ~ 0, navigable points at h ~ -0.88):
// out[i] = sqrt(dist2 * res^2 + (nav_h[cell_i] - seed_h[nearest_i])^2). Exact when the 2-D nearest seed is
// also the 3-D nearest, i.e. when the seeds share one height (a single-floor trajectory).
void GatherDistancesWithHeight(ConstGridView<float> dist2, ConstGridView<int32_t> nearest, ConstGridView<float> seed_h,
                               ConstGridView<float> nav_h, double resolution_m, Span<const int32_t> nav_cells,
                               Span<float> out);

struct ObstacleMaskParams {
  float clearance_m = 0.25f;  // O = 0 where the 3-D distance to the obstacle cloud < 0.25 m (mapper :227)
  bool use_height = true;     // 3-D distance with the columns' lowest obstacle heights (seed); false: 2-D
};

struct ObstacleMaskScratch {
  std::vector<uint8_t> seeds;
  std::vector<float> dist2;
  std::vector<int32_t> nearest;
  std::vector<float> d3;
  EdtScratch edt;
};

// blocked_out[i] = 1 where the seed's obstacle map O is 0 (mapper :221-228):
//   * the 3-D distance from navigable point i (cell centre at height nav_h) to the nearest obstacle point
//     (column centre at its lowest obstacle height obstacle_min_h; a navigable point above that height is
//     vertically level with the column) is < clearance_m;
//   * or it equals the minimum of that distance over all navigable points ((d - min)/(...) == 0: the
//     normalisation quirk, which matters only when no point is within the clearance);
//   * or there is no obstacle at all (the seed returns zeros for an empty obstacle cloud).
// obstacle_min_h, nav_h: the fine layers (same shape); resolution_m: their cell size.
KernelStatus ObstacleMask(ConstGridView<float> obstacle_min_h, ConstGridView<float> nav_h, double resolution_m,
                          Span<const int32_t> nav_cells, const ObstacleMaskParams& params, ObstacleMaskScratch* scratch,
                          Span<uint8_t> blocked_out);

// How the maps are fused (mapper :376-411). Missing maps are passed as empty spans (zeros).
struct FusionParams {
  float divisor = 3.0f;  // V = (S + A + H [+ I]) / divisor
  bool clip = true;      // V = clip(V, clip_min, clip_max)
  float clip_min = 0.1f;
  float clip_max = 1.0f;
  bool apply_obstacle_mask = true;  // V[blocked] = 0

  // FPE / SHF normal plans: (S + A + H) / 3, clip [0.1, 1], obstacle mask (seed default).
  static FusionParams CodeMean3() { return FusionParams{}; }
  // InstructNav default mode with the intuition map: (S + A + I + H) / 4.
  static FusionParams CodeMean4() {
    FusionParams p;
    p.divisor = 4.0f;
    return p;
  }
  // LFG (action_only): V = A, no clip, no mask.
  static FusionParams ActionOnly() {
    FusionParams p;
    p.divisor = 1.0f;
    p.clip = false;
    p.apply_obstacle_mask = false;
    return p;
  }
  // Failure mode after a controller error: V = clip(A, 0.1, 1), masked (pass only A).
  static FusionParams FailureMode() {
    FusionParams p;
    p.divisor = 1.0f;
    return p;
  }
  // Paper text (§4.1): V_aff = V_act + V_traj (sum, no clip), obstacles masked.
  static FusionParams PaperSum() {
    FusionParams p;
    p.divisor = 1.0f;
    p.clip = false;
    return p;
  }
};

// out[i] = fused value. Non-empty inputs must all have out.size() entries; blocked may be empty when the
// mask is off. Errors: kInvalidArgument on a length mismatch.
KernelStatus FuseValueMaps(Span<const float> semantic, Span<const float> action, Span<const float> trajectory,
                           Span<const float> intuition, Span<const uint8_t> blocked, const FusionParams& params,
                           Span<float> out);

struct ValueArgmax {
  int32_t index = -1;  // -1 only for an empty map
  float value = 0;
};

// np.argmax: the first index holding the maximum. The seed's target p* (mapper via objnav_agent :290).
// "max V == 0" (value == 0) is the seed's trigger for the fallback plan (§5.1(4)).
ValueArgmax ArgmaxFirst(Span<const float> values);

// action_map.any(): true when some entry is non-zero (NaN counts as non-zero, like numpy).
bool AnyNonZero(Span<const float> values);

// What one plan appends to the seed's action-affordance trajectory (objnav_agent :281-287, mapper :388):
// false for an approach (complete_flag) plan, else the action map's any(). When the plan fell back
// (max V == 0), pass the fallback's action map: the fallback overwrites the recorded value. The
// "empty AVM rate" of the paper's Table 3 is the fraction of false entries.
inline bool PlanRecordsNonEmptyActionMap(bool approach_plan, Span<const float> action_map) {
  return !approach_plan && AnyNonZero(action_map);
}

}  // namespace bn::kernels

namespace bn::kernels {

// SHF / LFG 'LLM' action map (mapper :293-300, r_SHF = 0.1 m): A(p) = score of the highest-numbered
// frontier cluster with a point within radius_m (2-D, d <= radius) of p, else 0 (the seed paints clusters in
// order, later ones overwrite). cluster_cells: fine grid holding, per cell, the highest cluster id among the
// frontier points rasterised into it (-1: none; RasterizePoints-style). The search is a window of
// ceil(radius / res) cells around each navigable cell, measured between cell centres.
// Errors: kInvalidArgument on a length/shape mismatch.
KernelStatus ClusterScoreActionMap(ConstGridView<int32_t> cluster_cells, double resolution_m,
                                   Span<const int32_t> nav_cells, Span<const float> cluster_scores, float radius_m,
                                   Span<float> out);

}  // namespace bn::kernels
