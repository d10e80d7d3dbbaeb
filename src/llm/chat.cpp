#include "src/llm/chat.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "src/core/json_depth.h"

namespace bn::llm {

using nlohmann::json;

ChatMessage ChatMessage::Text(std::string role, std::string text) {
  ChatMessage m;
  m.role = std::move(role);
  m.text = std::move(text);
  return m;
}

ChatMessage ChatMessage::TextPart(std::string role, std::string text) {
  ChatMessage m;
  m.role = std::move(role);
  ContentPart part;
  part.text = std::move(text);
  m.parts.push_back(std::move(part));
  return m;
}

ChatMessage ChatMessage::TextAndImage(std::string role, std::string text, std::string image_url,
                                      std::string image_detail) {
  ChatMessage m = TextPart(std::move(role), std::move(text));
  ContentPart image;
  image.kind = ContentPart::Kind::kImageUrl;
  image.image_url = std::move(image_url);
  image.image_detail = std::move(image_detail);
  m.parts.push_back(std::move(image));
  return m;
}

std::string ChatMessage::JoinedText() const {
  if (parts.empty()) return text;
  std::string out;
  bool first = true;
  for (const ContentPart& p : parts) {
    if (p.kind != ContentPart::Kind::kText) continue;
    if (!first) out += '\n';
    out += p.text;
    first = false;
  }
  return out;
}

int ChatMessage::ImageCount() const {
  return static_cast<int>(std::count_if(parts.begin(), parts.end(),
                                        [](const ContentPart& p) { return p.kind == ContentPart::Kind::kImageUrl; }));
}

const char* ChatStatusName(ChatStatus status) {
  switch (status) {
    case ChatStatus::kOk: return "ok";
    case ChatStatus::kTimeout: return "timeout";
    case ChatStatus::kConnectionError: return "connection_error";
    case ChatStatus::kRateLimited: return "rate_limited";
    case ChatStatus::kServerError: return "server_error";
    case ChatStatus::kMalformedResponse: return "malformed_response";
    case ChatStatus::kQuotaExceeded: return "insufficient_quota";
    case ChatStatus::kHttpError: return "http_error";
    case ChatStatus::kReplayMiss: return "replay_miss";
    case ChatStatus::kCacheError: return "cache_error";
    case ChatStatus::kResponseTooLarge: return "response_too_large";
  }
  return "unknown";
}

int64_t EstimateCompletionTokens(std::string_view text) { return static_cast<int64_t>((text.size() + 3) / 4); }

int64_t EstimatePromptTokens(const std::vector<ChatMessage>& messages) {
  int64_t tokens = 0;
  for (const ChatMessage& m : messages) {
    tokens += 4 + EstimateCompletionTokens(m.JoinedText()) + 85 * m.ImageCount();
  }
  return tokens;
}

std::string Base64Encode(std::string_view bytes) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    uint32_t v =
        (uint32_t(uint8_t(bytes[i])) << 16) | (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint32_t(uint8_t(bytes[i + 2]));
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  if (i + 1 == bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out += "==";
  } else if (i + 2 == bytes.size()) {
    uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) | (uint32_t(uint8_t(bytes[i + 1])) << 8);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back('=');
  }
  return out;
}

std::string JpegDataUrl(std::string_view jpeg_bytes) { return "data:image/jpeg;base64," + Base64Encode(jpeg_bytes); }

namespace {

json MessagesJson(const std::vector<ChatMessage>& messages) {
  json out = json::array();
  for (const ChatMessage& m : messages) {
    json jm = {{"role", m.role}};
    if (m.parts.empty()) {
      jm["content"] = m.text;
    } else {
      json parts = json::array();
      for (const ContentPart& p : m.parts) {
        if (p.kind == ContentPart::Kind::kText) {
          parts.push_back({{"type", "text"}, {"text", p.text}});
        } else {
          json url = {{"url", p.image_url}};
          if (!p.image_detail.empty()) url["detail"] = p.image_detail;
          parts.push_back({{"type", "image_url"}, {"image_url", url}});
        }
      }
      jm["content"] = std::move(parts);
    }
    out.push_back(std::move(jm));
  }
  return out;
}

// A token count: a non-negative integer; anything else (a float, a negative or absurd value) is clamped.
int64_t IntField(const json& j, const char* key) {
  constexpr int64_t kMax = int64_t{1} << 53;
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return 0;
  if (it->is_number_unsigned()) return static_cast<int64_t>(std::min<uint64_t>(it->get<uint64_t>(), kMax));
  if (it->is_number_integer()) return std::clamp<int64_t>(it->get<int64_t>(), 0, kMax);
  const double d = it->get<double>();
  return std::isfinite(d) && d > 0 ? static_cast<int64_t>(std::min(d, static_cast<double>(kMax))) : 0;
}

}  // namespace

std::string BuildChatCompletionBody(const std::vector<ChatMessage>& messages, const WireParams& params) {
  json body = {{"model", params.model}, {"messages", MessagesJson(messages)}};
  if (params.n != 1) body["n"] = params.n;
  if (params.temperature) body["temperature"] = *params.temperature;
  if (params.max_tokens)
    body[params.use_max_completion_tokens ? "max_completion_tokens" : "max_tokens"] = *params.max_tokens;
  if (params.seed) body["seed"] = *params.seed;
  return body.dump();
}

std::string CanonicalMessagesJson(const std::vector<ChatMessage>& messages) { return MessagesJson(messages).dump(); }

Result<ParsedCompletion> ParseChatCompletionBody(std::string_view body) {
  BN_RETURN_IF_ERROR(CheckJsonNesting(body, "response body"));
  json j = json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return ParseError("response body is not JSON");
  if (!j.is_object()) return ParseError("response body is not a JSON object");
  auto choices = j.find("choices");
  if (choices == j.end() || !choices->is_array()) return ParseError("response has no choices array");
  ParsedCompletion out;
  if (auto m = j.find("model"); m != j.end() && m->is_string()) out.model = m->get<std::string>();
  std::vector<std::pair<int64_t, ChatChoice>> indexed;
  for (size_t i = 0; i < choices->size(); ++i) {
    const json& c = (*choices)[i];
    if (!c.is_object()) return ParseError("choices[" + std::to_string(i) + "] is not an object");
    auto msg = c.find("message");
    if (msg == c.end() || !msg->is_object()) {
      return ParseError("choices[" + std::to_string(i) + "] has no message");
    }
    ChatChoice choice;
    auto content = msg->find("content");
    if (content != msg->end()) {
      if (content->is_string()) {
        choice.content = content->get<std::string>();
      } else if (!content->is_null()) {
        return ParseError("choices[" + std::to_string(i) + "].message.content is not a string");
      }
    }
    if (auto fr = c.find("finish_reason"); fr != c.end() && fr->is_string()) {
      choice.finish_reason = fr->get<std::string>();
    }
    int64_t index = static_cast<int64_t>(i);
    if (auto ix = c.find("index"); ix != c.end() && ix->is_number_integer()) index = ix->get<int64_t>();
    indexed.emplace_back(index, std::move(choice));
  }
  std::stable_sort(indexed.begin(), indexed.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [index, choice] : indexed) out.choices.push_back(std::move(choice));
  if (auto u = j.find("usage"); u != j.end() && u->is_object()) {
    Usage usage;
    usage.prompt_tokens = IntField(*u, "prompt_tokens");
    usage.completion_tokens = IntField(*u, "completion_tokens");
    if (auto d = u->find("prompt_tokens_details"); d != u->end() && d->is_object()) {
      usage.cached_prompt_tokens = IntField(*d, "cached_tokens");
    }
    out.usage = usage;
  }
  return out;
}

ParsedError ParseErrorBody(std::string_view body) {
  ParsedError out;
  if (!CheckJsonNesting(body, "error body").ok()) return out;
  json j = json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return out;
  auto e = j.find("error");
  if (e == j.end()) return out;
  if (e->is_string()) {  // some servers send {"error": "text"}
    out.message = e->get<std::string>();
    return out;
  }
  if (!e->is_object()) return out;
  auto str = [&](const char* key) {
    auto it = e->find(key);
    return (it != e->end() && it->is_string()) ? it->get<std::string>() : std::string();
  };
  out.message = str("message");
  out.type = str("type");
  out.code = str("code");
  return out;
}

}  // namespace bn::llm
