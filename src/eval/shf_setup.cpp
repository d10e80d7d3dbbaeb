#include "src/eval/shf_setup.h"

#include <string>

#include "src/eval/config.h"
#include "src/core/repo_paths.h"
#include "src/llm/client.h"

namespace bn {

namespace {

// What errors name as the file.
std::string ConfigFileName(const ConfigTree& c) { return c.source_file().empty() ? "config" : c.source_file(); }

}  // namespace

void AddShfConfigKeys(ConfigSchema& s) {
  s.Int("policy.k", 5, ConfigRange::Closed(1, 128), "SHF/LFG: samples per polarity (positive and negative prompt)");
  s.Double("policy.temperature", 1.0, ConfigRange::Closed(0, 2), "SHF/LFG: sampling temperature");
  s.Double("policy.r_shf_m", 0.1, ConfigRange::OpenClosed(0, 100), "SHF/LFG 'LLM' action map radius r_SHF");
  s.Double("policy.cluster_eps_m", 1.0, ConfigRange::OpenClosed(0, 100), "SHF/LFG: DBSCAN eps of the frontier clusters");
  s.Enum("policy.rescale", "code", {"code", "paper"},
         "cluster scores: min-max of (n+ - n-)/k over clusters (code) or alpha = (H + k)/2k, A = min(1, sum) (paper)");
  s.Enum("policy.parse", "strict", {"strict", "tolerant"},
         "SHF reply parser: the code's (needs 'reasoning: ', plain 'answer:') or tolerant (markdown, stray words)");
  s.String("llm.base_url", "http://127.0.0.1:8000/v1", "OpenAI-compatible endpoint (default: `batchnav serve-llm`)");
  s.String("llm.model", "gpt-4.1", "model name sent with every request; prices come from llm.prices_path");
  s.String("llm.api_key_env", "OPENAI_API_KEY", "NAME of the environment variable holding the API key (\"\" = none)");
  s.Int("llm.max_in_flight", 64, ConfigRange::Closed(1, 4096), "concurrent HTTP requests");
  s.Int("llm.timeout_ms", 60000, ConfigRange::Closed(1, 3600000), "per attempt");
  s.Int("llm.max_retries", 5, ConfigRange::Closed(0, 100), "retries after the first attempt (the code: @retry(tries=5))");
  s.Int("llm.max_response_bytes", int64_t{8} << 20, ConfigRange::Closed(1024, 1099511627776.0),
        "a reply body longer than this is a failure (response_too_large, not retried), not an ever-growing buffer");
  s.Enum("llm.cache_mode", "off", {"off", "read-write", "replay-only"}, "SQLite reply cache");
  s.String("llm.cache_path", "", "cache file (required unless llm.cache_mode is off)");
  s.String("llm.prices_path", "configs/prices.yaml", "price table for cost_usd");
}

Result<ShfConfig> ShfConfigFromConfig(const ConfigTree& c, const FpeConfig& fpe) {
  ShfConfig f;
  f.fpe = fpe;
  f.action_only = c.get<std::string>("policy.name") == "lfg";
  f.k = c.get<int>("policy.k");
  f.temperature = c.get<double>("policy.temperature");
  f.r_shf_m = c.get<float>("policy.r_shf_m");
  f.cluster_eps_m = c.get<double>("policy.cluster_eps_m");
  f.rescale = c.get<std::string>("policy.rescale") == "paper" ? ShfRescale::kPaperAlpha : ShfRescale::kCodeMinMax;
  f.tolerant_parse = c.get<std::string>("policy.parse") == "tolerant";
  f.sample_seed = static_cast<uint64_t>(c.get<int64_t>("sim.seed"));
  BN_ASSIGN_OR_RETURN(f.llm, LlmClientConfigFromConfig(c));
  Status status = ValidateShfConfig(f);
  if (!status.ok()) return status.With(ConfigFileName(c));
  return f;
}

Result<llm::LlmClientConfig> LlmClientConfigFromConfig(const ConfigTree& c) {
  llm::LlmClientConfig llm;
  const std::string file = ConfigFileName(c);
  for (const char* key : {"base_url", "model", "api_key_env", "max_in_flight", "timeout_ms", "max_retries",
                          "max_response_bytes", "cache_mode", "cache_path", "prices_path"}) {
    const std::string path = std::string("llm.") + key;
    const std::string k = key;
    const bool is_int = k == "max_in_flight" || k == "timeout_ms" || k == "max_retries" || k == "max_response_bytes";
    std::string value = is_int ? std::to_string(c.get<int64_t>(path)) : c.get<std::string>(path);
    if (path == "llm.prices_path") value = FindRepoFile(value);
    Status status = llm::SetLlmClientOption(&llm, key, value);
    if (!status.ok()) return status.With(file + " (" + c.Origin(path) + ")");
  }
  Status status = llm::ValidateLlmClientConfig(llm);
  if (!status.ok()) return status.With(file);
  return llm;
}

}  // namespace bn
