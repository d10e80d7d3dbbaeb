// MP3D .house files (the C and O records semantics read).
#include <cstdint>

#include "src/scene/semantic_formats.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto house = bn::ParseHouseText(std::string(bn::fuzz::Bytes(data, size)), "fuzz.house");
  if (house.ok()) {
    for (const auto& o : house->objects) house->CategoryOf(o);
  }
  return 0;
}
