#pragma once
// Texture images from scene files (embedded PNG/JPEG bytes or files beside the scene) decoded to RGB8. The
// size is read from the header first, so an image that claims 60000 x 60000 pixels is refused before the
// decoder allocates for it. OpenCV stays inside the .cpp.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "src/scene/scene_mesh.h"

namespace bn {

// Larger textures are not decoded (the triangle keeps its material colour): 8192 x 8192, four times HM3D's.
constexpr int64_t kMaxTexturePixels = int64_t{8192} * 8192;

struct ImageSize {
  std::string format;  // "png" or "jpeg"
  int64_t width = 0, height = 0;
};
// The size a PNG (IHDR) or JPEG (first SOFn marker) declares, without decoding; nullopt for other formats and
// for a header that is cut short or malformed.
std::optional<ImageSize> SniffImageSize(std::string_view bytes);

// Decodes image bytes (any format OpenCV reads) into RGB8. False when the bytes do not decode, or when the
// size a PNG/JPEG header declares exceeds max_pixels (then nothing is allocated for it).
bool DecodeTextureBytes(std::string_view bytes, Texture* out, int64_t max_pixels = kMaxTexturePixels);

}  // namespace bn
