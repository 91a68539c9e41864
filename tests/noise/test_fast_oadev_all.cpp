// The all-factor OADEV and third-difference sums (fast_oadev.cpp: block cross-correlations for the
// end products) against the direct sums at every factor of the `all` set, on white FM with a
// frequency offset and on random-walk FM (where the precision guard must leave short factors to the
// direct sum).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "armtrack/noise/allan.hpp"
#include "armtrack/noise/fast_oadev.hpp"
#include "noise_testing.hpp"

namespace {
using namespace armtrack::noise;

std::size_t expect_all_factors_match(std::size_t n, double walk, unsigned seed) {
  const auto y = synth::white_and_walk_fm(n, 0.3, 1.0, walk, seed);
  const auto x = freq_to_phase(y, 0.5);
  const auto factors = all_factors(x.size() / 2);  // beyond oadev's stop ratio, to 2m ≥ N
  const auto fast = oavar_all_fft(x, 0.5, factors);
  std::size_t left = 0;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    if (!fast[k]) {
      ++left;
      continue;
    }
    const Variance d = variance(DevType::oadev, x, factors[k], 0.5);
    EXPECT_EQ(fast[k]->n, d.n) << "m=" << factors[k];
    EXPECT_NEAR(fast[k]->var / d.var, 1.0, 1e-9) << "m=" << factors[k];
  }
  return left;
}

TEST(FastOadevAll, MatchesDirectAtEveryFactor) {
  for (std::size_t n : {3, 9, 100, 4000, 30000}) {
    SCOPED_TRACE("N=" + std::to_string(n));
    const std::size_t left = expect_all_factors_match(n, 0.0, 21);
    // Only factors with 2m ≥ N (at most one here) and a few precision fallbacks.
    EXPECT_LE(left, 1 + n / 1000);
  }
}

TEST(FastOadevAll, ThirdDifferenceSumsMatchOhdevAtEveryFactor) {
  for (double walk : {0.0, 0.01}) {
    const auto y = synth::white_and_walk_fm(30000, 0.3, 1.0, walk, 24);
    const auto x = freq_to_phase(y, 1.0);
    const auto factors = all_factors(x.size() / 3);
    const auto sums = third_difference_sums(x, factors);
    std::size_t left = 0;
    for (std::size_t k = 0; k < factors.size(); ++k) {
      if (!sums[k]) {
        ++left;
        continue;
      }
      const Variance d = variance(DevType::ohdev, x, factors[k], 1.0);
      const double tau = static_cast<double>(factors[k]);
      EXPECT_NEAR(*sums[k] / (6.0 * tau * tau * static_cast<double>(d.n)) / d.var, 1.0, 1e-9)
          << "walk=" << walk << " m=" << factors[k];
    }
    if (walk > 0.0) {
      EXPECT_GT(left, 10u);
    } else {
      EXPECT_LE(left, 31u);
    }
  }
}

TEST(FastOadevAll, RandomWalkFmLeavesShortFactorsToTheDirectSum) {
  EXPECT_GT(expect_all_factors_match(30000, 0.01, 22), 10u);
}

// analyse() takes the FFT formulations (oadev, ohdev, mdev, tdev, totdev) where the cost model
// finds them cheaper (dense sets); its results must equal those of the direct sums (a few
// factors) at every shared factor.
TEST(FastOadevAll, AnalyseManyFactorsEqualsDirect) {
  const auto y = synth::white_and_walk_fm(20000, 0.0, 1.0, 0.003, 23);
  for (DevType dev :
       {DevType::oadev, DevType::ohdev, DevType::mdev, DevType::tdev, DevType::totdev}) {
    AllanOptions opt;
    opt.dev = dev;
    synth::expect_all_set_matches_direct(y, opt, {1, 2, 7, 64, 333, 1000, 2222});
  }
}

}  // namespace
