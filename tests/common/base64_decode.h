#pragma once
// Base64 (RFC 4648, standard alphabet) decoding for tests that look inside data URLs; characters outside the
// alphabet (padding, line breaks) are skipped.
#include <cstdint>
#include <string>

namespace bn::testing {

inline std::string Base64Decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  // Only the bits not yet emitted are kept (at most 12), so the accumulator never overflows on long inputs.
  uint32_t buf = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    buf = ((buf << 6) | static_cast<uint32_t>(v)) & 0x3fffu;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((buf >> bits) & 0xffu));
    }
  }
  return out;
}

}  // namespace bn::testing
