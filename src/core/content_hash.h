#pragma once
// A fast 128-bit content hash for cache keys (not cryptographic): two 64-bit multiply-rotate lanes over
// 8-byte words with a murmur3 finaliser. The same bytes give the same key on every machine (little-endian).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace bn {

class ContentHash {
 public:
  void Update(const void* data, size_t bytes);
  void Update(std::string_view text) { Update(text.data(), text.size()); }
  template <class T>
  void UpdateValue(const T& value) {
    Update(&value, sizeof(T));
  }
  // 32 lowercase hex digits. Does not change the state (more bytes may follow).
  std::string Hex() const;

 private:
  uint64_t a_ = 0x9e3779b97f4a7c15ull, b_ = 0xc2b2ae3d27d4eb4full;
  uint64_t length_ = 0;
  uint8_t tail_[8] = {};
  size_t tail_size_ = 0;
  void Mix(uint64_t word);
};

}  // namespace bn
