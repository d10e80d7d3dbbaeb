#include "src/eval/episode_rows.h"

#include <cmath>

namespace bn {

namespace {
// JSON has no infinity: an unreachable goal is reported as -1.
double Finite(double v) { return std::isfinite(v) ? v : -1.0; }
}  // namespace

const char* FailureCause(const EpisodeBatch& b, int slot, const PolicyEpisodeStats& stats) {
  if (b.metrics[slot].success > 0) return "success";
  // A bad stop at the end of an approach to a goal that was only a detector's false positive.
  if (b.stop_called[slot]) return stats.last_goal_false ? "false_detection_stop" : "bad_stop";
  if (!b.target_seen[slot]) return "never_saw_target";
  // Out of steps: having registered the goal, it was on its way (timeout); otherwise it saw the goal
  // without ever going for it.
  return stats.target_detected ? "timeout" : "saw_target_not_reached";
}

EpisodeRow FinishedEpisodeRow(const BatchSimulator& sim, int slot, const PolicyEpisodeStats& stats, double wall_s) {
  const EpisodeBatch& b = sim.batch();
  const EpisodeSpec& spec = *b.episode[slot];
  EpisodeRow row;
  row.scene_id = spec.scene_id;
  row.episode_id = spec.episode_id;
  row.object_category = spec.object_category;
  row.success = b.metrics[slot].success;
  row.spl = b.metrics[slot].spl;
  row.soft_spl = b.metrics[slot].soft_spl;
  row.aspl = b.metrics[slot].aspl;
  row.steps = b.steps[slot];
  row.path_length_m = b.path_length_m[slot];
  row.geodesic_m = b.start_distance_m[slot];
  row.optimal_actions = b.optimal_actions[slot];
  row.distance_to_goal_m = Finite(b.distance_to_goal_m[slot]);
  row.failure_cause = FailureCause(b, slot, stats);
  row.plans = stats.plans;
  row.empty_avm_plans = stats.empty_avm_plans;
  if (sim.detector_enabled()) row.false_goal_registrations = stats.false_goal_registrations;
  row.api_calls = stats.api_calls;
  row.prompt_tokens = stats.prompt_tokens;
  row.completion_tokens = stats.completion_tokens;
  row.cost_usd = stats.cost_usd;
  row.llm_fallbacks = stats.llm_fallbacks;
  row.llm_retries = stats.llm_retries;
  row.llm_wait_s = stats.llm_wait_s;
  row.wall_s = wall_s;
  return row;
}

EpisodeRow ErrorEpisodeRow(const EpisodeSpec& spec, const std::string& error) {
  EpisodeRow row;
  row.scene_id = spec.scene_id;
  row.episode_id = spec.episode_id;
  row.object_category = spec.object_category;
  row.failure_cause = "error";
  row.error = error;
  return row;
}

}  // namespace bn
