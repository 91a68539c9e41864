// The Allan cost model (noise/allan_cost_model.hpp): which formulation it picks per τ set and
// record length, and that every choice gives the direct sums' results — sparse log-spaced sets
// to N/3 through the FFT formulations with direct end products, and mdev/tdev on random-walk FM
// (the double-double residual sums) against the long double reference.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/noise/allan.hpp"
#include "armtrack/noise/allan_cost_model.hpp"
#include "armtrack/noise/fast_oadev.hpp"
#include "noise_testing.hpp"

namespace {
using namespace armtrack::noise;

TEST(AllanCostModel, DirectForShortSetsFftForDenseOnes) {
  for (std::size_t n : {10'001UL, 100'001UL, 1'000'001UL}) {
    SCOPED_TRACE("N=" + std::to_string(n));
    for (DevType dev : {DevType::oadev, DevType::mdev, DevType::ohdev, DevType::totdev}) {
      EXPECT_FALSE(cost::prefer_fft(dev, n, octave_factors(n / 4), 2));
      EXPECT_FALSE(cost::prefer_fft(dev, n, decade_factors(n / 4), 2));
      EXPECT_TRUE(cost::prefer_fft(dev, n, all_factors(n / 4), 2));
    }
    // No FFT formulation for the non-overlapping types.
    EXPECT_FALSE(cost::prefer_fft(DevType::adev, n, all_factors(n / 5), 2));
    EXPECT_FALSE(cost::prefer_fft(DevType::hdev, n, all_factors(n / 5), 2));
  }
}

TEST(AllanCostModel, EndProductsTableOnlyWhereDense) {
  const std::size_t n = 1'000'001;
  // The `all` set: the whole table (the same arithmetic as before the cost model).
  const auto all = all_factors(n / 4);
  EXPECT_EQ(cost::plan_end_products(all, 1, 1, n).table, all.size());
  // 252 log-spaced factors to N/3: direct dots at (at least) the long factors.
  const auto sparse = log_factors(1, n / 3, 400);
  EXPECT_LT(cost::plan_end_products(sparse, 1, 1, n).table, sparse.size());
  // An empty set costs nothing.
  EXPECT_EQ(cost::plan_end_products({}, 1, 1, n).cost, 0.0);
}

// Sparse log-spaced factors to N/3 through the FFT formulations (direct end products at the
// requested factors only) against the direct sums, factor by factor.
TEST(AllanCostModel, SparseFactorsThroughFftMatchDirect) {
  for (double walk : {0.0, 0.003}) {
    SCOPED_TRACE("walk=" + std::to_string(walk));
    const auto y = synth::white_and_walk_fm(60'000, 0.2, 1.0, walk, 31);
    const auto x = freq_to_phase(y, 1.0);
    auto factors = log_factors(1, y.size() / 3, 150);
    factors.push_back(factors[3]);  // a duplicate and an invalid factor are tolerated
    factors.push_back(y.size());
    const auto ov = oavar_all_fft(x, 1.0, factors);
    const auto th = third_difference_sums(x, factors);
    std::size_t fast = 0;
    for (std::size_t k = 0; k < factors.size(); ++k) {
      const std::size_t m = factors[k];
      if (ov[k]) {
        ++fast;
        const Variance d = variance(DevType::oadev, x, m, 1.0);
        EXPECT_EQ(ov[k]->n, d.n);
        EXPECT_NEAR(ov[k]->var / d.var, 1.0, 1e-9) << "oadev m=" << m;
      }
      if (th[k]) {
        const Variance d = variance(DevType::ohdev, x, m, 1.0);
        const double tau = static_cast<double>(m);
        EXPECT_NEAR(*th[k] / (6.0 * tau * tau * static_cast<double>(d.n)) / d.var, 1.0, 1e-9)
            << "ohdev m=" << m;
      }
    }
    EXPECT_FALSE(ov.back());
    EXPECT_FALSE(th.back());
    EXPECT_GT(fast, 30u);
  }
}

// analyse() on a log-spaced set to N/3 (whatever the cost model picks) equals the per-factor
// reference variance() at every factor, every type; on random-walk FM the mdev/tdev sums need
// more than double residuals.
TEST(AllanCostModel, AnalyseLogSetMatchesReference) {
  const auto y = synth::white_and_walk_fm(50'000, 0.5, 1.0, 0.004, 32);
  const auto x = freq_to_phase(y, 0.1);
  const auto factors = log_factors(1, y.size() / 3, 120);
  for (DevType dev : {DevType::oadev, DevType::mdev, DevType::ohdev, DevType::hdev, DevType::tdev,
                      DevType::totdev}) {
    SCOPED_TRACE(dev_name(dev));
    AllanOptions opt;
    opt.dev = dev;
    opt.rate_hz = 10.0;
    const auto pts = analyse(y, opt, factors);
    ASSERT_FALSE(pts.empty());
    for (const auto& p : pts) {
      Variance ref = variance(dev, x, p.m, 0.1);
      ASSERT_GT(ref.n, 0u);
      EXPECT_EQ(p.n, ref.n) << "m=" << p.m;
      if (dev == DevType::totdev) continue;  // bias-corrected: compared in test_fast_totdev
      EXPECT_NEAR(p.dev / std::sqrt(ref.var), 1.0, 1e-9) << "m=" << p.m;
    }
  }
}

}  // namespace
