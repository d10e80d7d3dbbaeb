#include "src/sim/metrics.h"

#include <algorithm>
#include <cmath>

namespace bn {

EpisodeMetrics ComputeMetrics(const EpisodeOutcome& o, float success_distance_m) {
  EpisodeMetrics m;
  const bool reachable = std::isfinite(o.final_distance_m) && std::isfinite(o.start_distance_m);
  m.success = (o.stop_called && reachable && o.final_distance_m < success_distance_m) ? 1.f : 0.f;
  if (reachable && o.start_distance_m > 0) {
    const float d0 = o.start_distance_m;
    const float ratio = d0 / std::max(d0, o.path_length_m);
    m.spl = m.success * ratio;
    m.soft_spl = std::max(0.f, 1.f - o.final_distance_m / d0) * ratio;
  } else if (reachable) {
    // Habitat divides by max(d0, L); with d0 = 0 SPL is 0 unless the agent never moved (0/0 -> NaN -> 0 in the code).
    m.spl = 0;
    m.soft_spl = 0;
  }
  if (m.success > 0 && o.actions > 0 && o.optimal_actions > 0) {
    m.aspl = static_cast<float>(std::min(o.optimal_actions, o.actions)) / static_cast<float>(o.actions);
  }
  return m;
}

}  // namespace bn
