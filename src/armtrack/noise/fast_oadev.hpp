// Overlapping ADEV at many averaging factors in O(N log N + Σm) via one FFT autocorrelation.
// See docs/noise-and-calibration.md, 'Exactness' (how the fast paths work).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "armtrack/noise/allan.hpp"

namespace armtrack::noise {

struct FastOadevStats {
  std::size_t direct = 0;  ///< factors recomputed directly for precision
};

/// OVAR (not deviation) and number of terms at each factor, from frequency data (rate samples).
/// `progress(k)` is called after each factor. Factors without terms give n = 0. `phase`, when
/// given, is used as the working buffer and holds afterwards the phase of the mean-removed
/// frequency in units of frequency × samples (x[i+1] = x[i] + y[i] − ȳ), N + 1 points — the same
/// phase up to a line and the factor τ0, reusable for noise identification with τ0 = 1.
std::vector<Variance> oavar_many(std::span<const double> freq, double tau0,
                                 std::span<const std::size_t> factors,
                                 const std::function<void(std::size_t)>& progress = {},
                                 FastOadevStats* stats = nullptr,
                                 std::vector<double>* phase = nullptr);

/// OAVAR at many factors of phase data — every factor if need be (the `all` set) — in
/// O(N log N · log M + Σ 0.1·m): the partial lagged products at the record's ends, Σ_{j<m}
/// x_j·x_{j+m}, are assembled from FFT cross-correlations of geometrically growing blocks
/// (ratio 1.25) plus direct sums over at most a fifth of m. nullopt where the factor must be summed
/// directly (the FFT rounding bound is not 10⁻⁹ below the sum, or 2m ≥ N).
std::vector<std::optional<Variance>> oavar_all_fft(std::span<const double> phase, double tau0,
                                                   std::span<const std::size_t> factors);

/// Σ_{i<L} (s_{i+3m} − 3s_{i+2m} + 3s_{i+m} − s_i)², L = N − 3m, at many factors by the same
/// method: the OHVAR sum on phase, the MVAR sum on the phase's prefix sums. nullopt where the
/// factor must be summed directly (rounding bound not 10⁻⁹ below the sum, or 3m ≥ N).
std::vector<std::optional<double>> third_difference_sums(std::span<const double> seq,
                                                         std::span<const std::size_t> factors);

}  // namespace armtrack::noise
