// The glTF path up to assimp: what LoadScene checks before handing a .glb (header, JSON chunk) or .gltf (text)
// over. The first byte picks the kind.
#include <cstdint>

#include "src/scene/scene_loader.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes = bn::fuzz::Bytes(data + 1, size - 1);
  (void)bn::CheckGltfBytes(bytes, bytes.size(), (data[0] & 1) != 0, "fuzz.glb");
  return 0;
}
