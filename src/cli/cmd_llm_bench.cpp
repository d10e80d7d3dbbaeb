// `batchnav llm-bench` (hidden): LLM client throughput against the local server. Prints one JSON
// line per repetition: requests_per_s, latency percentiles, failures. Without --port it starts the
// server in-process; with --port it talks to a running `batchnav serve-llm --port P`.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "src/cli/command.h"
#include "src/core/repo_paths.h"
#include "src/llm/client.h"
#include "src/llm/prompts.h"
#include "src/llm/server.h"

namespace bn::cli {
namespace {

constexpr const char* kCommand = "llm-bench";

struct LlmBenchArgs {
  int port = 0;  // 0: start an in-process server
  int requests = 5000;
  int in_flight = 64;
  int n = 1;
  int repeats = 3;
  int server_threads = 96;
  double latency_ms = 0;
  std::string prompt = "shf";
  std::string prices = "configs/prices.yaml";
  std::string cooccurrence = "configs/cooccurrence.yaml";
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

int Run(const LlmBenchArgs& args) {
  if (args.requests < 1 || args.in_flight < 1 || args.n < 1 || args.repeats < 1) {
    return FatalInput(kCommand, "--requests, --in-flight, --n and --repeats must be positive");
  }
  std::unique_ptr<bn::llm::LlmServer> server;
  std::string base_url;
  if (args.port == 0) {
    bn::llm::LlmServerOptions o;
    o.cooccurrence_path = bn::FindRepoFile(args.cooccurrence);
    o.threads = std::max(args.server_threads, args.in_flight + 8);
    o.latency_ms = args.latency_ms;
    auto s = bn::llm::LlmServer::Start(o);
    if (!s.ok()) return FatalInput(kCommand, s.status().message());
    server = std::move(*s);
    base_url = server->base_url();
  } else {
    base_url = "http://127.0.0.1:" + std::to_string(args.port) + "/v1";
  }
  bn::llm::LlmClientConfig config;
  config.base_url = base_url;
  config.model = "batchnav-cooccurrence";
  config.api_key_env = "";
  config.max_in_flight = args.in_flight;
  config.prices_path = bn::FindRepoFile(args.prices);
  config.timeout_ms = 30000;
  config.max_retries = 2;
  auto client = bn::llm::LlmClient::Create(config);
  if (!client.ok()) return FatalInput(kCommand, client.status().message());

  const std::vector<std::vector<std::string>> clusters = {
      {"sofa", "tv", "speaker"}, {"desk", "chair", "computer"}, {"sink", "microwave", "refrigerator"}, {"bed", "lamp"}};
  for (int rep = 0; rep < args.repeats; ++rep) {
    std::vector<bn::llm::RequestId> ids;
    ids.reserve(static_cast<size_t>(args.requests));
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < args.requests; ++i) {
      bn::llm::ChatRequest r;
      if (args.prompt == "dcon") {
        r.messages = bn::llm::DconMessages(bn::llm::InstructNavGoal("bed"), "", {"sofa", "lamp", "nightstand"});
      } else {
        r.messages = bn::llm::ShfMessages(clusters, "bed",
                                          i % 2 ? bn::llm::VotePolarity::kNegative : bn::llm::VotePolarity::kPositive);
      }
      r.n = args.n;
      r.temperature = 1.0;
      r.seed = static_cast<uint64_t>(rep) * 1000003u + static_cast<uint64_t>(i);
      ids.push_back((*client)->Submit(std::move(r)));
    }
    const bool finished = (*client)->WaitAll(600000);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int ok = 0, failed = 0;
    std::vector<double> latency;
    for (auto id : ids) {
      auto r = (*client)->TakeResult(id);
      if (!r) continue;
      (r->ok() ? ok : failed)++;
      latency.push_back(r->latency_ms);
    }
    nlohmann::json line = {{"bench", "llm_client"},
                           {"server", server ? "in-process" : "external"},
                           {"prompt", args.prompt},
                           {"requests", args.requests},
                           {"n", args.n},
                           {"in_flight", args.in_flight},
                           {"latency_ms_server", args.latency_ms},
                           {"repeat", rep},
                           {"seconds", seconds},
                           {"requests_per_s", ok / seconds},
                           {"ok", ok},
                           {"failed", failed},
                           {"finished", finished},
                           {"p50_ms", Percentile(latency, 0.5)},
                           {"p99_ms", Percentile(latency, 0.99)}};
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
  }
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<LlmBenchArgs>();
  sub.group("");  // hidden from --help: a benchmark driver, not a user command
  sub.add_option("--port", args->port, "talk to `batchnav serve-llm` on 127.0.0.1:PORT (0: in-process server)");
  sub.add_option("--requests", args->requests, "chat requests per repetition");
  sub.add_option("--in-flight", args->in_flight, "client max_in_flight");
  sub.add_option("--n", args->n, "samples per request");
  sub.add_option("--repeats", args->repeats, "repetitions (one JSON line each)");
  sub.add_option("--server-threads", args->server_threads, "in-process server worker threads");
  sub.add_option("--latency-ms", args->latency_ms, "in-process server latency per request");
  sub.add_option("--prompt", args->prompt, "shf | dcon")->check(CLI::IsMember({"shf", "dcon"}));
  sub.add_option("--prices", args->prices, "price table");
  sub.add_option("--cooccurrence", args->cooccurrence, "co-occurrence table for the in-process server");
  return [args] { return Run(*args); };
}

const bool kRegistered =
    RegisterCommand({kCommand, "LLM client throughput against the local server (JSON lines)", &Setup});

}  // namespace
}  // namespace bn::cli
