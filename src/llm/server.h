#pragma once
// A real OpenAI-compatible HTTP server on 127.0.0.1 for tests, benchmarks and offline runs:
// POST /v1/chat/completions, GET /v1/models, GET /health. Multithreaded; answers with the
// `cooccurrence` backend; injects latency and faults from its options or per request.
//
// Per-request test headers (all optional):
//   X-Batchnav-Fault: K1[,K2,...][*]   attempt i of an identical request body gets fault Ki, later attempts
//                                     succeed; a trailing '*' repeats the last fault forever.
//                                     Kinds: 429 quota 500 503 400 malformed hang noretry
//                                     (noretry = 500 with x-should-retry: false).
//   X-Batchnav-Retry-After: S          seconds sent in retry-after on a 429/503
//   X-Batchnav-Retry-After-Ms: MS      also send retry-after-ms
//   X-Batchnav-Latency-Ms: L           extra latency for this request
//   X-Batchnav-Usage: none             leave out the usage object
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "src/core/status.h"

namespace bn::llm {

enum class ServerNMode {
  kSupported,  // n > 1 gives n choices (OpenAI, vLLM)
  kReject,     // n > 1 is an HTTP 500 "Only one completion choice is allowed" (llama.cpp)
  kIgnore,     // n is ignored, one choice comes back (Ollama)
};

struct LlmServerOptions {
  int port = 0;  // 0 picks a free port
  std::string backend = "cooccurrence";
  std::string cooccurrence_path;  // configs/cooccurrence.yaml
  std::string model_name = "batchnav-cooccurrence";
  double latency_ms = 0;            // fixed latency per request
  double latency_jitter_ms = 0;     // plus uniform [0, jitter)
  double error_rate = 0;            // fraction of requests answered with HTTP 500
  std::vector<std::string> faults;  // the first requests get these faults, one each, in arrival order
  double retry_after_s = 1;         // retry-after of injected 429/503 (<= 0: header omitted)
  double retry_after_ms = -1;       // >= 0: also send retry-after-ms
  uint64_t seed = 0;
  int64_t max_requests = 0;  // > 0: stop after answering this many chat requests
  int threads = 96;          // worker threads (each keep-alive connection holds one)
  ServerNMode n_mode = ServerNMode::kSupported;
  std::string api_key_env;   // non-empty: require "Authorization: Bearer $<env>"
  double markdown_rate = 0;  // share of replies wrapped in markdown
  bool report_usage = true;
  int64_t prompt_cache_min_tokens = 1024;  // emulated prompt caching: prefixes >= this are "cached"
  double hang_max_ms = 120000;             // a hang fault ends after this long (or at Stop)
};

struct LlmServerStats {
  int64_t chat_requests = 0;  // POST /v1/chat/completions received
  int64_t completions = 0;    // choices generated
  int64_t faults = 0;         // requests answered with an injected fault
  int64_t auth_failures = 0;
};

// Fault kinds accepted by --fault and X-Batchnav-Fault.
bool IsKnownFault(std::string_view kind);

// The server's own token rule: each run of letters/digits costs ceil(len/4), every other
// non-space character 1, whitespace 0; an image part costs 85.
int64_t LocalTokenCount(std::string_view text);

// One HTTP exchange without the HTTP server: what the chat handler reads and writes.
struct ChatHttpRequest {
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // names compared case-insensitively
  std::string Header(std::string_view name) const;           // "" when absent
  bool HasHeader(std::string_view name) const;
};
struct ChatHttpResponse {
  int status = 200;
  std::string body;  // JSON
  std::vector<std::pair<std::string, std::string>> headers;
};

// The handler behind POST /v1/chat/completions (auth, latency, faults, the backend's completions), shared by
// LlmServer and the fuzz target of the request parser. Thread-safe.
class ChatCompletionsHandler {
 public:
  // Checks the options and loads the backend (no socket is opened).
  static Result<std::unique_ptr<ChatCompletionsHandler>> Create(const LlmServerOptions& options);
  ~ChatCompletionsHandler();
  ChatCompletionsHandler(const ChatCompletionsHandler&) = delete;
  ChatCompletionsHandler& operator=(const ChatCompletionsHandler&) = delete;

  ChatHttpResponse Handle(const ChatHttpRequest& request);
  // Ends sleeping handlers (latency, hang) and makes later ones answer 503.
  void RequestStop();
  bool Stopping() const;
  // Blocks until RequestStop() or max_requests answered.
  void WaitForStop();
  LlmServerStats stats() const;

 private:
  struct Impl;
  explicit ChatCompletionsHandler(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class LlmServer {
 public:
  static Result<std::unique_ptr<LlmServer>> Start(const LlmServerOptions& options);
  ~LlmServer();  // stops
  LlmServer(const LlmServer&) = delete;
  LlmServer& operator=(const LlmServer&) = delete;

  int port() const;
  std::string base_url() const;  // http://127.0.0.1:<port>/v1
  // Blocks until Stop() or max_requests is reached.
  void Wait();
  void Stop();
  // True once Stop() was called or max_requests was reached.
  bool Stopping() const;
  LlmServerStats stats() const;

 private:
  struct Impl;
  explicit LlmServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace bn::llm
