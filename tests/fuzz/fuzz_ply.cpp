// MP3D <id>_semantic.ply meshes (ascii or binary little endian; vertex colours, face object ids).
#include <cstdint>

#include "src/scene/ply_reader.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)bn::ParsePly(std::string(bn::fuzz::Bytes(data, size)), "fuzz_semantic.ply");
  return 0;
}
