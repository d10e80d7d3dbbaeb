#include "src/core/rng.h"

namespace bn {

std::array<uint32_t, 4> Philox4x32(std::array<uint32_t, 4> c, std::array<uint32_t, 2> k) {
  constexpr uint32_t kMul0 = 0xD2511F53u, kMul1 = 0xCD9E8D57u;
  constexpr uint32_t kWeyl0 = 0x9E3779B9u, kWeyl1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const uint64_t p0 = static_cast<uint64_t>(kMul0) * c[0];
    const uint64_t p1 = static_cast<uint64_t>(kMul1) * c[2];
    c = {static_cast<uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<uint32_t>(p1),
         static_cast<uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<uint32_t>(p0)};
    k[0] += kWeyl0;
    k[1] += kWeyl1;
  }
  return c;
}

uint32_t CounterRng::NextU32() {
  if (used_ == 4) {
    buffer_ = Philox4x32({block_++, step_, static_cast<uint32_t>(stream_), static_cast<uint32_t>(stream_ >> 32)}, key_);
    used_ = 0;
  }
  return buffer_[used_++];
}

uint32_t CounterRng::UniformInt(uint32_t n) {
  const uint32_t limit = UINT32_MAX - UINT32_MAX % n;
  uint32_t x;
  do {
    x = NextU32();
  } while (x >= limit);
  return x % n;
}

}  // namespace bn
