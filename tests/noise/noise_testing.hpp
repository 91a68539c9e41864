// Synthetic frequency data and checks shared by the noise tests.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "armtrack/noise/allan.hpp"

namespace armtrack::noise::synth {

/// `mean` + white FM of σ `white` + random-walk FM with steps of σ `walk`, seeded (each sample
/// draws the walk step first, then the white term).
inline std::vector<double> white_and_walk_fm(std::size_t n, double mean, double white, double walk,
                                             unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> y(n);
  double w = 0.0;
  for (double& v : y) {
    w += walk * g(rng);
    v = mean + white * g(rng) + w;
  }
  return y;
}

/// analyse() of frequency data `y` on the whole `all` set (the cost model picks the FFT formulations)
/// against analyse() on `few` of its factors plus the last one (the direct sums):
/// the same n and σ (within 1e-9) at each of those factors, and where α is identified there
/// (≥ 8 m-averages, not inherited from a different previous factor) the same α and upper bound.
inline void expect_all_set_matches_direct(const std::vector<double>& y, const AllanOptions& opt,
                                          std::vector<std::size_t> few) {
  const auto factors = all_factors(max_averaging_factor(opt.dev, y.size()));
  const auto many = analyse(y, opt, factors);
  ASSERT_EQ(many.size(), factors.size());
  few.push_back(factors.back());
  const auto direct = analyse(y, opt, few);
  ASSERT_EQ(direct.size(), few.size());
  for (const auto& p : direct) {
    SCOPED_TRACE(std::string(dev_name(opt.dev)) + " m=" + std::to_string(p.m));
    const auto& q = many[p.m - 1];
    ASSERT_EQ(q.m, p.m);
    EXPECT_EQ(q.n, p.n);
    EXPECT_NEAR(q.dev / p.dev, 1.0, 1e-9);
    if (y.size() / p.m >= 8) {
      EXPECT_EQ(q.alpha, p.alpha);
      EXPECT_NEAR(q.dev_hi / p.dev_hi, 1.0, 1e-9);
    }
  }
}

}  // namespace armtrack::noise::synth
