#pragma once
// The LLM policies' end-to-end tests (SHF / LFG, InstructNav-GT): a generated 2-house x 4-episode dataset at
// 160 x 120, the in-process cooccurrence server, and runs of configs/<name>.yaml against an endpoint.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "src/llm/server.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn::testing {

constexpr int kLlmTestWidth = 160, kLlmTestHeight = 120;

// 2 houses x 4 episodes, seed 1.
inline const std::string& LlmTestDataset() {
  static const std::string path = CachedHouseDataset(2, 4, 1);
  return path;
}

// The cooccurrence backend (seed 7); error_rate of the requests answered with HTTP 500, latency plus
// uniform jitter per request. nullptr (and a test failure) when it does not start.
inline std::unique_ptr<llm::LlmServer> StartCooccurrenceServer(double error_rate = 0, double latency_ms = 0,
                                                               double jitter_ms = 0) {
  llm::LlmServerOptions o;
  o.cooccurrence_path = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";
  o.seed = 7;
  o.threads = 8;
  o.error_rate = error_rate;
  o.latency_ms = latency_ms;
  o.latency_jitter_ms = jitter_ms;
  auto s = llm::LlmServer::Start(o);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return s.ok() ? std::move(*s) : nullptr;
}

// One fault-free, latency-free cooccurrence server for the whole test process.
inline llm::LlmServer& SharedCooccurrenceServer() {
  static std::unique_ptr<llm::LlmServer> server = StartCooccurrenceServer();
  return *server;
}

// configs/<config_name>.yaml on LlmTestDataset() at 160 x 120 with the LLM at base_url and at most 300
// steps; the caller's overrides come last, so they win.
inline Result<EvalResult> RunLlmConfig(const std::string& config_name, const std::string& out_dir, int threads,
                                       int batch, const std::string& base_url,
                                       std::vector<std::string> overrides = {}) {
  overrides.insert(
      overrides.begin(),
      {"dataset.path=" + LlmTestDataset(), "camera.width=" + std::to_string(kLlmTestWidth),
       "camera.height=" + std::to_string(kLlmTestHeight), "llm.base_url=" + base_url, "sim.max_steps=300"});
  return RunEvalConfig(LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/" + config_name + ".yaml", overrides), out_dir,
                       threads, batch);
}

}  // namespace bn::testing
