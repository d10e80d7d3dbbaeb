#pragma once
// ObjectNav episode metrics as Habitat defines them (habitat-formats.md §2.2) plus ASPL (seed-code-facts §8).
#include <cstdint>

namespace bn {

struct EpisodeMetrics {
  float success = 0;   // 1 if STOP was called with distance_to_goal_m < success_distance_m
  float spl = 0;       // success * d0 / max(d0, path length)
  float soft_spl = 0;  // max(0, 1 - d_T / d0) * d0 / max(d0, path length); independent of STOP
  float aspl = 0;      // success * min(a*, a) / a, a = actions taken incl. STOP, a* = optimal action count
};

struct EpisodeOutcome {
  bool stop_called = false;
  float start_distance_m = 0;    // d0: geodesic start -> nearest goal view point, recomputed at reset
  float final_distance_m = 0;    // d_T: geodesic distance when the episode ended
  float path_length_m = 0;       // sum of Euclidean distances between consecutive positions
  int32_t actions = 0;           // actions taken, STOP included
  int32_t optimal_actions = -1;  // greedy-follower action count incl. STOP; -1 if unknown
};

EpisodeMetrics ComputeMetrics(const EpisodeOutcome& outcome, float success_distance_m);

}  // namespace bn
