// TOTDEV at many averaging factors in O(N log N + number of factors) via three FFT products.
// See docs/noise-and-calibration.md, 'Exactness' (how the fast paths work).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "armtrack/noise/allan.hpp"

namespace armtrack::noise {

/// The FFT part only: nullopt where the factor must be summed directly (precision, or 2m > N − 1).
std::vector<std::optional<Variance>> totvar_many_fft(std::span<const double> phase, double tau0,
                                                     std::span<const std::size_t> factors);

}  // namespace armtrack::noise
