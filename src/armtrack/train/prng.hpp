// The engine's own random numbers: SplitMix64 with an explicit integer → double mapping, so target
// placement is the same on every platform and standard library (std::uniform_*_distribution's
// output is implementation-defined).
#pragma once

#include <cstdint>

namespace armtrack::train {

class Prng {
 public:
  explicit Prng(std::uint64_t seed) : state_(seed) {}
  /// Stream of trial `trial` of a session seeded with `seed` (independent of earlier trials).
  static Prng for_trial(std::uint64_t seed, int trial) {
    Prng mix(seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(trial) + 1)));
    return Prng(mix.next());
  }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1): the top 53 bits as a double (exact).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  /// Uniform integer in 0..n-1 (1 ≤ n < 2³¹): multiply-shift of the top 32 bits (exact).
  int below(int n) {
    return static_cast<int>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
  /// +1 or −1 with equal probability.
  double sign() { return (next() >> 63) ? 1.0 : -1.0; }

 private:
  std::uint64_t state_;
};

}  // namespace armtrack::train
