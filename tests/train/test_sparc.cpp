// SPARC against an independent direct-DFT evaluation, its value for a minimum-jerk profile, and
// its ordering (a jerky profile is more negative).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "armtrack/train/sparc.hpp"
#include "min_jerk.hpp"

namespace armtrack::train {
namespace {

using testing::min_jerk_speed;

std::vector<double> min_jerk_profile(double seconds, double rate) {
  std::vector<double> v;
  const int n = static_cast<int>(std::lround(seconds * rate));
  for (int i = 0; i <= n; ++i) v.push_back(min_jerk_speed(static_cast<double>(i) / n));
  return v;
}

/// The paper's algorithm written out with a direct DFT of each bin (reference).
double sparc_reference(const std::vector<double>& v, double rate) {
  std::size_t nfft = 1;
  while (nfft < v.size()) nfft <<= 1;
  nfft <<= 4;
  std::vector<double> mag;
  double dc = 0.0;
  for (double x : v) dc += x;
  for (std::size_t k = 0; static_cast<double>(k) * rate / static_cast<double>(nfft) <= 10.0; ++k) {
    std::complex<double> s = 0.0;
    for (std::size_t m = 0; m < v.size(); ++m)
      s += v[m] * std::polar(1.0, -2.0 * M_PI * static_cast<double>(k * m % nfft) /
                                      static_cast<double>(nfft));
    mag.push_back(std::abs(s) / dc);
  }
  std::size_t last = 0;
  for (std::size_t k = 0; k < mag.size(); ++k)
    if (mag[k] >= 0.05) last = k;
  double len = 0.0;
  for (std::size_t k = 1; k <= last; ++k)
    len += std::hypot(1.0 / static_cast<double>(last), mag[k] - mag[k - 1]);
  return -len;
}

TEST(Sparc, MatchesDirectEvaluation) {
  for (double seconds : {0.6, 1.0, 1.7}) {
    const auto v = min_jerk_profile(seconds, 100.0);
    EXPECT_NEAR(sparc(v, 100.0), sparc_reference(v, 100.0), 1e-9) << seconds;
  }
  // Two overlapping sub-movements (a corrective movement).
  std::vector<double> jerky = min_jerk_profile(1.0, 100.0);
  const auto second = min_jerk_profile(0.6, 100.0);
  jerky.resize(jerky.size() + 30, 0.0);
  for (std::size_t i = 0; i < second.size(); ++i) jerky[70 + i] += 0.6 * second[i];
  EXPECT_NEAR(sparc(jerky, 100.0), sparc_reference(jerky, 100.0), 1e-9);
}

TEST(Sparc, MinimumJerkValueAndInvariance) {
  const double one = sparc(min_jerk_profile(1.0, 100.0), 100.0);
  // A single smooth bump has a spectrum falling monotonically from 1 to the 0.05 threshold over
  // the normalised band: its arc length is just above the straight line's √(1 + 0.95²) = 1.379.
  // The paper's algorithm gives −1.41 for the minimum-jerk profile (docs/training.md).
  EXPECT_LT(one, -std::sqrt(1.0 + 0.95 * 0.95));
  EXPECT_NEAR(one, -1.41, 0.01);
  // Dimensionless: independent of amplitude, and (below f_c) of duration and sample rate.
  auto scaled = min_jerk_profile(1.0, 100.0);
  for (double& x : scaled) x *= 0.37;
  EXPECT_NEAR(sparc(scaled, 100.0), one, 1e-12);
  EXPECT_NEAR(sparc(min_jerk_profile(2.0, 100.0), 100.0), one, 0.02);
  EXPECT_NEAR(sparc(min_jerk_profile(1.0, 96.34), 96.34), one, 0.02);
  // Resting samples around the movement do not change it much.
  auto padded = min_jerk_profile(1.0, 100.0);
  padded.insert(padded.begin(), 40, 0.0);
  padded.insert(padded.end(), 60, 0.0);
  EXPECT_NEAR(sparc(padded, 100.0), one, 0.05);
}

TEST(Sparc, JerkyIsMoreNegative) {
  const double smooth = sparc(min_jerk_profile(1.0, 100.0), 100.0);
  std::vector<double> two = min_jerk_profile(0.5, 100.0);
  const auto b = min_jerk_profile(0.5, 100.0);
  two.insert(two.end(), b.begin(), b.end());  // stop and go
  std::vector<double> tremor = min_jerk_profile(1.0, 100.0);
  for (std::size_t i = 0; i < tremor.size(); ++i)
    tremor[i] *= 1.0 + 0.3 * std::sin(2.0 * M_PI * 6.0 * static_cast<double>(i) / 100.0);
  EXPECT_LT(sparc(two, 100.0), smooth - 0.3);
  EXPECT_LT(sparc(tremor, 100.0), smooth - 0.3);
}

TEST(Sparc, Degenerate) {
  EXPECT_TRUE(std::isnan(sparc(std::vector<double>{}, 100.0)));
  EXPECT_TRUE(std::isnan(sparc(std::vector<double>{1.0}, 100.0)));
  EXPECT_TRUE(std::isnan(sparc(std::vector<double>(50, 0.0), 100.0)));
}

}  // namespace
}  // namespace armtrack::train
