// Cost model of the Allan-family estimators: per τ set and record length, the direct O(N) sum per
// factor against the FFT formulations (fast_oadev.hpp, fast_totdev.hpp), and for the end products
// of those the block-FFT table against direct dots at the requested factors only. Costs are in
// nanoseconds of one core of the reference machine (unit costs in allan_cost_model.cpp, measured
// as bench/README.md "Allan cost model" describes); only their ratios matter.
#pragma once

#include <cstddef>
#include <span>

#include "armtrack/noise/allan.hpp"

namespace armtrack::noise::cost {

/// End of the block of end-product terms starting at j = a (blocks grow by 1.25; jmax caps the
/// last): the block structure fast_oadev.cpp's table uses, and the model costs.
inline std::size_t next_block_end(std::size_t a, std::size_t jmax) {
  const std::size_t grown = a + a / 4;
  const std::size_t b = grown > a + 1 ? grown : a + 1;
  return b < jmax ? b : jmax;
}

/// Blocks of at most this many terms are multiplied out directly rather than by FFT.
inline constexpr std::size_t kDirectBlock = 32;

/// How to obtain G(m) = Σ_{j<c·m} x_j·x_{j+d·m} over n points at ascending, distinct factors ms:
/// the first `table` factors from the block-FFT table, the rest by direct dots of c·m terms.
struct EndPlan {
  std::size_t table = 0;
  double cost = 0.0;  ///< estimated ns
};
EndPlan plan_end_products(std::span<const std::size_t> ms, std::size_t c, std::size_t d,
                          std::size_t n);

/// Estimated ns of `dev`'s FFT formulation on n phase points at ascending, distinct factors ms
/// (oadev, ohdev, mdev, tdev, totdev; the precision fallbacks not counted).
double fft_path(DevType dev, std::size_t n, std::span<const std::size_t> ms);
/// Estimated ns of the direct sums at the same factors shared over `threads` workers.
double direct_path(DevType dev, std::size_t n, std::span<const std::size_t> ms, unsigned threads);
/// Whether analyse() takes the FFT formulation: it has one (oadev, ohdev, mdev, tdev, totdev) and
/// the model finds it cheaper. `factors` in any order, duplicates allowed.
bool prefer_fft(DevType dev, std::size_t n, std::span<const std::size_t> factors, unsigned threads);

}  // namespace armtrack::noise::cost
