// The serve-llm request handler (POST /v1/chat/completions): the input is header lines ("Name: value"), a
// blank line, then the body; without a blank line it is all body. Latency and hang faults are capped at 0 ms.
#include <cstdint>
#include <string>

#include "src/llm/chat.h"
#include "src/llm/server.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static bn::llm::ChatCompletionsHandler* handler = [] {
    bn::llm::LlmServerOptions o;
    o.cooccurrence_path = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";
    o.hang_max_ms = 0;
    o.prompt_cache_min_tokens = 8;
    o.markdown_rate = 0.3;
    auto h = bn::llm::ChatCompletionsHandler::Create(o);
    if (!h.ok()) std::abort();
    return h->release();
  }();
  const std::string_view in = bn::fuzz::Bytes(data, size);
  bn::llm::ChatHttpRequest request;
  const size_t blank = in.find("\n\n");
  std::string_view head = blank == std::string_view::npos ? std::string_view() : in.substr(0, blank);
  request.body = std::string(blank == std::string_view::npos ? in : in.substr(blank + 2));
  while (!head.empty()) {
    const size_t eol = head.find('\n');
    const std::string_view line = head.substr(0, eol);
    const size_t colon = line.find(':');
    if (colon != std::string_view::npos) {
      std::string_view value = line.substr(colon + 1);
      while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
      request.headers.emplace_back(std::string(line.substr(0, colon)), std::string(value));
    }
    if (eol == std::string_view::npos) break;
    head = head.substr(eol + 1);
  }
  const bn::llm::ChatHttpResponse response = handler->Handle(request);
  if (response.status == 200) {
    auto parsed = bn::llm::ParseChatCompletionBody(response.body);
    if (!parsed.ok()) std::abort();  // the server must answer what the client reads
  }
  return 0;
}
