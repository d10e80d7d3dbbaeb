// `batchnav serve-llm`: the local OpenAI-compatible server (127.0.0.1 only) with the co-occurrence
// backend, latency and fault injection. Prints one JSON line when listening and one with the
// request counts when it stops (SIGINT/SIGTERM or --max-requests).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "src/cli/command.h"
#include "src/core/repo_paths.h"
#include "src/llm/server.h"

namespace bn::cli {
namespace {

constexpr const char* kCommand = "serve-llm";

struct ServeArgs {
  bn::llm::LlmServerOptions server;
  std::string n_mode = "supported";
  bool no_usage = false;
  bool port_given = false;
};

int Run(const ServeArgs& args) {
  bn::llm::LlmServerOptions options = args.server;
  if (args.n_mode == "supported")
    options.n_mode = bn::llm::ServerNMode::kSupported;
  else if (args.n_mode == "reject")
    options.n_mode = bn::llm::ServerNMode::kReject;
  else if (args.n_mode == "ignore")
    options.n_mode = bn::llm::ServerNMode::kIgnore;
  else
    return FatalInput(kCommand, "--n-mode must be supported, reject or ignore");
  options.report_usage = !args.no_usage;
  options.cooccurrence_path = bn::FindRepoFile(options.cooccurrence_path);

  // Handle SIGINT/SIGTERM synchronously: block them before the server's threads exist.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto server = bn::llm::LlmServer::Start(options);
  if (!server.ok()) return FatalInput(kCommand, server.status().message());
  nlohmann::json ready = {{"event", "listening"},
                          {"base_url", (*server)->base_url()},
                          {"port", (*server)->port()},
                          {"backend", options.backend},
                          {"seed", options.seed}};
  std::printf("%s\n", ready.dump().c_str());
  std::fflush(stdout);

  int exit_signal = 0;
  while (!(*server)->Stopping()) {
    timespec wait{0, 100 * 1000 * 1000};
    siginfo_t info;
    const int sig = sigtimedwait(&signals, &info, &wait);
    if (sig == SIGINT || sig == SIGTERM) {
      exit_signal = sig;
      break;
    }
  }
  (*server)->Stop();
  const bn::llm::LlmServerStats stats = (*server)->stats();
  nlohmann::json done = {{"event", "stopped"},
                         {"reason", exit_signal ? "signal" : "max-requests"},
                         {"chat_requests", stats.chat_requests},
                         {"completions", stats.completions},
                         {"faults", stats.faults},
                         {"auth_failures", stats.auth_failures}};
  std::printf("%s\n", done.dump().c_str());
  return 0;
}

RunFn Setup(CLI::App& sub) {
  auto args = std::make_shared<ServeArgs>();
  bn::llm::LlmServerOptions& o = args->server;
  o.cooccurrence_path = "configs/cooccurrence.yaml";
  sub.add_option("--port", o.port, "TCP port on 127.0.0.1 (0 picks a free one; printed on start)")->required();
  sub.add_option("--backend", o.backend, "answer backend")->check(CLI::IsMember({"cooccurrence"}));
  sub.add_option("--cooccurrence", o.cooccurrence_path, "object-room table (YAML)");
  sub.add_option("--model-name", o.model_name, "model id listed by /v1/models");
  sub.add_option("--latency-ms", o.latency_ms, "fixed latency per request")->check(CLI::NonNegativeNumber);
  sub.add_option("--latency-jitter-ms", o.latency_jitter_ms, "plus uniform random [0, J) ms")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--error-rate", o.error_rate, "fraction of requests answered with HTTP 500")
      ->check(CLI::Range(0.0, 1.0));
  sub.add_option("--fault", o.faults,
                 "fault for the next request, repeatable, in order: 429 quota 500 503 400 malformed hang noretry");
  sub.add_option("--retry-after-s", o.retry_after_s, "retry-after of injected 429/503 (<= 0: omitted)");
  sub.add_option("--retry-after-ms", o.retry_after_ms, "also send retry-after-ms (< 0: omitted)");
  sub.add_option("--seed", o.seed, "sampling seed: replies are a function of (seed, request, sample index)");
  sub.add_option("--max-requests", o.max_requests, "stop after answering N chat requests (0: never)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--threads", o.threads, "worker threads (each open connection holds one)")->check(CLI::Range(1, 4096));
  sub.add_option("--n-mode", args->n_mode, "n > 1: supported | reject (like llama.cpp) | ignore (like Ollama)");
  sub.add_option("--api-key-env", o.api_key_env, "require the key held by this environment variable");
  sub.add_option("--markdown-rate", o.markdown_rate, "share of replies wrapped in markdown")
      ->check(CLI::Range(0.0, 1.0));
  sub.add_flag("--no-usage", args->no_usage, "leave the usage object out of responses");
  sub.add_option(
      "--prompt-cache-min-tokens", o.prompt_cache_min_tokens,
      "emulated prompt caching: repeated prefixes of at least this many tokens are reported as cached (0: off)");
  sub.add_option("--hang-max-ms", o.hang_max_ms, "how long a 'hang' fault holds the request");
  return [args] { return Run(*args); };
}

const bool kRegistered = RegisterCommand(
    {kCommand, "local OpenAI-compatible LLM server on 127.0.0.1 (co-occurrence backend, fault injection)", &Setup});

}  // namespace
}  // namespace bn::cli
