#include "armtrack/train/sparc.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

namespace armtrack::train {
namespace {

using Complex = std::complex<double>;

/// In-place iterative radix-2 forward FFT (X_k = Σ x_m e^{−2πikm/N}); N a power of two. Own
/// code rather than FFTW: no planner (and its lock) in the live thread, and the same result on
/// every run.
void fft(std::vector<Complex>& x) {
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit-reversal permutation
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  std::vector<Complex> w(n / 2);  // twiddles of the largest stage; smaller stages stride them
  for (std::size_t k = 0; k < n / 2; ++k) {
    const double a = -2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    w[k] = Complex(std::cos(a), std::sin(a));
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    const std::size_t stride = n / len;
    for (std::size_t i = 0; i < n; i += len) {
      for (std::size_t k = 0; k < half; ++k) {
        const Complex t = w[k * stride] * x[i + k + half];
        x[i + k + half] = x[i + k] - t;
        x[i + k] += t;
      }
    }
  }
}

}  // namespace

double sparc(std::span<const double> speed, double rate_hz, const SparcParams& params) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = speed.size();
  if (n < 2 || !(rate_hz > 0.0)) return kNaN;
  std::size_t base = 1;
  while (base < n) base <<= 1;
  const std::size_t nfft = base << params.pad_level;
  std::vector<Complex> x(nfft, Complex(0.0, 0.0));
  for (std::size_t i = 0; i < n; ++i) x[i] = Complex(speed[i], 0.0);
  fft(x);
  const double dc = std::abs(x[0]);
  if (!(dc > 0.0)) return kNaN;
  const double df = rate_hz / static_cast<double>(nfft);
  // Bins with f ≤ f_c, then the adaptive cut-off: the last of them at or above the threshold.
  std::size_t last_in_band = 0;
  while (last_in_band + 1 < nfft / 2 &&
         static_cast<double>(last_in_band + 1) * df <= params.max_cutoff_hz)
    ++last_in_band;
  std::vector<double> mag(last_in_band + 1);
  std::size_t cut = 0;
  for (std::size_t k = 0; k <= last_in_band; ++k) {
    mag[k] = std::abs(x[k]) / dc;
    if (mag[k] >= params.amplitude_threshold) cut = k;
  }
  if (cut == 0) return 0.0;
  // Arc length with the frequency axis normalised to the selected band: Δf / (f_cut − f_0).
  const double dfn = 1.0 / static_cast<double>(cut);
  double length = 0.0;
  for (std::size_t k = 1; k <= cut; ++k) {
    const double dm = mag[k] - mag[k - 1];
    length += std::sqrt(dfn * dfn + dm * dm);
  }
  return -length;
}

}  // namespace armtrack::train
