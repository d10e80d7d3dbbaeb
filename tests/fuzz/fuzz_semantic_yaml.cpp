// YAML node-name maps ({pattern, category, region, ignore_case} entries), matched against a few node names.
#include <cstdint>

#include "src/scene/semantic_formats.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto rules = bn::ParseSemanticMapYamlText(std::string(bn::fuzz::Bytes(data, size)), "fuzz.semantics.yaml");
  if (!rules.ok()) return 0;
  // Short names: a pattern that backtracks exponentially is slow on long ones, which is the map author's choice.
  for (const char* name : {"Chair_01", "sofa", "", "Table leg (3)"}) {
    bn::FirstMatchingRule(*rules, name);
  }
  return 0;
}
