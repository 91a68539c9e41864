#include "armtrack/noise/allan_cost_model.hpp"

#include <algorithm>
#include <cmath>
#include <vector>


namespace armtrack::noise::cost {
namespace {

// Unit costs, CPU ns (bench/README.md, "Allan cost model": how they were measured).
constexpr double kDirectTerm = 0.85;  // one term of a squared-difference sum (4 accumulators)
constexpr double kDotTerm = 0.32;     // one term of a lagged product
constexpr double kLinear = 1.0;       // per point of an O(N) preparation pass or buffer fill
constexpr double kFftPoint = 0.45;    // per L·log2(L) of one real FFT execution of length L
// Planning one set of forward and inverse transforms of length L (FFTW_ESTIMATE computes the
// twiddle factors anew for each size: several executions' worth), per point.
constexpr double kPlanPoint = 70.0;

double real_fft(std::size_t L) {
  const double l = static_cast<double>(L);
  return kFftPoint * l * std::log2(std::max(l, 2.0)) + kLinear * l;
}

double plans(std::size_t L) { return kPlanPoint * static_cast<double>(L); }

double dot(std::size_t len) { return kDotTerm * static_cast<double>(len); }

}  // namespace

EndPlan plan_end_products(std::span<const std::size_t> ms, std::size_t c, std::size_t d,
                          std::size_t n) {
  const std::size_t K = ms.size();
  EndPlan best;
  if (K == 0) return best;
  // Direct dots for factors [k, K): suffix sums.
  std::vector<double> direct_from(K + 1, 0.0);
  for (std::size_t k = K; k-- > 0;) direct_from[k] = direct_from[k + 1] + dot(c * ms[k]);
  // The table's remainders (terms past the last whole block, ≤ a quarter of c·m) for the first
  // k factors, with the block ends of an uncapped table: prefix sums.
  std::vector<std::size_t> ends;
  for (std::size_t a = 0; a < c * ms.back();) ends.push_back(a = next_block_end(a, c * ms.back()));
  std::vector<double> rem_upto(K + 1, 0.0);
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t cm = c * ms[k];
    const auto it = std::upper_bound(ends.begin(), ends.end(), cm);
    const std::size_t last = it == ends.begin() ? 0 : *(it - 1);
    rem_upto[k + 1] = rem_upto[k] + dot(cm - last);
  }
  // The table's blocks when it ends at factor M = ms[t − 1]: FFT cross-correlations (or direct
  // products for short blocks) plus one accumulation per block and factor.
  auto table_blocks = [&](std::size_t t) {
    const std::size_t M = ms[t - 1];
    const std::size_t jmax = c * M;
    double s = 0.0;
    for (std::size_t a = 0; a < jmax;) {
      const std::size_t b = next_block_end(a, jmax);
      const std::size_t m_lo = (b + c - 1) / c;
      const auto lo = static_cast<std::size_t>(
          std::lower_bound(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(t), m_lo) -
          ms.begin());
      if (lo < t) {
        const std::size_t len = b - a;
        const auto count = static_cast<double>(t - lo);
        if (len <= kDirectBlock) {
          s += count * dot(len);
        } else {
          const std::size_t lag_lo = d * ms[lo];
          const std::size_t vend = std::min(n, b + d * M);
          const std::size_t vlen = vend > a + lag_lo ? vend - (a + lag_lo) : 0;
          // The transform length before rounding up to a fast size (a few % at most).
          const std::size_t L = std::max(len, vlen) + d * M - lag_lo + 1;
          s += plans(L) + 3.0 * real_fft(L) + kLinear * static_cast<double>(len + vlen) +
               count * kLinear;
        }
      }
      a = b;
    }
    return s;
  };
  best = {0, direct_from[0]};
  // Candidate table ends: every factor 2 % past the previous candidate, and the last.
  std::size_t last_m = 0;
  for (std::size_t t = 1; t <= K; ++t) {
    if (t < K && static_cast<double>(ms[t - 1]) < 1.02 * static_cast<double>(last_m)) continue;
    last_m = ms[t - 1];
    const double c_t = table_blocks(t) + rem_upto[t] + direct_from[t];
    if (c_t < best.cost) best = {t, c_t};
  }
  return best;
}

double fft_path(DevType dev, std::size_t n, std::span<const std::size_t> ms) {
  if (ms.empty()) return 0.0;
  const std::size_t mmax = ms.back();
  const auto N = static_cast<double>(n);
  switch (dev) {
    case DevType::oadev: {
      // Line removal, squares, reversal; one autocorrelation to lag 2·mmax; heads and tails.
      const std::size_t L = n + 2 * mmax + 1;
      return 4.0 * kLinear * N + plans(L) + 2.0 * real_fft(L) +
             2.0 * plan_end_products(ms, 1, 1, n).cost;
    }
    case DevType::ohdev:
    case DevType::mdev:
    case DevType::tdev: {
      // Autocorrelation to lag 3·mmax; six end products, heads and tails on two threads.
      const std::size_t L = n + 3 * mmax + 1;
      const double ends = plan_end_products(ms, 1, 1, n).cost +
                          plan_end_products(ms, 2, 1, n).cost +
                          plan_end_products(ms, 1, 2, n).cost;
      return 4.0 * kLinear * N + plans(L) + 2.0 * real_fft(L) + ends;
    }
    case DevType::totdev: {
      // Two forward and three inverse transforms of length 2N.
      const std::size_t L = 2 * n;
      return 3.0 * kLinear * N + plans(L) + 5.0 * real_fft(L);
    }
    default:
      return 0.0;
  }
}

double direct_path(DevType dev, std::size_t n, std::span<const std::size_t> ms,
                   unsigned threads) {
  if (ms.empty()) return 0.0;
  double terms = 0.0;
  for (std::size_t m : ms) terms += static_cast<double>(number_of_terms(dev, n, m));
  const auto workers = static_cast<double>(std::clamp<std::size_t>(threads, 1, ms.size()));
  return kDirectTerm * terms / workers;
}

bool prefer_fft(DevType dev, std::size_t n, std::span<const std::size_t> factors,
                unsigned threads) {
  if (dev != DevType::oadev && dev != DevType::ohdev && dev != DevType::mdev &&
      dev != DevType::tdev && dev != DevType::totdev)
    return false;
  // The factors the FFT formulation can take (ascending, distinct).
  const std::size_t order = dev == DevType::oadev || dev == DevType::totdev ? 2 : 3;
  std::vector<std::size_t> ms;
  for (std::size_t m : factors)
    if (m > 0 && order * m < n) ms.push_back(m);
  std::sort(ms.begin(), ms.end());
  ms.erase(std::unique(ms.begin(), ms.end()), ms.end());
  if (ms.empty()) return false;
  return fft_path(dev, n, ms) < direct_path(dev, n, ms, threads);
}

}  // namespace armtrack::noise::cost
