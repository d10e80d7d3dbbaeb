// InstructNav replies: the DCoN dict (every parser option), the intuition direction, the Python string list.
#include <cstdint>
#include <string>

#include "src/llm/prompts.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string reply(bn::fuzz::Bytes(data, size));
  for (bool strip : {true, false}) {
    for (bool tolerant : {false, true}) {
      bn::llm::DconParseOptions o;
      o.strip_spaces = strip;
      o.tolerant = tolerant;
      auto answer = bn::llm::ParseDconAnswer(reply, o);
      if (answer.ok()) bn::llm::AppendTrajectorySummary("Explore-sofa", *answer);
    }
  }
  for (bool tolerant : {false, true}) {
    bn::llm::IntuitionParseOptions o;
    o.tolerant = tolerant;
    (void)bn::llm::ParseIntuitionAnswer(reply, o);
  }
  (void)bn::llm::ParsePythonStringList(reply);
  long long v = 0;
  bn::llm::ParsePythonInt(reply, &v);
  return 0;
}
