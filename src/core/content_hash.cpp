#include "src/core/content_hash.h"

#include <cstring>

namespace bn {

namespace {

uint64_t Rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

uint64_t Fmix(uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ull;
  k ^= k >> 33;
  return k;
}

}  // namespace

void ContentHash::Mix(uint64_t word) {
  a_ = Rotl(a_ ^ (word * 0x87c37b91114253d5ull), 31) * 0x4cf5ad432745937full + 0x52dce729;
  b_ = Rotl(b_ + (word * 0x4cf5ad432745937full), 29) * 0x87c37b91114253d5ull ^ a_;
}

void ContentHash::Update(const void* data, size_t bytes) {
  if (bytes == 0) return;  // data may be null then (an empty vector's data()), and memcpy must not see it
  const auto* p = static_cast<const uint8_t*>(data);
  length_ += bytes;
  while (bytes > 0 && tail_size_ > 0) {
    tail_[tail_size_++] = *p++;
    --bytes;
    if (tail_size_ == 8) {
      uint64_t w;
      std::memcpy(&w, tail_, 8);
      Mix(w);
      tail_size_ = 0;
    }
  }
  for (; bytes >= 8; bytes -= 8, p += 8) {
    uint64_t w;
    std::memcpy(&w, p, 8);
    Mix(w);
  }
  std::memcpy(tail_, p, bytes);
  tail_size_ = bytes;
}

std::string ContentHash::Hex() const {
  ContentHash h = *this;
  uint64_t w = 0;
  std::memcpy(&w, h.tail_, h.tail_size_);
  h.Mix(w ^ (static_cast<uint64_t>(h.tail_size_) << 56));
  h.Mix(h.length_);
  const uint64_t parts[2] = {Fmix(h.a_ + h.b_), Fmix(h.b_ ^ Rotl(h.a_, 17))};
  static const char* kDigits = "0123456789abcdef";
  std::string out(32, '0');
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 16; ++k) out[i * 16 + k] = kDigits[(parts[i] >> (60 - 4 * k)) & 0xf];
  }
  return out;
}

}  // namespace bn
