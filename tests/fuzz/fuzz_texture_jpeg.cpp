// The image path: texture bytes from a scene file (PNG/JPEG header sniffed, then decoded), then the decoded
// image through InstructNav's panorama, JPEG encoding and data URL, whose base64 must decode to the JPEG.
#include <cstdint>
#include <string>

#include "src/llm/chat.h"
#include "src/scene/texture_decode.h"
#include "src/sim/instructnav_panorama.h"
#include "tests/common/base64_decode.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = bn::fuzz::Bytes(data, size);
  bn::SniffImageSize(bytes);
  bn::Texture texture;
  if (!bn::DecodeTextureBytes(bytes, &texture, 128 * 128)) return 0;
  bn::PanoramaLayout layout{texture.width, texture.height};
  std::array<const uint8_t*, bn::kPanoramaViews> views{};
  for (auto& v : views) v = texture.rgb.data();
  auto url = bn::PanoramaDataUrl(layout, views, 90);
  if (!url.ok()) return 0;
  const std::string prefix = "data:image/jpeg;base64,";
  if (url->compare(0, prefix.size(), prefix) != 0) std::abort();
  const std::string jpeg = bn::testing::Base64Decode(url->substr(prefix.size()));
  if (bn::llm::JpegDataUrl(jpeg) != *url) std::abort();
  return 0;
}
