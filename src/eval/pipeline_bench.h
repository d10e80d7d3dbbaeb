#pragma once
// `batchnav bench pipeline`: agent-steps/s of the full policy and of the simulator alone (sensor_only: random
// non-STOP actions, no mapping or planning), both measured in the same process on the same episodes, so the
// ratio holds on a noisy shared machine; each also per process CPU-second, which other jobs on the cores
// hardly move.
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/eval/evaluator.h"

namespace bn {

struct PipelineBenchLine {
  std::string mode;  // "full" or "sensor_only"
  std::string policy;
  int threads = 0, batch = 0, width = 0, height = 0;
  double seconds = 0;  // stepping time (scene loading excluded)
  long long agent_steps = 0;
  double agent_steps_per_s = 0;
  double cpu_seconds = 0;  // process CPU seconds of the same (every thread; scene loading excluded)
  double agent_steps_per_cpu_s = 0;
  double peak_rss_mib = 0;   // the process's peak resident set so far (getrusage), after this mode ran
  std::string profile_json;  // per-stage seconds when options.profile
  std::string ToJson() const;
};

// Runs options (with its policy) for `seconds`, then the sensor-only loop for `seconds`. Results go to a
// temporary folder that is removed afterwards.
Result<std::vector<PipelineBenchLine>> RunPipelineBench(EvalOptions options, double seconds);

}  // namespace bn
