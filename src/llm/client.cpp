#include "src/llm/client.h"

#include <curl/curl.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <unordered_map>

#include "src/core/config_keys.h"
#include "src/core/log.h"
#include "src/core/rng.h"

namespace bn::llm {

namespace {

using Clock = std::chrono::steady_clock;

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string TrimCopy(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// retry-after: delay-seconds (fractions accepted, as the OpenAI SDK does) or an HTTP-date.
std::optional<double> ParseRetryAfterMs(const std::string& value, bool is_ms) {
  if (value.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end && end != value.c_str() && TrimCopy(end).empty()) {
    if (!std::isfinite(v) || v < 0) return std::nullopt;
    return is_ms ? v : v * 1000.0;
  }
  if (is_ms) return std::nullopt;
  std::tm tm{};
  if (!strptime(value.c_str(), "%a, %d %b %Y %H:%M:%S", &tm)) return std::nullopt;
  const double delta = std::difftime(timegm(&tm), std::time(nullptr));
  return std::max(0.0, delta * 1000.0);
}

std::once_flag g_curl_init;

}  // namespace

// ------------------------------------------------------------------ config
const char* ServerKindName(ServerKind kind) {
  switch (kind) {
    case ServerKind::kAuto: return "auto";
    case ServerKind::kOpenAi: return "openai";
    case ServerKind::kAzure: return "azure";
    case ServerKind::kVllm: return "vllm";
    case ServerKind::kOllama: return "ollama";
    case ServerKind::kLlamaCpp: return "llamacpp";
    case ServerKind::kBatchnav: return "batchnav";
    case ServerKind::kGeneric: return "generic";
  }
  return "generic";
}

ServerKind ResolveServerKind(const LlmClientConfig& config) {
  if (config.server_kind != ServerKind::kAuto) return config.server_kind;
  const std::string url = Lower(config.base_url);
  if (url.find("api.openai.com") != std::string::npos) return ServerKind::kOpenAi;
  if (url.find(".openai.azure.com") != std::string::npos || url.find("/openai/deployments/") != std::string::npos) {
    return ServerKind::kAzure;
  }
  if (url.find(":11434") != std::string::npos) return ServerKind::kOllama;
  if (config.model.rfind("batchnav-", 0) == 0) return ServerKind::kBatchnav;
  return ServerKind::kGeneric;
}

const KeyTable<LlmClientConfig>& LlmClientConfigKeys() {
  auto mode = [](CacheMode m) { return std::pair<std::string, CacheMode>(CacheModeName(m), m); };
  static const KeyTable<LlmClientConfig> keys =
      KeyTable<LlmClientConfig>("LlmClientConfig")
          .Text("llm.base_url", &LlmClientConfig::base_url,
                "OpenAI-compatible endpoint (default: `batchnav serve-llm`)")
          .Default(std::string("http://127.0.0.1:8000/v1"))
          .Text("llm.model", &LlmClientConfig::model,
                "model name sent with every request; prices come from llm.prices_path")
          .Text("llm.url_query", &LlmClientConfig::url_query,
                "appended to the URL as ?<query> (Azure: api-version=2024-06-01)")
          .Text("llm.api_key_env", &LlmClientConfig::api_key_env,
                "NAME of the environment variable holding the API key (\"\" = none)")
          .Choice("llm.auth", &LlmClientConfig::auth,
                  {{"auto", AuthStyle::kAuto},
                   {"bearer", AuthStyle::kBearer},
                   {"api-key", AuthStyle::kApiKeyHeader},
                   {"none", AuthStyle::kNone}},
                  "how the key is sent: auto = the api-key header for Azure, else Authorization: Bearer")
          .Choice("llm.server_kind", &LlmClientConfig::server_kind,
                  {{"auto", ServerKind::kAuto},
                   {"openai", ServerKind::kOpenAi},
                   {"azure", ServerKind::kAzure},
                   {"vllm", ServerKind::kVllm},
                   {"ollama", ServerKind::kOllama},
                   {"llamacpp", ServerKind::kLlamaCpp},
                   {"batchnav", ServerKind::kBatchnav},
                   {"generic", ServerKind::kGeneric}},
                  "the server's dialect; auto guesses from llm.base_url and llm.model")
          .Choice("llm.supports_n", &LlmClientConfig::supports_n,
                  {{"auto", NSupport::kAuto}, {"true", NSupport::kYes}, {"false", NSupport::kNo}},
                  "true: one request with n samples (prompt billed once); false: n requests with seeds seed+i; "
                  "auto: by server kind, switching to false for good when a server rejects or ignores n")
          .Number("llm.max_in_flight", &LlmClientConfig::max_in_flight, ConfigRange::Closed(1, 4096),
                  "concurrent HTTP requests")
          .Number("llm.timeout_ms", &LlmClientConfig::timeout_ms, ConfigRange::Closed(1, 3600000), "per attempt")
          .Number("llm.connect_timeout_ms", &LlmClientConfig::connect_timeout_ms, ConfigRange::Closed(1, 3600000),
                  "per attempt, to connect")
          .Number("llm.max_retries", &LlmClientConfig::max_retries, ConfigRange::Closed(0, 100),
                  "retries after the first attempt (the code: @retry(tries=5))")
          .Number("llm.max_response_bytes", &LlmClientConfig::max_response_bytes,
                  ConfigRange::Closed(1024, 1099511627776.0),
                  "a reply body longer than this is a failure (response_too_large, not retried), not an ever-growing "
                  "buffer")
          .Number("llm.backoff_base_ms", &LlmClientConfig::backoff_base_ms, ConfigRange::Closed(0, 3600000),
                  "delay before retry k: min(base * 2^k, max) * (1 - 0.25 u), u from CounterRng(jitter_seed, request, "
                  "attempt)")
          .Number("llm.backoff_max_ms", &LlmClientConfig::backoff_max_ms, ConfigRange::Closed(0, 3600000),
                  "the backoff's cap (>= llm.backoff_base_ms)")
          .Number("llm.max_retry_after_ms", &LlmClientConfig::max_retry_after_ms, ConfigRange::Closed(0, 86400000),
                  "a server's retry-after(-ms) is obeyed up to this; a longer one falls back to the backoff")
          .Number("llm.jitter_seed", &LlmClientConfig::jitter_seed, ConfigRange::Closed(0, 9007199254740992.0),
                  "seed of the backoff jitter")
          .Flag("llm.use_max_completion_tokens", &LlmClientConfig::use_max_completion_tokens,
                "send max_completion_tokens instead of max_tokens (OpenAI's o-series models)")
          .Choice("llm.cache_mode", &LlmClientConfig::cache_mode,
                  {mode(CacheMode::kOff), mode(CacheMode::kReadWrite), mode(CacheMode::kReplayOnly)},
                  "SQLite reply cache")
          .Text("llm.cache_path", &LlmClientConfig::cache_path, "cache file (required unless llm.cache_mode is off)")
          .Text("llm.cache_endpoint_key", &LlmClientConfig::cache_endpoint_key,
                "used instead of llm.base_url in cache keys (\"\" = base_url): replays a cache recorded against "
                "another URL")
          .Text("llm.prices_path", &LlmClientConfig::prices_path, "price table for cost_usd")
          .Require([](const ConfigValues& c) -> std::string {
            if (c.get<double>("llm.backoff_max_ms") >= c.get<double>("llm.backoff_base_ms")) return "";
            return "llm.backoff_max_ms (" + c.ValueText("llm.backoff_max_ms") + ", " + c.Origin("llm.backoff_max_ms") +
                   ") must be >= llm.backoff_base_ms (" + c.ValueText("llm.backoff_base_ms") + ", " +
                   c.Origin("llm.backoff_base_ms") + ")";
          });
  return keys;
}

Status ValidateLlmClientConfig(const LlmClientConfig& c) {
  if (c.base_url.rfind("http://", 0) != 0 && c.base_url.rfind("https://", 0) != 0) {
    return InvalidArgument("llm.base_url: '" + c.base_url + "' must start with http:// or https://");
  }
  if (c.model.empty()) return InvalidArgument("llm.model: must not be empty");
  // The ranges, names and the backoff rule of every llm.* key.
  BN_RETURN_IF_ERROR(LlmClientConfigKeys().Validate(c));
  // Per-request defaults no key sets (the policies send their own: policy.temperature, policy.max_tokens).
  if (c.temperature && !(*c.temperature >= 0 && *c.temperature <= 2)) {
    return InvalidArgument("llm.temperature: must be in [0, 2]");
  }
  if (c.max_tokens && *c.max_tokens < 1) return InvalidArgument("llm.max_tokens: must be >= 1");
  if (c.cache_mode != CacheMode::kOff && c.cache_path.empty()) {
    return InvalidArgument(std::string("llm.cache_path: required with cache mode ") + CacheModeName(c.cache_mode));
  }
  return Status::Ok();
}

// ------------------------------------------------------------------ client internals
struct LlmClient::Impl {
  struct Logical;

  // One HTTP request (and its retries) for some of a logical request's samples.
  struct Transfer {
    Logical* owner = nullptr;
    std::vector<int> samples;  // sample indices answered by this transfer's choices, in order
    bool n_request = false;    // samples.size() > 1 in one request
    std::string body;
    int attempt = 0;  // attempts made so far
    Clock::time_point not_before;
    Clock::time_point failed_at;
    bool waiting_retry = false;
    CURL* easy = nullptr;
    curl_slist* headers = nullptr;
    std::string response;
    int64_t max_response_bytes = 0;
    bool too_large = false;  // the body passed max_response_bytes: the write callback ended the transfer
    std::string retry_after, retry_after_ms, should_retry;
    char errbuf[CURL_ERROR_SIZE] = {0};
  };

  struct Logical {
    RequestId id = 0;
    ChatRequest request;
    Clock::time_point submitted;
    std::optional<double> temperature;
    std::optional<int> max_tokens;
    std::optional<uint64_t> base_seed;
    bool send_seed = false;  // fan-out and partial re-fetches need distinct seeds
    std::string digest;      // cache request digest ("" when the cache is off)
    std::vector<std::optional<ChatChoice>> samples;
    std::vector<Usage> sample_usage;
    std::vector<bool> fetched;  // fetched now (not from the cache)
    std::vector<std::unique_ptr<Transfer>> transfers;
    int open_transfers = 0;
    ChatResponse response;  // counters accumulate here; status holds the first failure
    std::string model_seen;
  };

  LlmClientConfig config;
  ModelPrice price;
  ServerKind kind = ServerKind::kGeneric;
  std::atomic<bool> supports_n{true};  // read by any thread, flipped by the pump
  std::string api_key;                 // never logged
  // Every credential this client has sent: the key and the values of Authorization / api-key headers given
  // with requests. No string leaves the client (errors, logs, replies, cache rows) with one of them in it.
  std::vector<std::string> secrets;
  std::string url;
  std::string endpoint_key;
  std::unique_ptr<ResponseCache> cache;
  CURLM* multi = nullptr;
  std::vector<CURL*> free_easy;

  // Shared with Submit/TakeResult callers.
  mutable std::mutex mu;
  std::vector<Logical*> inbox;
  std::unordered_map<RequestId, ChatResponse> results;
  std::atomic<uint64_t> next_id{1};
  std::atomic<int64_t> outstanding{0};
  LlmClientStats stats;  // guarded by mu

  // Pump-thread state.
  std::unordered_map<RequestId, std::unique_ptr<Logical>> live;
  std::deque<Transfer*> ready;
  std::multimap<Clock::time_point, Transfer*> delayed;
  int active = 0;
  std::vector<std::pair<std::string, CachedSample>> cache_rows;
  bool warned_cache_write = false;

  ~Impl() {
    for (auto& [id, logical] : live) {
      for (auto& t : logical->transfers) {
        if (t->easy) {
          curl_multi_remove_handle(multi, t->easy);
          curl_easy_cleanup(t->easy);
        }
        curl_slist_free_all(t->headers);
      }
    }
    for (Logical* l : inbox) delete l;
    for (CURL* e : free_easy) curl_easy_cleanup(e);
    if (multi) curl_multi_cleanup(multi);
  }

  std::string Scrub(std::string text) const {
    for (const std::string& secret : secrets) {
      size_t pos = 0;
      while ((pos = text.find(secret, pos)) != std::string::npos) {
        text.replace(pos, secret.size(), "[redacted]");
        pos += 10;
      }
    }
    return text;
  }

  void AddSecret(std::string_view value) {
    const std::string v = TrimCopy(value);
    if (v.size() < 4 || std::find(secrets.begin(), secrets.end(), v) != secrets.end()) return;
    secrets.push_back(v);
    // Longest first, so a key that contains another secret is replaced whole.
    std::stable_sort(secrets.begin(), secrets.end(),
                     [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  }

  // The credentials among a request's extra headers.
  void AddHeaderSecrets(const ChatRequest& r) {
    for (const auto& [name, value] : r.headers) {
      const std::string lower = Lower(name);
      if (lower != "authorization" && lower != "api-key" && lower != "x-api-key" && lower != "proxy-authorization")
        continue;
      AddSecret(value);
      const size_t space = value.find(' ');  // "Bearer <token>": the token alone too
      if (space != std::string::npos) AddSecret(std::string_view(value).substr(space + 1));
    }
  }

  std::string CacheParams(const Logical& l) const {
    std::string p = "temperature=" + (l.temperature ? std::to_string(*l.temperature) : std::string("default"));
    p += ";max_tokens=" + (l.max_tokens ? std::to_string(*l.max_tokens) : std::string("default"));
    p += ";seed=" + (l.base_seed ? std::to_string(*l.base_seed) : std::string("none"));
    return p;
  }

  void AddTransfer(Logical* l, std::vector<int> samples, bool as_n_request) {
    auto t = std::make_unique<Transfer>();
    t->owner = l;
    t->samples = std::move(samples);
    t->n_request = as_n_request && t->samples.size() > 1;
    WireParams wire;
    wire.model = config.model;
    wire.n = t->n_request ? static_cast<int>(t->samples.size()) : 1;
    wire.temperature = l->temperature;
    wire.max_tokens = l->max_tokens;
    wire.use_max_completion_tokens = config.use_max_completion_tokens;
    if (l->send_seed) wire.seed = l->base_seed.value_or(0) + static_cast<uint64_t>(t->samples.front());
    t->body = BuildChatCompletionBody(l->request.messages, wire);
    t->not_before = Clock::now();
    ready.push_back(t.get());
    l->transfers.push_back(std::move(t));
    ++l->open_transfers;
  }

  // Splits the given samples into requests: one n-request when allowed, else one per sample.
  void PlanTransfers(Logical* l, const std::vector<int>& missing, bool allow_n) {
    if (missing.empty()) return;
    if (allow_n && supports_n && missing.size() > 1) {
      AddTransfer(l, missing, true);
    } else {
      for (int s : missing) AddTransfer(l, {s}, false);
    }
  }

  void Fail(Logical* l, ChatStatus status, const std::string& message, int http_status) {
    if (l->response.status == ChatStatus::kOk) {
      l->response.status = status;
      l->response.error = Scrub(message);
      l->response.http_status = http_status;
    }
  }

  void StartLogical(Logical* l) {
    const ChatRequest& r = l->request;
    AddHeaderSecrets(r);
    const int n = std::max(1, r.n);
    l->samples.assign(static_cast<size_t>(n), std::nullopt);
    l->sample_usage.assign(static_cast<size_t>(n), Usage());
    l->fetched.assign(static_cast<size_t>(n), false);
    l->temperature = r.temperature ? r.temperature : config.temperature;
    l->max_tokens = r.max_tokens ? r.max_tokens : config.max_tokens;
    l->base_seed = r.seed ? r.seed : config.seed;
    l->send_seed = l->base_seed.has_value() || n > 1;
    l->response.tag = r.tag;
    std::vector<int> missing;
    if (cache) {
      l->digest = CacheRequestDigest(endpoint_key, config.model, CacheParams(*l), CanonicalMessagesJson(r.messages));
      for (int i = 0; i < n; ++i) {
        Result<std::optional<CachedSample>> hit = cache->Get(CacheKey(l->digest, i));
        if (!hit.ok()) {
          Fail(l, ChatStatus::kCacheError, hit.status().message(), 0);
          continue;
        }
        if (hit->has_value()) {
          const CachedSample& s = **hit;
          // A cache written before scrubbing covered replies may still hold a key.
          l->samples[static_cast<size_t>(i)] = ChatChoice{Scrub(s.content), Scrub(s.finish_reason), true};
          l->sample_usage[static_cast<size_t>(i)] = s.usage;
          if (l->model_seen.empty()) l->model_seen = Scrub(s.model);
        } else {
          missing.push_back(i);
        }
      }
      if (l->response.status == ChatStatus::kCacheError) {
        missing.clear();
      } else if (!missing.empty() && config.cache_mode == CacheMode::kReplayOnly) {
        Fail(l, ChatStatus::kReplayMiss,
             "replay-only cache " + cache->path() + " has no entry for sample " + std::to_string(missing.front()) +
                 " of this request" + (r.tag.empty() ? std::string() : " (" + r.tag + ")"),
             0);
        missing.clear();
      }
    } else {
      for (int i = 0; i < n; ++i) missing.push_back(i);
    }
    // A partial cache hit re-fetches the missing samples one by one (each with its own seed).
    PlanTransfers(l, missing, /*allow_n=*/static_cast<int>(missing.size()) == n);
    if (l->open_transfers == 0) Finish(l);
  }

  CURL* AcquireEasy() {
    if (!free_easy.empty()) {
      CURL* e = free_easy.back();
      free_easy.pop_back();
      curl_easy_reset(e);
      return e;
    }
    return curl_easy_init();
  }

  static size_t WriteCb(char* data, size_t size, size_t count, void* user) {
    auto* t = static_cast<Transfer*>(user);
    const size_t n = size * count;
    if (static_cast<int64_t>(t->response.size() + n) > t->max_response_bytes) {
      t->too_large = true;
      return 0;  // curl ends the transfer with CURLE_WRITE_ERROR
    }
    t->response.append(data, n);
    return n;
  }

  static size_t HeaderCb(char* data, size_t size, size_t count, void* user) {
    auto* t = static_cast<Transfer*>(user);
    std::string_view line(data, size * count);
    if (line.rfind("HTTP/", 0) == 0) {  // a new response (e.g. after 100 Continue)
      t->retry_after.clear();
      t->retry_after_ms.clear();
      t->should_retry.clear();
    }
    const size_t colon = line.find(':');
    if (colon != std::string_view::npos) {
      const std::string name = Lower(line.substr(0, colon));
      const std::string value = TrimCopy(line.substr(colon + 1));
      if (name == "retry-after")
        t->retry_after = value;
      else if (name == "retry-after-ms")
        t->retry_after_ms = value;
      else if (name == "x-should-retry")
        t->should_retry = Lower(value);
    }
    return size * count;
  }

  void StartTransfer(Transfer* t) {
    const Clock::time_point now = Clock::now();
    if (t->waiting_retry) {
      t->owner->response.retry_wait_ms += MsBetween(t->failed_at, now);
      t->waiting_retry = false;
    }
    t->response.clear();
    t->too_large = false;
    t->max_response_bytes = config.max_response_bytes;
    t->retry_after.clear();
    t->retry_after_ms.clear();
    t->should_retry.clear();
    t->errbuf[0] = 0;
    CURL* e = AcquireEasy();
    t->easy = e;
    curl_slist_free_all(t->headers);
    t->headers = nullptr;
    t->headers = curl_slist_append(t->headers, "Content-Type: application/json");
    t->headers = curl_slist_append(t->headers, "Expect:");  // no 100-continue round trip
    if (!api_key.empty()) {
      const AuthStyle style = config.auth != AuthStyle::kAuto ? config.auth
                              : kind == ServerKind::kAzure    ? AuthStyle::kApiKeyHeader
                                                              : AuthStyle::kBearer;
      if (style == AuthStyle::kBearer)
        t->headers = curl_slist_append(t->headers, ("Authorization: Bearer " + api_key).c_str());
      else if (style == AuthStyle::kApiKeyHeader)
        t->headers = curl_slist_append(t->headers, ("api-key: " + api_key).c_str());
    }
    for (const auto& [name, value] : t->owner->request.headers) {
      t->headers = curl_slist_append(t->headers, (name + ": " + value).c_str());
    }
    curl_easy_setopt(e, CURLOPT_URL, url.c_str());
    curl_easy_setopt(e, CURLOPT_POST, 1L);
    curl_easy_setopt(e, CURLOPT_POSTFIELDS, t->body.data());
    curl_easy_setopt(e, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(t->body.size()));
    curl_easy_setopt(e, CURLOPT_HTTPHEADER, t->headers);
    curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, &WriteCb);
    curl_easy_setopt(e, CURLOPT_WRITEDATA, t);
    curl_easy_setopt(e, CURLOPT_HEADERFUNCTION, &HeaderCb);
    curl_easy_setopt(e, CURLOPT_HEADERDATA, t);
    curl_easy_setopt(e, CURLOPT_PRIVATE, t);
    curl_easy_setopt(e, CURLOPT_ERRORBUFFER, t->errbuf);
    curl_easy_setopt(e, CURLOPT_TIMEOUT_MS, static_cast<long>(config.timeout_ms));
    curl_easy_setopt(e, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(config.connect_timeout_ms));
    curl_easy_setopt(e, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(e, CURLOPT_ACCEPT_ENCODING, "");
    curl_easy_setopt(e, CURLOPT_TCP_KEEPALIVE, 1L);
    curl_easy_setopt(e, CURLOPT_USERAGENT, "batchnav-llm/1");
    ++t->attempt;
    ++t->owner->response.http_requests;
    ++active;
    curl_multi_add_handle(multi, e);
  }

  void ReleaseEasy(Transfer* t) {
    curl_multi_remove_handle(multi, t->easy);
    free_easy.push_back(t->easy);
    t->easy = nullptr;
    curl_slist_free_all(t->headers);
    t->headers = nullptr;
    --active;
  }

  double BackoffMs(const Transfer& t) const {
    const int k = t.attempt - 1;  // retries so far
    double d = config.backoff_base_ms * std::pow(2.0, std::min(k, 30));
    d = std::min(d, config.backoff_max_ms);
    CounterRng rng(config.jitter_seed, t.owner->id, static_cast<uint64_t>(t.attempt));
    return d * (1.0 - 0.25 * rng.Uniform());
  }

  // Retry delay: the server's retry-after-ms / retry-after when sane, else the backoff.
  double RetryDelayMs(const Transfer& t) const {
    std::optional<double> server = ParseRetryAfterMs(t.retry_after_ms, true);
    if (!server) server = ParseRetryAfterMs(t.retry_after, false);
    if (server && *server > 0 && *server <= config.max_retry_after_ms) return *server;
    return BackoffMs(t);
  }

  void CompleteTransfer(Transfer* t, bool ok_status, ChatStatus status, const std::string& message, int http) {
    Logical* l = t->owner;
    if (!ok_status) Fail(l, status, message + " (after " + std::to_string(t->attempt - 1) + " retries)", http);
    --l->open_transfers;
    if (l->open_transfers == 0) Finish(l);
  }

  // Decides what a finished attempt means: success, retry later, or final failure.
  void OnDone(Transfer* t, CURLcode code) {
    Logical* l = t->owner;
    long http = 0;
    curl_easy_getinfo(t->easy, CURLINFO_RESPONSE_CODE, &http);
    ReleaseEasy(t);
    l->response.http_status = static_cast<int>(http);
    const std::string where = "POST " + url;

    ChatStatus status = ChatStatus::kOk;
    std::string message;
    bool retryable = false;

    if (t->too_large) {
      status = ChatStatus::kResponseTooLarge;
      message = where +
                ": the response body exceeds llm.max_response_bytes = " + std::to_string(config.max_response_bytes) +
                " bytes (HTTP " + std::to_string(http) + ")";
    } else if (code != CURLE_OK) {
      const std::string detail = t->errbuf[0] ? std::string(t->errbuf) : std::string(curl_easy_strerror(code));
      if (code == CURLE_OPERATION_TIMEDOUT) {
        status = ChatStatus::kTimeout;
        message = where + ": timed out after " + std::to_string(config.timeout_ms) + " ms";
        retryable = true;
      } else {
        status = ChatStatus::kConnectionError;
        message = where + ": " + detail;
        retryable = code == CURLE_COULDNT_CONNECT || code == CURLE_RECV_ERROR || code == CURLE_SEND_ERROR ||
                    code == CURLE_GOT_NOTHING || code == CURLE_PARTIAL_FILE || code == CURLE_COULDNT_RESOLVE_HOST;
      }
    } else if (http == 200) {
      Result<ParsedCompletion> parsed = ParseChatCompletionBody(t->response);
      if (parsed.ok() && !parsed->choices.empty()) {
        AcceptCompletion(t, *parsed);
        return;
      }
      status = ChatStatus::kMalformedResponse;
      message = where + ": HTTP 200 with a malformed body: " +
                (parsed.ok() ? std::string("no choices") : parsed.status().message());
      retryable = true;
    } else {
      const ParsedError err = ParseErrorBody(t->response);
      // Scrubbed before it is cut: a key straddling the cut would leave its prefix behind.
      std::string text = Scrub(err.message.empty() ? t->response : err.message);
      if (err.message.empty() && text.size() > 200) text = text.substr(0, 200);
      if (text.size() > 300) text = text.substr(0, 300) + "...";
      const std::string code = Scrub(err.code.empty() ? err.type : err.code);
      message = where + ": HTTP " + std::to_string(http) + (code.empty() ? "" : " " + code) + ": " + text;
      const bool quota = http == 429 && (err.code == "insufficient_quota" || err.type == "insufficient_quota");
      // Servers without `n` (llama.cpp) reject it with an error; switch to fan-out for good.
      const std::string lower = Lower(text);
      if (t->n_request && config.supports_n == NSupport::kAuto && http >= 400 && http != 429 && !quota &&
          (lower.find("choice") != std::string::npos || lower.find("'n'") != std::string::npos ||
           lower.find("\"n\"") != std::string::npos || lower.find("n must") != std::string::npos)) {
        LogInfo("llm: " + Scrub(where) + " does not support n > 1; fanning out from now on");
        supports_n = false;
        std::vector<int> samples = t->samples;
        PlanTransfers(l, samples, false);
        --l->open_transfers;
        return;
      }
      if (quota) {
        status = ChatStatus::kQuotaExceeded;
      } else if (http == 429) {
        status = ChatStatus::kRateLimited;
        retryable = true;
      } else if (http >= 500 || http == 408 || http == 409) {
        status = ChatStatus::kServerError;
        retryable = true;
      } else {
        status = ChatStatus::kHttpError;
      }
    }
    if (t->should_retry == "false") retryable = false;
    if (t->should_retry == "true" && status != ChatStatus::kQuotaExceeded) retryable = true;

    if (retryable && t->attempt <= config.max_retries) {
      const double delay = RetryDelayMs(*t);
      Log(LogLevel::kDebug,
          "llm: " + Scrub(message) + "; retry " + std::to_string(t->attempt) + " in " + std::to_string(delay) + " ms");
      ++l->response.retries;
      t->failed_at = Clock::now();
      t->waiting_retry = true;
      t->not_before = t->failed_at + std::chrono::microseconds(static_cast<int64_t>(delay * 1000.0));
      delayed.emplace(t->not_before, t);
      return;
    }
    LogWarning("llm: " + Scrub(message));
    CompleteTransfer(t, false, status, message, static_cast<int>(http));
  }

  void AcceptCompletion(Transfer* t, const ParsedCompletion& parsed) {
    Logical* l = t->owner;
    const size_t k = t->samples.size();
    const size_t got = std::min(parsed.choices.size(), k);
    if (l->model_seen.empty()) l->model_seen = Scrub(parsed.model);
    // This request's usage, split over its samples: the prompt once (on the first sample), the
    // completion tokens in proportion to the text lengths.
    Usage total;
    if (parsed.usage) {
      total = *parsed.usage;
    } else {
      total.estimated = true;
      total.prompt_tokens = EstimatePromptTokens(l->request.messages);
      for (size_t j = 0; j < got; ++j) total.completion_tokens += EstimateCompletionTokens(parsed.choices[j].content);
    }
    size_t chars = 0;
    for (size_t j = 0; j < got; ++j) chars += parsed.choices[j].content.size() + 1;
    int64_t given = 0;
    for (size_t j = 0; j < got; ++j) {
      const int s = t->samples[j];
      ChatChoice c = parsed.choices[j];
      c.content = Scrub(std::move(c.content));
      c.finish_reason = Scrub(std::move(c.finish_reason));
      c.from_cache = false;
      l->samples[static_cast<size_t>(s)] = std::move(c);
      l->fetched[static_cast<size_t>(s)] = true;
      Usage share;
      share.estimated = total.estimated;
      if (j == 0) {
        share.prompt_tokens = total.prompt_tokens;
        share.cached_prompt_tokens = total.cached_prompt_tokens;
      }
      share.completion_tokens =
          j + 1 == got ? total.completion_tokens - given
                       : static_cast<int64_t>(static_cast<double>(total.completion_tokens) *
                                              (parsed.choices[j].content.size() + 1) / static_cast<double>(chars));
      given += share.completion_tokens;
      l->sample_usage[static_cast<size_t>(s)] = share;
      if (cache && config.cache_mode == CacheMode::kReadWrite) {
        const ChatChoice& stored = *l->samples[static_cast<size_t>(s)];
        cache_rows.emplace_back(CacheKey(l->digest, s),
                                CachedSample{Scrub(parsed.model), stored.content, stored.finish_reason, share});
      }
    }
    if (got < k) {
      // Ollama ignores n: fetch the remaining samples one by one.
      if (config.supports_n == NSupport::kAuto && supports_n) {
        LogInfo("llm: server answered " + std::to_string(got) + " of " + std::to_string(k) +
                " choices; fanning out from now on");
        supports_n = false;
      }
      std::vector<int> rest(t->samples.begin() + static_cast<long>(got), t->samples.end());
      PlanTransfers(l, rest, false);
    }
    CompleteTransfer(t, true, ChatStatus::kOk, "", 200);
  }

  void Finish(Logical* l) {
    ChatResponse& r = l->response;
    r.model = l->model_seen.empty() ? config.model : l->model_seen;
    r.latency_ms = MsBetween(l->submitted, Clock::now());
    for (size_t i = 0; i < l->samples.size(); ++i) {
      if (!l->samples[i]) continue;
      r.choices.push_back(*l->samples[i]);
      r.usage += l->sample_usage[i];
      if (l->fetched[i])
        r.billed_usage += l->sample_usage[i];
      else
        ++r.cached_samples;
    }
    r.cached = r.cached_samples > 0 && r.cached_samples == static_cast<int>(l->samples.size());
    r.cost_usd = CostUsd(price, r.billed_usage);
    {
      std::lock_guard<std::mutex> lock(mu);
      ++stats.completed;
      if (!r.ok()) ++stats.failed;
      stats.http_requests += r.http_requests;
      stats.retries += r.retries;
      stats.samples_from_cache += r.cached_samples;
      stats.samples_fetched += static_cast<int64_t>(std::count(l->fetched.begin(), l->fetched.end(), true));
      stats.billed_usage += r.billed_usage;
      stats.cost_usd += r.cost_usd;
      stats.retry_wait_ms += r.retry_wait_ms;
      results.emplace(l->id, std::move(r));
    }
    --outstanding;
    finished.push_back(l->id);
  }

  std::vector<RequestId> finished;  // logicals to drop at the end of Pump

  // Pumps, sleeping in curl_multi_poll (woken by socket activity or the next retry timer).
  bool PumpUntil(double timeout_ms, const std::function<bool()>& done) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::microseconds(static_cast<int64_t>(timeout_ms * 1000));
    while (true) {
      Pump();
      if (done()) return true;
      const Clock::time_point now = Clock::now();
      if (now >= deadline) return false;
      double wait = std::min(MsBetween(now, deadline), 50.0);
      if (!delayed.empty()) wait = std::min(wait, std::max(0.0, MsBetween(now, delayed.begin()->first)));
      int numfds = 0;
      curl_multi_poll(multi, nullptr, 0, static_cast<int>(std::ceil(wait)), &numfds);
    }
  }

  void Perform() {
    int running = 0;
    curl_multi_perform(multi, &running);
    int queued = 0;
    while (CURLMsg* msg = curl_multi_info_read(multi, &queued)) {
      if (msg->msg != CURLMSG_DONE) continue;
      Transfer* t = nullptr;
      curl_easy_getinfo(msg->easy_handle, CURLINFO_PRIVATE, reinterpret_cast<char**>(&t));
      OnDone(t, msg->data.result);
    }
  }

  void StartReady() {
    const Clock::time_point now = Clock::now();
    while (!delayed.empty() && delayed.begin()->first <= now) {
      ready.push_back(delayed.begin()->second);
      delayed.erase(delayed.begin());
    }
    while (!ready.empty() && active < config.max_in_flight) {
      Transfer* t = ready.front();
      ready.pop_front();
      StartTransfer(t);
    }
  }

  void Pump() {
    std::vector<Logical*> fresh;
    {
      std::lock_guard<std::mutex> lock(mu);
      fresh.swap(inbox);
    }
    for (Logical* l : fresh) {
      live.emplace(l->id, std::unique_ptr<Logical>(l));
      StartLogical(l);
    }
    StartReady();
    Perform();
    // Retries due now and transfers freed by completions go out in the same Pump.
    if (!ready.empty() || (!delayed.empty() && delayed.begin()->first <= Clock::now())) {
      StartReady();
      Perform();
    }
    if (!cache_rows.empty()) {
      Status s = cache->PutBatch(cache_rows);
      if (!s.ok() && !warned_cache_write) {
        LogWarning("llm: response cache write failed: " + s.message());
        warned_cache_write = true;
      }
      cache_rows.clear();
    }
    for (RequestId id : finished) live.erase(id);
    finished.clear();
  }
};

// ------------------------------------------------------------------ public API
LlmClient::LlmClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LlmClient::~LlmClient() = default;

Result<std::unique_ptr<LlmClient>> LlmClient::Create(const LlmClientConfig& config) {
  BN_RETURN_IF_ERROR(ValidateLlmClientConfig(config));
  BN_ASSIGN_OR_RETURN(PriceTable prices, PriceTable::Load(config.prices_path));
  return Create(config, prices);
}

Result<std::unique_ptr<LlmClient>> LlmClient::Create(const LlmClientConfig& config, const PriceTable& prices) {
  BN_RETURN_IF_ERROR(ValidateLlmClientConfig(config));
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  BN_ASSIGN_OR_RETURN(impl->price, prices.Find(config.model));
  impl->kind = ResolveServerKind(config);
  impl->supports_n =
      config.supports_n == NSupport::kYes || (config.supports_n == NSupport::kAuto &&
                                              impl->kind != ServerKind::kOllama && impl->kind != ServerKind::kLlamaCpp);
  if (!config.api_key_env.empty()) {
    const char* key = std::getenv(config.api_key_env.c_str());
    if (key && *key) {
      impl->api_key = key;
      impl->AddSecret(impl->api_key);
    } else if (impl->kind == ServerKind::kOpenAi || impl->kind == ServerKind::kAzure) {
      return InvalidArgument("llm.api_key_env: environment variable " + config.api_key_env +
                             " is not set (needed for " + ServerKindName(impl->kind) + ")");
    }
  }
  std::string base = config.base_url;
  while (!base.empty() && base.back() == '/') base.pop_back();
  impl->url = base + "/chat/completions" + (config.url_query.empty() ? "" : "?" + config.url_query);
  impl->endpoint_key = config.cache_endpoint_key.empty() ? base : config.cache_endpoint_key;
  if (config.cache_mode != CacheMode::kOff) {
    BN_ASSIGN_OR_RETURN(impl->cache,
                        ResponseCache::Open(config.cache_path, config.cache_mode == CacheMode::kReplayOnly));
  }
  std::call_once(g_curl_init, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
  impl->multi = curl_multi_init();
  if (!impl->multi) return Internal("llm: curl_multi_init failed");
  curl_multi_setopt(impl->multi, CURLMOPT_MAX_TOTAL_CONNECTIONS, static_cast<long>(config.max_in_flight));
  curl_multi_setopt(impl->multi, CURLMOPT_MAXCONNECTS, static_cast<long>(config.max_in_flight));
  return std::unique_ptr<LlmClient>(new LlmClient(std::move(impl)));
}

RequestId LlmClient::Submit(ChatRequest request) {
  auto* l = new Impl::Logical();
  l->id = impl_->next_id.fetch_add(1);
  l->request = std::move(request);
  l->submitted = Clock::now();
  ++impl_->outstanding;
  std::lock_guard<std::mutex> lock(impl_->mu);
  ++impl_->stats.submitted;
  impl_->inbox.push_back(l);
  return l->id;
}

void LlmClient::Pump() { impl_->Pump(); }

std::optional<ChatResponse> LlmClient::TakeResult(RequestId id) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  auto it = impl_->results.find(id);
  if (it == impl_->results.end()) return std::nullopt;
  ChatResponse r = std::move(it->second);
  impl_->results.erase(it);
  return r;
}

bool LlmClient::IsDone(RequestId id) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->results.count(id) > 0;
}

std::vector<RequestId> LlmClient::CompletedIds() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  std::vector<RequestId> ids;
  for (const auto& [id, r] : impl_->results) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

bool LlmClient::WaitAll(double timeout_ms) {
  return impl_->PumpUntil(timeout_ms, [&] { return impl_->outstanding.load() == 0; });
}

bool LlmClient::Wait(RequestId id, double timeout_ms) {
  return impl_->PumpUntil(timeout_ms, [&] { return IsDone(id); });
}

bool LlmClient::WaitAny(double timeout_ms) {
  const int64_t before = impl_->outstanding.load();
  if (before == 0) return false;
  return impl_->PumpUntil(timeout_ms, [&] { return impl_->outstanding.load() < before; });
}

int64_t LlmClient::Outstanding() const { return impl_->outstanding.load(); }

LlmClientStats LlmClient::Stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->stats;
}

bool LlmClient::supports_n() const { return impl_->supports_n; }
ServerKind LlmClient::server_kind() const { return impl_->kind; }
const LlmClientConfig& LlmClient::config() const { return impl_->config; }

}  // namespace bn::llm
