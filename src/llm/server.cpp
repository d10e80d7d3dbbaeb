#include "src/llm/server.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include "src/core/json_depth.h"
#include "src/core/log.h"
#include "src/core/rng.h"
#include "src/llm/chat.h"
#include "src/llm/cooccurrence.h"

namespace bn::llm {

using nlohmann::json;

bool IsKnownFault(std::string_view kind) {
  return kind == "429" || kind == "quota" || kind == "500" || kind == "503" || kind == "400" || kind == "malformed" ||
         kind == "hang" || kind == "noretry";
}

int64_t LocalTokenCount(std::string_view text) {
  int64_t tokens = 0;
  size_t run = 0;
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || u >= 0x80) {
      ++run;
      continue;
    }
    tokens += static_cast<int64_t>((run + 3) / 4);
    run = 0;
    if (!std::isspace(u)) ++tokens;
  }
  return tokens + static_cast<int64_t>((run + 3) / 4);
}

namespace {

// With a charset parameter httplib does not compress the body: brotli/gzip on loopback costs more
// CPU than the whole request otherwise.
constexpr const char* kJsonType = "application/json; charset=utf-8";

// Length of the prefix of `text` holding its first `max_tokens` tokens under LocalTokenCount.
size_t TokenPrefixLength(std::string_view text, int64_t max_tokens) {
  int64_t tokens = 0;
  size_t run = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char u = static_cast<unsigned char>(text[i]);
    if (std::isalnum(u) || u >= 0x80) {
      if (run % 4 == 0 && tokens + 1 > max_tokens) return i;
      if (run % 4 == 0) ++tokens;
      ++run;
      continue;
    }
    run = 0;
    if (!std::isspace(u)) {
      if (tokens + 1 > max_tokens) return i;
      ++tokens;
    }
  }
  return text.size();
}

// Replies may quote request text cut at a byte position (max_tokens): invalid UTF-8 is replaced, not thrown on.
std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

bool SameHeaderName(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

// A test header's number of milliseconds, clamped to [0, max_ms]; 0 when it is not a finite number.
double HeaderMs(const std::string& value, double max_ms) {
  const double v = std::atof(value.c_str());
  if (!std::isfinite(v) || v <= 0) return 0;
  return std::min(v, max_ms);
}

json ErrorJson(const std::string& message, const std::string& type, const std::string& code) {
  json e = {{"message", message}, {"type", type}, {"param", nullptr}};
  e["code"] = code.empty() ? json(nullptr) : json(code);
  return json{{"error", e}};
}

std::string FormatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

// Request messages as the backend sees them; ParseError on a bad shape.
Result<std::vector<ChatMessage>> ReadMessages(const json& body) {
  auto it = body.find("messages");
  if (it == body.end() || !it->is_array() || it->empty()) return ParseError("'messages' must be a non-empty array");
  std::vector<ChatMessage> out;
  for (size_t i = 0; i < it->size(); ++i) {
    const json& m = (*it)[i];
    const std::string where = "messages[" + std::to_string(i) + "]";
    if (!m.is_object() || !m.contains("role") || !m["role"].is_string())
      return ParseError(where + " needs a string 'role'");
    ChatMessage msg;
    msg.role = m["role"].get<std::string>();
    const json content = m.value("content", json(nullptr));
    if (content.is_string()) {
      msg.text = content.get<std::string>();
    } else if (content.is_array()) {
      for (const json& p : content) {
        if (!p.is_object() || !p.contains("type")) return ParseError(where + ": content parts need a 'type'");
        ContentPart part;
        const std::string type = p["type"].is_string() ? p["type"].get<std::string>() : "";
        if (type == "text") {
          if (!p.contains("text") || !p["text"].is_string()) return ParseError(where + ": text part needs 'text'");
          part.text = p["text"].get<std::string>();
        } else if (type == "image_url") {
          part.kind = ContentPart::Kind::kImageUrl;
          const json& url = p.value("image_url", json(nullptr));
          if (url.is_object() && url.contains("url") && url["url"].is_string())
            part.image_url = url["url"].get<std::string>();
          else if (url.is_string())
            part.image_url = url.get<std::string>();
          else
            return ParseError(where + ": image_url part needs 'image_url.url'");
        } else {
          return ParseError(where + ": unsupported content part type '" + type + "'");
        }
        msg.parts.push_back(std::move(part));
      }
    } else if (!content.is_null()) {
      return ParseError(where + ": 'content' must be a string or an array");
    }
    out.push_back(std::move(msg));
  }
  return out;
}

}  // namespace

struct ChatCompletionsHandler::Impl {
  LlmServerOptions options;
  std::unique_ptr<CooccurrenceBackend> backend;
  std::string api_key;

  std::atomic<int64_t> arrivals{0};
  std::atomic<int64_t> answered{0};
  std::atomic<int64_t> completions{0};
  std::atomic<int64_t> faults{0};
  std::atomic<int64_t> auth_failures{0};

  mutable std::mutex mu;
  std::condition_variable cv;
  bool stop_requested = false;
  std::unordered_map<uint64_t, int> attempts;  // per (body, fault header): attempts seen
  std::unordered_set<uint64_t> seen_prefixes;  // emulated prompt cache

  // Sleeps for ms unless Stop() comes first; returns false when stopping.
  bool SleepMs(double ms) {
    std::unique_lock<std::mutex> lock(mu);
    return !cv.wait_for(lock, std::chrono::duration<double, std::milli>(ms), [&] { return stop_requested; });
  }

  void RequestStop() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stop_requested = true;
    }
    cv.notify_all();
  }

  std::string ChooseFault(const ChatHttpRequest& req, int64_t arrival) {
    const std::string header = req.Header("X-Batchnav-Fault");
    if (!header.empty()) {
      std::string spec = header;
      bool repeat = false;
      if (!spec.empty() && spec.back() == '*') {
        repeat = true;
        spec.pop_back();
      }
      std::vector<std::string> kinds;
      size_t pos = 0;
      while (pos <= spec.size()) {
        size_t comma = spec.find(',', pos);
        std::string k = spec.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        while (!k.empty() && k.front() == ' ') k.erase(k.begin());
        while (!k.empty() && k.back() == ' ') k.pop_back();
        if (!k.empty()) kinds.push_back(k);
        if (comma == std::string::npos) break;
        pos = comma + 1;
      }
      if (kinds.empty()) return {};
      const uint64_t key = HashString(req.body) ^ (HashString(header) * 0x9e3779b97f4a7c15ull);
      int attempt;
      {
        std::lock_guard<std::mutex> lock(mu);
        attempt = attempts[key]++;
      }
      if (attempt < static_cast<int>(kinds.size())) return kinds[static_cast<size_t>(attempt)];
      return repeat ? kinds.back() : std::string();
    }
    if (arrival < static_cast<int64_t>(options.faults.size())) return options.faults[static_cast<size_t>(arrival)];
    if (options.error_rate > 0) {
      CounterRng rng(options.seed, HashString("batchnav-error-rate"), static_cast<uint64_t>(arrival));
      if (rng.Uniform() < options.error_rate) return "500";
    }
    return {};
  }

  void RetryHeaders(const ChatHttpRequest& req, ChatHttpResponse& res) {
    double after_s = options.retry_after_s;
    double after_ms = options.retry_after_ms;
    if (req.HasHeader("X-Batchnav-Retry-After")) after_s = std::atof(req.Header("X-Batchnav-Retry-After").c_str());
    if (req.HasHeader("X-Batchnav-Retry-After-Ms"))
      after_ms = std::atof(req.Header("X-Batchnav-Retry-After-Ms").c_str());
    if (after_s > 0) res.headers.emplace_back("retry-after", FormatSeconds(after_s));
    if (after_ms >= 0) res.headers.emplace_back("retry-after-ms", FormatSeconds(after_ms));
  }

  // Writes the injected fault's response.
  void ApplyFault(const std::string& fault, const ChatHttpRequest& req, ChatHttpResponse& res) {
    ++faults;
    if (fault == "429") {
      RetryHeaders(req, res);
      res.headers.emplace_back("x-ratelimit-limit-requests", "60");
      res.headers.emplace_back("x-ratelimit-remaining-requests", "0");
      res.headers.emplace_back("x-ratelimit-reset-requests", "1s");
      res.status = 429;
      res.body = Dump(ErrorJson("Rate limit reached for " + options.model_name +
                                    " in organization org-batchnav on requests per min (RPM): Limit 60, Used 60, "
                                    "Requested 1. Please try again in 1s.",
                                "requests", "rate_limit_exceeded"));
    } else if (fault == "quota") {
      res.status = 429;
      res.body = Dump(ErrorJson("You exceeded your current quota, please check your plan and billing details.",
                                "insufficient_quota", "insufficient_quota"));
    } else if (fault == "500") {
      res.status = 500;
      res.body = Dump(
          ErrorJson("The server had an error while processing your request. Sorry about that!", "server_error", ""));
    } else if (fault == "noretry") {
      res.status = 500;
      res.headers.emplace_back("x-should-retry", "false");
      res.body = Dump(ErrorJson("The server had an error and asks not to be retried.", "server_error", ""));
    } else if (fault == "503") {
      RetryHeaders(req, res);
      res.status = 503;
      res.body = Dump(ErrorJson("The engine is currently overloaded, please try again later.", "server_error", ""));
    } else if (fault == "400") {
      res.status = 400;
      res.body = Dump(ErrorJson("Invalid request (injected by X-Batchnav-Fault).", "invalid_request_error", ""));
    } else if (fault == "malformed") {
      res.status = 200;
      res.body = Dump(
          "{\"id\":\"chatcmpl-broken\",\"object\":\"chat.completion\",\"choices\":[{\"index\":0,"
          "\"message\":{\"role\":\"assistant\",\"content\":\"Reasoning: the answer is");
    } else if (fault == "hang") {
      SleepMs(options.hang_max_ms);
      res.status = 504;
      res.body = Dump(ErrorJson("Gateway timeout (injected hang).", "server_error", ""));
    } else {
      res.status = 400;
      res.body = Dump(ErrorJson("unknown X-Batchnav-Fault kind '" + fault + "'", "invalid_request_error", ""));
    }
  }

  bool CheckAuth(const ChatHttpRequest& req, ChatHttpResponse& res) {
    if (api_key.empty()) return true;
    std::string given;
    const std::string auth = req.Header("Authorization");
    if (auth.rfind("Bearer ", 0) == 0)
      given = auth.substr(7);
    else
      given = req.Header("api-key");
    if (given == api_key) return true;
    ++auth_failures;
    res.status = 401;
    // Like OpenAI, the message quotes the key it received: clients must keep it out of their logs.
    res.body = Dump(ErrorJson("Incorrect API key provided: " + given + ". You can find your API key in your settings.",
                              "invalid_request_error", "invalid_api_key"));
    return false;
  }

  void Handle(const ChatHttpRequest& req, ChatHttpResponse& res) {
    const int64_t arrival = arrivals.fetch_add(1);
    if (options.max_requests > 0 && arrival >= options.max_requests) {
      res.status = 503;
      res.body = Dump(ErrorJson("server is shutting down (--max-requests reached)", "server_error", ""));
      return;
    }
    struct CountOnExit {
      Impl* impl;
      ~CountOnExit() {
        const int64_t done = ++impl->answered;
        if (impl->options.max_requests > 0 && done >= impl->options.max_requests) impl->RequestStop();
      }
    } count_on_exit{this};

    if (!CheckAuth(req, res)) return;
    double latency = options.latency_ms;
    if (options.latency_jitter_ms > 0) {
      CounterRng rng(options.seed, HashString("batchnav-latency"), static_cast<uint64_t>(arrival));
      latency += rng.Uniform(0, options.latency_jitter_ms);
    }
    if (req.HasHeader("X-Batchnav-Latency-Ms"))
      latency += HeaderMs(req.Header("X-Batchnav-Latency-Ms"), options.hang_max_ms);
    if (latency > 0 && !SleepMs(latency)) {
      res.status = 503;
      res.body = Dump(ErrorJson("server is stopping", "server_error", ""));
      return;
    }
    const std::string fault = ChooseFault(req, arrival);
    if (!fault.empty()) {
      ApplyFault(fault, req, res);
      return;
    }

    auto bad = [&](const std::string& message) {
      res.status = 400;
      res.body = Dump(ErrorJson(message, "invalid_request_error", ""));
    };
    // The messages are dumped recursively below (the sample stream's key): bound their nesting first.
    if (Status depth = CheckJsonNesting(req.body, "request body"); !depth.ok()) return bad(depth.message());
    json body = json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object()) return bad("request body is not a JSON object");
    Result<std::vector<ChatMessage>> messages = ReadMessages(body);
    if (!messages.ok()) return bad(messages.status().message());
    int n = 1;
    if (body.contains("n")) {
      if (!body["n"].is_number_integer() || body["n"].get<int64_t>() < 1 || body["n"].get<int64_t>() > 128) {
        return bad("'n' must be an integer in [1, 128]");
      }
      n = body["n"].get<int>();
    }
    if (n > 1 && options.n_mode == ServerNMode::kReject) {
      res.status = 500;
      res.body = Dump(ErrorJson("Only one completion choice is allowed", "server_error", ""));
      return;
    }
    if (options.n_mode == ServerNMode::kIgnore) n = 1;
    double temperature = 1.0;  // the OpenAI default
    if (body.contains("temperature") && !body["temperature"].is_null()) {
      if (!body["temperature"].is_number()) return bad("'temperature' must be a number");
      temperature = body["temperature"].get<double>();
      if (temperature < 0 || temperature > 2) return bad("'temperature' must be in [0, 2]");
    }
    int64_t max_tokens = -1;
    for (const char* key : {"max_tokens", "max_completion_tokens"}) {
      if (body.contains(key) && !body[key].is_null()) {
        if (!body[key].is_number_integer() || body[key].get<int64_t>() < 1)
          return bad(std::string("'") + key + "' must be a positive integer");
        max_tokens = body[key].get<int64_t>();
      }
    }
    uint64_t seed = 0;
    if (body.contains("seed") && !body["seed"].is_null()) {
      if (!body["seed"].is_number_integer()) return bad("'seed' must be an integer");
      seed = body["seed"].is_number_unsigned() ? body["seed"].get<uint64_t>()
                                               : static_cast<uint64_t>(body["seed"].get<int64_t>());
    }
    if (body.contains("model") && !body["model"].is_string()) return bad("'model' must be a string");
    const std::string model = body.value("model", options.model_name);

    // The sample stream depends on the content only (not on n or the seed), so the n-th choice of
    // an n-request equals a single request sent with seed + n.
    const std::string content_key =
        model + "\n" + Dump(body["messages"]) + "\n" + FormatSeconds(temperature) + "\n" + std::to_string(max_tokens);
    const uint64_t stream = HashString(content_key);
    json choices = json::array();
    int64_t completion_tokens = 0;
    for (int i = 0; i < n; ++i) {
      CounterRng rng(options.seed, stream, seed + static_cast<uint64_t>(i));
      std::string text = backend->Complete(*messages, temperature, rng);
      std::string finish = "stop";
      if (max_tokens > 0) {
        const size_t keep = TokenPrefixLength(text, max_tokens);
        if (keep < text.size()) {
          text.resize(keep);
          finish = "length";
        }
      }
      completion_tokens += LocalTokenCount(text);
      choices.push_back({{"index", i},
                         {"message", {{"role", "assistant"}, {"content", text}}},
                         {"logprobs", nullptr},
                         {"finish_reason", finish}});
    }
    completions += n;

    // Prompt tokens (billed once, whatever n is) and the emulated prefix cache.
    std::vector<int64_t> prefix_tokens;
    std::vector<uint64_t> prefix_hashes;
    int64_t prompt_tokens = 0;
    uint64_t running = HashString(model);
    for (size_t m = 0; m < messages->size(); ++m) {
      const ChatMessage& msg = (*messages)[m];
      prompt_tokens += 4 + LocalTokenCount(msg.JoinedText()) + 85 * msg.ImageCount();
      running = HashString(Dump(body["messages"][m])) ^ (running * 0x100000001b3ull);
      prefix_tokens.push_back(prompt_tokens);
      prefix_hashes.push_back(running);
    }
    int64_t cached_tokens = 0;
    if (options.prompt_cache_min_tokens > 0) {
      std::lock_guard<std::mutex> lock(mu);
      for (size_t m = prefix_hashes.size(); m-- > 1;) {  // never the whole prompt's last message
        if (prefix_tokens[m - 1] >= options.prompt_cache_min_tokens && seen_prefixes.count(prefix_hashes[m - 1])) {
          cached_tokens = prefix_tokens[m - 1] / 128 * 128;
          break;
        }
      }
      if (seen_prefixes.size() > 1000000) seen_prefixes.clear();
      for (size_t m = 0; m + 1 < prefix_hashes.size(); ++m) {
        if (prefix_tokens[m] >= options.prompt_cache_min_tokens) seen_prefixes.insert(prefix_hashes[m]);
      }
    }

    json out = {{"id", "chatcmpl-batchnav-" + std::to_string(arrival)},
                {"object", "chat.completion"},
                {"created", static_cast<int64_t>(std::time(nullptr))},
                {"model", model},
                {"system_fingerprint", "batchnav-" + options.backend + "-" + std::to_string(options.seed)},
                {"choices", std::move(choices)}};
    const bool usage = options.report_usage && req.Header("X-Batchnav-Usage") != "none";
    if (usage) {
      out["usage"] = {{"prompt_tokens", prompt_tokens},
                      {"completion_tokens", completion_tokens},
                      {"total_tokens", prompt_tokens + completion_tokens},
                      {"prompt_tokens_details", {{"cached_tokens", cached_tokens}}}};
    }
    res.status = 200;
    res.body = Dump(out);
  }
};

ChatCompletionsHandler::ChatCompletionsHandler(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChatCompletionsHandler::~ChatCompletionsHandler() { impl_->RequestStop(); }

Result<std::unique_ptr<ChatCompletionsHandler>> ChatCompletionsHandler::Create(const LlmServerOptions& options) {
  if (options.backend != "cooccurrence") {
    return InvalidArgument("serve-llm: unknown backend '" + options.backend + "' (available: cooccurrence)");
  }
  if (options.error_rate < 0 || options.error_rate > 1)
    return InvalidArgument("serve-llm: error rate must be in [0, 1]");
  if (options.markdown_rate < 0 || options.markdown_rate > 1)
    return InvalidArgument("serve-llm: markdown rate must be in [0, 1]");
  if (options.latency_ms < 0 || options.latency_jitter_ms < 0)
    return InvalidArgument("serve-llm: latencies must be >= 0");
  for (const std::string& f : options.faults) {
    if (!IsKnownFault(f)) {
      return InvalidArgument("serve-llm: unknown fault '" + f +
                             "' (429, quota, 500, 503, 400, malformed, hang, noretry)");
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (!options.api_key_env.empty()) {
    const char* key = std::getenv(options.api_key_env.c_str());
    if (!key || !*key) return InvalidArgument("serve-llm: environment variable " + options.api_key_env + " is not set");
    impl->api_key = key;
  }
  BN_ASSIGN_OR_RETURN(CooccurrenceTable table, CooccurrenceTable::Load(options.cooccurrence_path));
  CooccurrenceBackend::Options backend_options;
  backend_options.markdown_rate = options.markdown_rate;
  impl->backend = std::make_unique<CooccurrenceBackend>(std::move(table), backend_options);
  return std::unique_ptr<ChatCompletionsHandler>(new ChatCompletionsHandler(std::move(impl)));
}

ChatHttpResponse ChatCompletionsHandler::Handle(const ChatHttpRequest& request) {
  ChatHttpResponse response;
  impl_->Handle(request, response);
  return response;
}

void ChatCompletionsHandler::RequestStop() { impl_->RequestStop(); }

bool ChatCompletionsHandler::Stopping() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->stop_requested;
}

void ChatCompletionsHandler::WaitForStop() {
  std::unique_lock<std::mutex> lock(impl_->mu);
  impl_->cv.wait(lock, [&] { return impl_->stop_requested; });
}

LlmServerStats ChatCompletionsHandler::stats() const {
  LlmServerStats s;
  s.chat_requests = impl_->arrivals.load();
  s.completions = impl_->completions.load();
  s.faults = impl_->faults.load();
  s.auth_failures = impl_->auth_failures.load();
  return s;
}

std::string ChatHttpRequest::Header(std::string_view name) const {
  for (const auto& [k, v] : headers) {
    if (SameHeaderName(k, name)) return v;
  }
  return "";
}

bool ChatHttpRequest::HasHeader(std::string_view name) const {
  for (const auto& [k, v] : headers) {
    if (SameHeaderName(k, name)) return true;
  }
  return false;
}

struct LlmServer::Impl {
  std::unique_ptr<ChatCompletionsHandler> handler;
  std::string model_name;
  httplib::Server http;
  std::thread listener;
  int port = 0;
  std::mutex stop_mu;  // serialises Stop(); never held by handlers
  bool stopped = false;
};

LlmServer::LlmServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

LlmServer::~LlmServer() { Stop(); }

Result<std::unique_ptr<LlmServer>> LlmServer::Start(const LlmServerOptions& options) {
  if (options.port < 0 || options.port > 65535) return InvalidArgument("serve-llm: port must be in [0, 65535]");
  if (options.threads < 1 || options.threads > 4096) return InvalidArgument("serve-llm: threads must be in [1, 4096]");
  auto impl = std::make_unique<Impl>();
  BN_ASSIGN_OR_RETURN(impl->handler, ChatCompletionsHandler::Create(options));
  impl->model_name = options.model_name;

  Impl* self = impl.get();
  const int threads = options.threads;
  impl->http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  impl->http.set_keep_alive_max_count(1000000);
  // httplib 0.11 only notices stop() when a keep-alive wait ends, so keep idle waits short.
  impl->http.set_keep_alive_timeout(2);
  impl->http.set_tcp_nodelay(true);
  impl->http.set_payload_max_length(64u << 20);
  impl->http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    res.status = 500;
    res.set_content(Dump(ErrorJson(what, "server_error", "")), kJsonType);
  });
  auto chat = [self](const httplib::Request& req, httplib::Response& res) {
    ChatHttpRequest request;
    request.body = req.body;
    for (const auto& [name, value] : req.headers) request.headers.emplace_back(name, value);
    ChatHttpResponse response = self->handler->Handle(request);
    res.status = response.status;
    for (const auto& [name, value] : response.headers) res.set_header(name.c_str(), value);
    res.set_content(response.body, kJsonType);
  };
  impl->http.Post("/v1/chat/completions", chat);
  impl->http.Post("/chat/completions", chat);
  auto models = [self](const httplib::Request&, httplib::Response& res) {
    json list = {
        {"object", "list"},
        {"data",
         json::array({{{"id", self->model_name}, {"object", "model"}, {"created", 0}, {"owned_by", "batchnav"}}})}};
    res.set_content(Dump(list), kJsonType);
  };
  impl->http.Get("/v1/models", models);
  impl->http.Get("/models", models);
  impl->http.Get("/health", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"status\":\"ok\"}", kJsonType);
  });

  // Loopback only: this server has no authentication worth the name.
  if (options.port == 0) {
    impl->port = impl->http.bind_to_any_port("127.0.0.1");
    if (impl->port <= 0) return Unavailable("serve-llm: cannot bind 127.0.0.1 to a free port");
  } else {
    if (!impl->http.bind_to_port("127.0.0.1", options.port)) {
      return Unavailable("serve-llm: cannot bind 127.0.0.1:" + std::to_string(options.port) + " (in use?)");
    }
    impl->port = options.port;
  }
  impl->listener = std::thread([self] { self->http.listen_after_bind(); });
  // stop() is a no-op until the accept loop runs, so do not hand out a server before that.
  for (int i = 0; i < 5000 && !impl->http.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return std::unique_ptr<LlmServer>(new LlmServer(std::move(impl)));
}

int LlmServer::port() const { return impl_->port; }

std::string LlmServer::base_url() const { return "http://127.0.0.1:" + std::to_string(impl_->port) + "/v1"; }

void LlmServer::Wait() {
  impl_->handler->WaitForStop();
  Stop();
}

void LlmServer::Stop() {
  if (!impl_) return;
  impl_->handler->RequestStop();  // wakes sleeping latency and hang handlers first
  std::lock_guard<std::mutex> guard(impl_->stop_mu);
  if (impl_->stopped) return;
  impl_->http.stop();
  if (impl_->listener.joinable()) impl_->listener.join();
  impl_->stopped = true;
}

bool LlmServer::Stopping() const { return impl_->handler->Stopping(); }

LlmServerStats LlmServer::stats() const { return impl_->handler->stats(); }

}  // namespace bn::llm
