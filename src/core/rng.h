#pragma once
// Counter-based random numbers (Philox4x32-10). A stream is keyed by (seed, episode key, step),
// so a draw never depends on thread count, batch size or the order episodes run in.
#include <array>
#include <cstdint>
#include <string_view>

namespace bn {

// Stable 64-bit FNV-1a hash, used to turn "scene_id/episode_id" into an episode key.
constexpr uint64_t HashString(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (char c : s) {
    h ^= static_cast<uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// One Philox4x32-10 block: 4 random words for a 128-bit counter under a 64-bit key.
std::array<uint32_t, 4> Philox4x32(std::array<uint32_t, 4> counter, std::array<uint32_t, 2> key);

class CounterRng {
 public:
  // seed: the run's seed; stream: the episode key; step: the step (or any second counter).
  CounterRng(uint64_t seed, uint64_t stream, uint64_t step)
      : key_{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32)},
        stream_(stream),
        step_(static_cast<uint32_t>(step)) {}

  uint32_t NextU32();
  uint64_t NextU64() { return (static_cast<uint64_t>(NextU32()) << 32) | NextU32(); }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0, without modulo bias.
  uint32_t UniformInt(uint32_t n);

 private:
  std::array<uint32_t, 2> key_;
  uint64_t stream_;
  uint32_t step_;
  uint32_t block_ = 0;  // which 4-word block of this (stream, step) comes next
  std::array<uint32_t, 4> buffer_{};
  int used_ = 4;  // words of buffer_ already handed out
};

}  // namespace bn
