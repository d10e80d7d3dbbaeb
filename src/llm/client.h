#pragma once
// Asynchronous, batched OpenAI-compatible Chat Completions client on libcurl's multi interface.
//
//   auto client = LlmClient::Create(config);          // validates config, loads prices, opens the cache
//   RequestId id = client->Submit(request);           // any thread; never blocks on the network
//   client->Pump();                                   // once per simulation step, one thread, non-blocking
//   if (auto r = client->TakeResult(id)) { ... }      // any thread
//
// Retries 408/409/429/5xx, timeouts and dropped connections with exponential backoff (honouring
// retry-after-ms, retry-after and x-should-retry); never retries insufficient_quota or other 4xx.
// n samples go out as one request where the server supports `n` (the prompt is billed once) and as
// n requests with seeds seed+i otherwise. Cost comes from configs/prices.yaml; cached samples cost 0.
// The API key is read from the environment variable named by api_key_env and is never logged,
// printed, stored in the cache or put into an error message.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/status.h"
#include "src/llm/cache.h"
#include "src/llm/chat.h"
#include "src/llm/prices.h"

namespace bn::llm {

enum class ServerKind { kAuto, kOpenAi, kAzure, kVllm, kOllama, kLlamaCpp, kBatchnav, kGeneric };
enum class AuthStyle { kAuto, kBearer, kApiKeyHeader, kNone };  // auto: api-key for Azure, else Bearer
enum class NSupport { kAuto, kYes, kNo };

struct LlmClientConfig {
  std::string base_url = "https://api.openai.com/v1";  // POST {base_url}/chat/completions
  std::string url_query;                               // appended as ?<query>, e.g. "api-version=2024-06-01" (Azure)
  std::string model = "gpt-4.1";
  std::string api_key_env = "OPENAI_API_KEY";  // the NAME of the variable holding the key ("" = none)
  AuthStyle auth = AuthStyle::kAuto;
  ServerKind server_kind = ServerKind::kAuto;  // auto: from base_url (api.openai.com, azure, :11434 ...)
  // auto: yes for OpenAI/Azure/vLLM/batchnav/generic, no for Ollama/llama.cpp; in auto mode a server
  // that rejects n > 1 or answers with fewer choices switches the client to fan-out for good.
  NSupport supports_n = NSupport::kAuto;
  int max_in_flight = 64;  // concurrent HTTP requests (a batch of 32 slots, two prompts each)
  int timeout_ms = 60000;  // per attempt
  int connect_timeout_ms = 5000;
  int max_retries = 5;  // retries after the first attempt
  // A response body (or error body) longer than this ends the transfer as a kResponseTooLarge failure, not
  // retried: an endless or absurd body must not grow the client without bound.
  int64_t max_response_bytes = int64_t{8} << 20;
  double backoff_base_ms = 500;  // delay before retry k: min(base * 2^k, max) * (1 - 0.25 u)
  double backoff_max_ms = 8000;
  double max_retry_after_ms = 60000;       // a longer server-requested delay falls back to the backoff
  std::optional<double> temperature;       // default for requests that do not set one (unset: omitted)
  std::optional<int> max_tokens;           // default for requests that do not set one (unset: omitted)
  bool use_max_completion_tokens = false;  // send max_completion_tokens instead of max_tokens
  std::optional<uint64_t> seed;            // default seed (fan-out always sends seed + sample index)
  CacheMode cache_mode = CacheMode::kOff;
  std::string cache_path;          // SQLite file (required unless cache_mode is off)
  std::string cache_endpoint_key;  // used instead of base_url in cache keys when non-empty
  std::string prices_path = "configs/prices.yaml";
  uint64_t jitter_seed = 0;  // backoff jitter is CounterRng(jitter_seed, request, attempt)
};

// The llm.* keys' ranges, names and rules (LlmClientConfigKeys().Validate), then what no key declares (the
// base_url scheme, a model, the optional per-request defaults, the cache path a cache mode needs). Errors name
// the key.
Status ValidateLlmClientConfig(const LlmClientConfig& config);

}  // namespace bn::llm

namespace bn {
template <class S>
class KeyTable;
}  // namespace bn

namespace bn::llm {

// The llm.* config keys of every LLM policy (llm.base_url defaults to `batchnav serve-llm`, not to OpenAI).
const KeyTable<LlmClientConfig>& LlmClientConfigKeys();
ServerKind ResolveServerKind(const LlmClientConfig& config);
const char* ServerKindName(ServerKind kind);

using RequestId = uint64_t;

struct LlmClientStats {
  int64_t submitted = 0;
  int64_t completed = 0;      // results produced (ok or not)
  int64_t failed = 0;         // results with a non-ok status
  int64_t http_requests = 0;  // attempts, including retries
  int64_t retries = 0;
  int64_t samples_from_cache = 0;
  int64_t samples_fetched = 0;
  Usage billed_usage;  // fetched samples only
  double cost_usd = 0;
  double retry_wait_ms = 0;
};

class LlmClient {
 public:
  // Loads config.prices_path.
  static Result<std::unique_ptr<LlmClient>> Create(const LlmClientConfig& config);
  static Result<std::unique_ptr<LlmClient>> Create(const LlmClientConfig& config, const PriceTable& prices);
  ~LlmClient();
  LlmClient(const LlmClient&) = delete;
  LlmClient& operator=(const LlmClient&) = delete;

  // Queues a request; work starts at the next Pump(). Thread-safe. n < 1 is treated as 1.
  RequestId Submit(ChatRequest request);
  // Starts queued work, drives transfers and collects finished ones without blocking. Call from one
  // thread at a time (the simulation loop, outside any parallel region).
  void Pump();
  // The finished response, once; nullopt while it is still running (or already taken). Thread-safe.
  std::optional<ChatResponse> TakeResult(RequestId id);
  bool IsDone(RequestId id) const;
  std::vector<RequestId> CompletedIds() const;
  // Pumps (sleeping in curl_multi_poll) until nothing is outstanding; false on timeout.
  bool WaitAll(double timeout_ms);
  // Pumps until `id` is done; false on timeout.
  bool Wait(RequestId id, double timeout_ms);
  // Pumps (sleeping in curl_multi_poll) until some outstanding request finishes; false on timeout or when
  // nothing is outstanding. For a caller with nothing else to do, instead of spinning on Pump().
  bool WaitAny(double timeout_ms);
  // Submitted requests whose result is not ready yet.
  int64_t Outstanding() const;
  LlmClientStats Stats() const;
  bool supports_n() const;
  ServerKind server_kind() const;
  const LlmClientConfig& config() const;

 private:
  struct Impl;
  explicit LlmClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace bn::llm
