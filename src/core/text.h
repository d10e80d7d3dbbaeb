#pragma once
// Small string helpers shared by file-name checks (extensions, case-insensitive names) and by the places text
// must be valid UTF-8 (JSON output, config strings).
#include <cctype>
#include <cstddef>
#include <string>
#include <string_view>

namespace bn {

inline std::string AsciiLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Decodes the UTF-8 sequence starting at s[*i] into *code_point and advances *i past it. Returns false (and
// leaves *i) on a malformed sequence: a stray continuation byte, a truncated sequence, an overlong encoding, a
// surrogate or a code point above U+10FFFF.
inline bool DecodeUtf8(std::string_view s, size_t* i, unsigned* code_point) {
  const unsigned char c = static_cast<unsigned char>(s[*i]);
  if (c < 0x80) {
    *code_point = c;
    ++*i;
    return true;
  }
  const size_t len = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
  if (len == 0 || *i + len > s.size()) return false;
  unsigned cp = c & (0xffu >> (len + 1));
  for (size_t k = 1; k < len; ++k) {
    const unsigned char cc = static_cast<unsigned char>(s[*i + k]);
    if ((cc >> 6) != 0x2) return false;
    cp = (cp << 6) | (cc & 0x3fu);
  }
  const unsigned min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
  if (cp < min_cp || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
  *code_point = cp;
  *i += len;
  return true;
}

// The byte offset of the first malformed UTF-8 sequence in s, or npos when s is valid UTF-8.
inline size_t FirstInvalidUtf8(std::string_view s) {
  unsigned cp;
  for (size_t i = 0; i < s.size();) {
    if (!DecodeUtf8(s, &i, &cp)) return i;
  }
  return std::string_view::npos;
}

}  // namespace bn
