// What an OpenAI-compatible server sends back: a chat completion body and an error body.
#include <cstdint>

#include "src/llm/chat.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view body = bn::fuzz::Bytes(data, size);
  (void)bn::llm::ParseChatCompletionBody(body);
  bn::llm::ParseErrorBody(body);
  return 0;
}
