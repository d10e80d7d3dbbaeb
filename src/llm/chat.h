#pragma once
// Plain data for OpenAI-compatible Chat Completions: what a policy submits and what comes back.
// No JSON or curl types here; the wire format lives in chat.cpp.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "src/core/status.h"

namespace bn::llm {

// One element of a message's content array: text, or an image given as a URL (InstructNav sends a
// `data:image/jpeg;base64,...` URL built from the panorama).
struct ContentPart {
  enum class Kind { kText, kImageUrl };
  Kind kind = Kind::kText;
  std::string text;          // kText
  std::string image_url;     // kImageUrl
  std::string image_detail;  // "", "low", "high" or "auto"; empty omits the field
};

struct ChatMessage {
  std::string role;                // system | developer | user | assistant
  std::string text;                // sent as a plain string when `parts` is empty
  std::vector<ContentPart> parts;  // sent as a content array when non-empty

  static ChatMessage Text(std::string role, std::string text);
  // Content array with one text part (how InstructNav sends its user messages).
  static ChatMessage TextPart(std::string role, std::string text);
  // Content array: one text part then one image part.
  static ChatMessage TextAndImage(std::string role, std::string text, std::string image_url,
                                  std::string image_detail = "");
  // All text of the message (string content or the text parts, joined by "\n").
  std::string JoinedText() const;
  int ImageCount() const;
};

struct ChatRequest {
  std::vector<ChatMessage> messages;
  int n = 1;                          // samples wanted; the client fans out when the server cannot do n
  std::optional<double> temperature;  // unset: the client config's value (unset there too: omitted)
  std::optional<int> max_tokens;      // unset: the client config's value
  std::optional<uint64_t> seed;       // unset: the client config's value; fan-out sends seed + i
  // Extra HTTP headers for this request only (e.g. the local server's X-Batchnav-Fault test header).
  std::vector<std::pair<std::string, std::string>> headers;
  std::string tag;  // free label carried into the response (e.g. "shf_pos")
};

struct Usage {
  int64_t prompt_tokens = 0;
  int64_t completion_tokens = 0;
  int64_t cached_prompt_tokens = 0;  // usage.prompt_tokens_details.cached_tokens (part of prompt_tokens)
  bool estimated = false;            // the server reported no usage; chars/4 estimates were used

  Usage& operator+=(const Usage& o) {
    prompt_tokens += o.prompt_tokens;
    completion_tokens += o.completion_tokens;
    cached_prompt_tokens += o.cached_prompt_tokens;
    estimated = estimated || o.estimated;
    return *this;
  }
};

enum class ChatStatus {
  kOk = 0,
  kTimeout,            // every attempt timed out (timeout_ms)
  kConnectionError,    // could not connect / connection reset, after all retries
  kRateLimited,        // 429 (rate limit) still after all retries
  kServerError,        // 5xx / 408 / 409 still after all retries
  kMalformedResponse,  // 200 whose body is not a chat completion, still after all retries
  kQuotaExceeded,      // 429 insufficient_quota: never retried, the run should stop paying
  kHttpError,          // another 4xx (bad request, auth, not found): never retried
  kReplayMiss,         // cache mode replay-only and the request is not in the cache
  kCacheError,         // the SQLite cache could not be read or written
  kResponseTooLarge,   // the body exceeded max_response_bytes: never retried
};
const char* ChatStatusName(ChatStatus status);

struct ChatChoice {
  std::string content;        // message.content ("" when the server sent null)
  std::string finish_reason;  // stop | length | content_filter | ...
  bool from_cache = false;
};

struct ChatResponse {
  ChatStatus status = ChatStatus::kOk;
  std::string error;    // human-readable; never contains the API key
  int http_status = 0;  // of the last HTTP attempt (0 when none was made)
  std::string tag;      // ChatRequest::tag
  std::string model;    // as reported by the server (or from the cache)
  // One per sample, in sample order. On failure: only the samples that did arrive.
  std::vector<ChatChoice> choices;
  Usage usage;          // all samples, cached ones with their original usage (for reference)
  Usage billed_usage;   // the samples fetched now; cost_usd is computed from this
  double cost_usd = 0;  // 0 for cached samples
  bool cached = false;  // every sample came from the cache
  int cached_samples = 0;
  int http_requests = 0;  // HTTP attempts made, including retries
  int retries = 0;
  double retry_wait_ms = 0;  // time spent waiting between a failed attempt and its retry
  double latency_ms = 0;     // from Submit() to completion (includes queueing behind max_in_flight)

  bool ok() const { return status == ChatStatus::kOk; }
};

// Token estimate used when a server reports no usage: ceil(chars / 4), plus 4 per message and 85
// per image (the low-detail image price of the tile models).
int64_t EstimatePromptTokens(const std::vector<ChatMessage>& messages);
int64_t EstimateCompletionTokens(std::string_view text);

// "data:image/jpeg;base64,<...>" for JPEG bytes (InstructNav's panorama encoding).
std::string JpegDataUrl(std::string_view jpeg_bytes);
std::string Base64Encode(std::string_view bytes);

// Wire format. `extra` fields (n, seed, temperature, max_tokens) are written only when set.
struct WireParams {
  std::string model;
  int n = 1;
  std::optional<double> temperature;
  std::optional<int> max_tokens;
  bool use_max_completion_tokens = false;  // newer OpenAI models want max_completion_tokens
  std::optional<uint64_t> seed;
};
std::string BuildChatCompletionBody(const std::vector<ChatMessage>& messages, const WireParams& params);
// Canonical JSON of the messages (sorted keys, no whitespace): the cache hashes this.
std::string CanonicalMessagesJson(const std::vector<ChatMessage>& messages);

struct ParsedCompletion {
  std::string model;
  std::vector<ChatChoice> choices;  // ordered by choices[].index
  std::optional<Usage> usage;       // absent when the server sent none
};
// Parses a 200 body. ParseError when it is not JSON or has no choices array.
Result<ParsedCompletion> ParseChatCompletionBody(std::string_view body);

struct ParsedError {
  std::string message;
  std::string type;
  std::string code;
};
// Parses an OpenAI error body {"error": {...}}; empty fields when it is not one.
ParsedError ParseErrorBody(std::string_view body);

}  // namespace bn::llm
