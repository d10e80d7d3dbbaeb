#pragma once
// An optional per-slot hook that the map-based policies (FPE, SHF, LFG, InstructNav-GT) call after every
// plan, for `batchnav eval --save-vis`, and the interface through which it is attached. A slot without an observer (the
// default) pays nothing. The hook runs on the worker thread that plans the slot; one observer belongs to one slot, so
// it needs no lock. Everything in the view is valid only during the call: copy what you keep.
#include <cstdint>

#include "kernels/depth_projection.h"
#include "kernels/grid.h"
#include "kernels/span.h"

namespace bn {

struct FpeEpisodeMap;
struct FpePlanResult;

struct PlanSnapshotView {
  int64_t step = 0;                                       // the episode's step count when the plan was made
  const FpeEpisodeMap* map = nullptr;                     // the episode map the plan read
  kernels::Span<const int32_t> nav_cells;                 // fine-cell indices (iy * width + ix) of navigable cells
  kernels::Span<const float> values;                      // fused value V per nav cell (what A* and p* used)
  kernels::Span<const float> action;                      // action value map A per nav cell
  kernels::Span<const kernels::Point2d> frontier_points;  // mapper frame, metres
  const FpePlanResult* plan = nullptr;                    // kind, target p*, A* path, waypoint
  kernels::MapCameraPose camera;                          // mapper frame, at the plan
};

class PlanObserver {
 public:
  virtual ~PlanObserver() = default;
  virtual void OnPlan(const PlanSnapshotView& plan) = 0;
};

// The optional side of a policy that `--save-vis` talks to: the map-based policies (MapPolicy, src/sim/
// map_policy.h) implement it, the others (oracle, random) do not, and src/sim/policy.h knows nothing of it.
class PlanObservable {
 public:
  virtual ~PlanObservable() = default;
  // `observer` is called after every plan of `slot` (nullptr = off; it outlives the slot's episode).
  virtual void SetPlanObserver(int slot, PlanObserver* observer) = 0;
  // The slot's episode map (valid until the slot's next Reset).
  virtual const FpeEpisodeMap* EpisodeMapOf(int slot) const = 0;
};

}  // namespace bn
