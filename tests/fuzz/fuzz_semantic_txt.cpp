// HM3D <id>.semantic.txt (instance id, colour, category, region per line).
#include <cstdint>

#include "src/scene/semantic_formats.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)bn::ParseHm3dSemanticText(std::string(bn::fuzz::Bytes(data, size)), "fuzz.semantic.txt");
  return 0;
}
