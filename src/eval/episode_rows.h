#pragma once
// One result row per episode, built the same way by the evaluator (episodes.jsonl) and the Python BatchEnv
// (the per-slot `final_info` dicts), so both report identical metrics for the same episode.
#include <string>

#include "src/eval/results.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/policy.h"

namespace bn {

// Why a finished episode ended: success | bad_stop | false_detection_stop (a bad stop at a goal registered from a
// detector's false positive) | never_saw_target | timeout | saw_target_not_reached.
const char* FailureCause(const EpisodeBatch& batch, int slot, const PolicyEpisodeStats& stats);

// The row of the episode that just finished in `slot` (its metrics are final: sim.finished() listed it).
EpisodeRow FinishedEpisodeRow(const BatchSimulator& sim, int slot, const PolicyEpisodeStats& stats, double wall_s);

// The row of an episode that could not run (invalid episode, scene that does not load, start off the navmesh).
EpisodeRow ErrorEpisodeRow(const EpisodeSpec& spec, const std::string& error);

}  // namespace bn
