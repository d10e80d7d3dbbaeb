#include "src/eval/pipeline_bench.h"

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>

namespace bn {

std::string PipelineBenchLine::ToJson() const {
  nlohmann::ordered_json j;
  j["bench"] = "pipeline";
  j["mode"] = mode;
  j["policy"] = policy;
  j["width"] = width;
  j["height"] = height;
  j["threads"] = threads;
  j["batch"] = batch;
  j["seconds"] = seconds;
  j["agent_steps"] = agent_steps;
  j["agent_steps_per_s"] = agent_steps_per_s;
  j["cpu_seconds"] = cpu_seconds;
  j["agent_steps_per_cpu_s"] = agent_steps_per_cpu_s;
  j["peak_rss_mib"] = peak_rss_mib;
  if (!profile_json.empty()) j["profile"] = nlohmann::ordered_json::parse(profile_json, nullptr, false);
  return j.dump();
}

Result<std::vector<PipelineBenchLine>> RunPipelineBench(EvalOptions options, double seconds) {
  if (!(seconds > 0)) return InvalidArgument("--seconds must be positive");
  char pattern[] = "/tmp/batchnav-bench-XXXXXX";
  const char* tmp = mkdtemp(pattern);
  if (!tmp) return IoError("cannot create a temporary folder for the benchmark");
  std::vector<PipelineBenchLine> lines;
  const std::string policy_name = options.method;
  for (const bool sensor_only : {false, true}) {
    EvalOptions o = options;
    o.out_dir = std::string(tmp) + (sensor_only ? "/sensor_only" : "/full");
    o.progress = false;
    o.resume = false;
    o.time_limit_s = seconds;
    if (sensor_only) {
      o.method = "sensor_only";
      o.make_policy = [](int slots) -> Result<std::unique_ptr<Policy>> { return MakeSensorOnlyPolicy(slots, 0); };
    }
    auto result = RunEvaluation(o);
    if (!result.ok()) {
      std::filesystem::remove_all(tmp);
      return result.status();
    }
    PipelineBenchLine line;
    line.mode = sensor_only ? "sensor_only" : "full";
    line.policy = policy_name;
    line.threads = options.threads;
    line.batch = options.batch;
    line.width = options.sim.camera.width;
    line.height = options.sim.camera.height;
    line.seconds = result->summary.wall_s - result->scene_load_s;
    line.agent_steps = result->summary.agent_steps;
    line.agent_steps_per_s = line.seconds > 0 ? static_cast<double>(line.agent_steps) / line.seconds : 0;
    line.cpu_seconds = result->cpu_s - result->scene_load_cpu_s;
    line.agent_steps_per_cpu_s = line.cpu_seconds > 0 ? static_cast<double>(line.agent_steps) / line.cpu_seconds : 0;
    rusage usage{};
    if (getrusage(RUSAGE_SELF, &usage) == 0) line.peak_rss_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;
    line.profile_json = result->profile_json;
    lines.push_back(line);
  }
  std::filesystem::remove_all(tmp);
  return lines;
}

}  // namespace bn
