// Synthetic frequency record shared by the Allan benchmarks (bench_allan_sets, bench_allan_cost):
// white FM + random-walk FM + white PM (as differences of a white phase), seed 2026.
#pragma once

#include <random>
#include <vector>

namespace armtrack::bench {

inline std::vector<double> mixed_noise(std::size_t n) {
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> y(n);
  double walk = 0.0;
  double w_prev = g(rng);
  for (std::size_t i = 0; i < n; ++i) {
    walk += 2e-3 * g(rng);
    const double w = g(rng);
    y[i] = g(rng) + walk + 0.3 * (w - w_prev);
    w_prev = w;
  }
  return y;
}

}  // namespace armtrack::bench
