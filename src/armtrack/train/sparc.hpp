// SPARC movement smoothness (Balasubramanian et al. 2015, J NeuroEng Rehabil 12:112):
// dimensionless, < 0, more negative = less smooth. See docs/training.md, 'SPARC'.
#pragma once

#include <span>

namespace armtrack::train {

struct SparcParams {
  int pad_level = 4;                  ///< FFT length = 2^(ceil(log2 n) + pad_level)
  double max_cutoff_hz = 10.0;        ///< f_c: the spectrum is never read above this
  double amplitude_threshold = 0.05;  ///< adaptive cut-off: last bin ≤ f_c with |V|/V(0) ≥ this
};

/// SPARC of `speed` (≥ 0, uniformly sampled at `rate_hz`). NaN for fewer than 2 samples or an
/// all-zero profile. The magnitude spectrum is normalised by its DC value, which for a
/// non-negative profile is also its maximum (the paper's normalisation).
double sparc(std::span<const double> speed, double rate_hz, const SparcParams& params = {});

}  // namespace armtrack::train
