#include "src/scene/texture_decode.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>

namespace bn {

namespace {

uint32_t BigEndian32(std::string_view b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) | (uint32_t(uint8_t(b[at + 2])) << 8) |
         uint32_t(uint8_t(b[at + 3]));
}
uint32_t BigEndian16(std::string_view b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 8) | uint32_t(uint8_t(b[at + 1]));
}

std::optional<ImageSize> SniffPng(std::string_view b) {
  // Signature, then the IHDR chunk: length 13, "IHDR", width, height (big endian).
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") return std::nullopt;
  return ImageSize{"png", BigEndian32(b, 16), BigEndian32(b, 20)};
}

std::optional<ImageSize> SniffJpeg(std::string_view b) {
  size_t at = 2;  // after SOI
  while (at + 4 <= b.size()) {
    if (uint8_t(b[at]) != 0xFF) return std::nullopt;
    const uint8_t marker = uint8_t(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    const uint32_t length = BigEndian16(b, at + 2);
    if (length < 2) return std::nullopt;
    // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC): precision, height, width.
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (at + 9 > b.size()) return std::nullopt;
      return ImageSize{"jpeg", BigEndian16(b, at + 7), BigEndian16(b, at + 5)};
    }
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // EOI or scan data before any frame header
    at += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageSize> SniffImageSize(std::string_view bytes) {
  static const char kPng[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0) return SniffPng(bytes);
  if (bytes.size() >= 3 && uint8_t(bytes[0]) == 0xFF && uint8_t(bytes[1]) == 0xD8 && uint8_t(bytes[2]) == 0xFF) {
    return SniffJpeg(bytes);
  }
  return std::nullopt;
}

bool DecodeTextureBytes(std::string_view bytes, Texture* out, int64_t max_pixels) {
  if (bytes.empty() || bytes.size() > static_cast<size_t>(INT32_MAX)) return false;
  if (const auto size = SniffImageSize(bytes)) {
    // Divided, not multiplied: a PNG header's 32-bit sides multiply past int64.
    if (size->width <= 0 || size->height <= 0 || size->width > max_pixels / size->height) return false;
  }
  try {
    const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    const cv::Mat bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
    if (bgr.empty() || bgr.type() != CV_8UC3 || int64_t{bgr.cols} * bgr.rows > max_pixels) return false;
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    out->width = rgb.cols;
    out->height = rgb.rows;
    out->rgb.resize(static_cast<size_t>(rgb.cols) * rgb.rows * 3);
    for (int y = 0; y < rgb.rows; ++y) {
      std::memcpy(out->rgb.data() + static_cast<size_t>(y) * rgb.cols * 3, rgb.ptr(y),
                  static_cast<size_t>(rgb.cols) * 3);
    }
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace bn
