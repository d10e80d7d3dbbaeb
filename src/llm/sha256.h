#pragma once
// SHA-256 (FIPS 180-4), used for the response-cache keys: collisions must be out of the question
// because a hit silently replaces a paid API call.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace bn::llm {

class Sha256 {
 public:
  Sha256();
  void Update(std::string_view data);
  std::array<uint8_t, 32> Finish();
  std::string FinishHex();  // Finish() as 64 lower-case hex digits

 private:
  void Block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;
  uint64_t total_bytes_ = 0;
};

// Lower-case hex digest of `data`.
std::string Sha256Hex(std::string_view data);

}  // namespace bn::llm
