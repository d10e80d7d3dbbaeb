// SHF/LFG cluster-vote replies, parsed strictly (the code) and tolerantly, and counted over clusters.
#include <cstdint>
#include <string>
#include <vector>

#include "src/llm/prompts.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string reply(bn::fuzz::Bytes(data, size));
  for (bool tolerant : {false, true}) {
    bn::llm::ShfParseOptions o;
    o.tolerant = tolerant;
    bn::llm::ParseShfAnswer(reply, o);
    bn::llm::CountShfVotes({reply, reply}, 5, o);
  }
  return 0;
}
