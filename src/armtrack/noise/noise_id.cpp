#include "armtrack/noise/noise_id.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace armtrack::noise {
namespace {

// Expected B1 ratio (standard / Allan variance) for phase-noise exponent μ with N frequency
// points (Howe, Beard, Greenhall & Riley, PTTI 2000, Table 3).
double b1_expected(double N, int mu) {
  switch (mu) {
    case 2:
      return N * (N + 1.0) / 6.0;
    case 1:
      return N / 2.0;
    case 0:
      return N * std::log(N) / (2.0 * (N - 1.0) * std::log(2.0));
    case -1:
      return 1.0;
    default:
      return (N * N - 1.0) / (1.5 * N * (N - 1.0));  // μ = −2
  }
}

// μ from a measured B1: tested from the largest μ downwards against the boundaries between
// neighbouring expectations (arithmetic mean for the top pair, geometric means below).
int b1_mu(double b1, double N) {
  for (int mu = 2; mu > -2; --mu) {
    const double hi = b1_expected(N, mu);
    const double lo = b1_expected(N, mu - 1);
    const double boundary = mu == 2 ? 0.5 * (hi + lo) : std::sqrt(hi * lo);
    if (b1 > boundary) return mu;
  }
  return -2;
}

// Non-overlapping m-averages of the frequency, read off the phase in O(N/m). The result lives in
// a per-thread buffer: fresh allocations of this size page-fault on every call, which dominated
// the many-τ IMU analysis.
std::vector<double>& averaged_freq(std::span<const double> phase, std::size_t m, double tau0) {
  thread_local std::vector<double> out;
  const std::size_t count = phase.empty() ? 0 : (phase.size() - 1) / m;
  out.resize(count);
  const double tau = static_cast<double>(m) * tau0;
  for (std::size_t k = 0; k < count; ++k) out[k] = (phase[(k + 1) * m] - phase[k * m]) / tau;
  return out;
}

}  // namespace

double lag1_autocorrelation(std::span<const double> z) {
  const double n = static_cast<double>(z.size());
  // Four independent accumulators per sum (one running sum is bound by the addition latency; the
  // long-record identifications at short τ are most of an analysis of the non-overlapping types).
  const std::size_t len = z.size();
  double sm[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t i = 0;
  for (; i + 4 <= len; i += 4)
    for (std::size_t u = 0; u < 4; ++u) sm[u] += z[i + u];
  for (; i < len; ++i) sm[0] += z[i];
  const double mean = ((sm[0] + sm[1]) + (sm[2] + sm[3])) / n;
  double num[4] = {0.0, 0.0, 0.0, 0.0};
  double den[4] = {0.0, 0.0, 0.0, 0.0};
  i = 0;
  for (; i + 5 <= len; i += 4)  // i + u + 1 < len for every u
    for (std::size_t u = 0; u < 4; ++u) {
      const double a = z[i + u] - mean;
      den[u] += a * a;
      num[u] += a * (z[i + u + 1] - mean);
    }
  for (; i < len; ++i) {
    const double a = z[i] - mean;
    den[0] += a * a;
    if (i + 1 < len) num[0] += a * (z[i + 1] - mean);
  }
  const double d = (den[0] + den[1]) + (den[2] + den[3]);
  if (d == 0.0) return 0.0;
  return ((num[0] + num[1]) + (num[2] + num[3])) / d * (n - 1.0) / n;
}

int acf_noise_exponent(std::span<const double> z_in, int dmax) {
  // The input is read in place; a copy is made only once it has to be differenced.
  thread_local std::vector<double> z;
  std::span<const double> cur = z_in;
  for (int d = 0;; ++d) {
    const double r1 = lag1_autocorrelation(cur);
    const double delta = r1 / (1.0 + r1);
    if (delta < 0.25 || d >= dmax || cur.size() < 3)
      return -static_cast<int>(std::lround(2.0 * delta)) - 2 * d;
    if (d == 0) z.assign(z_in.begin(), z_in.end());
    for (std::size_t i = 0; i + 1 < z.size(); ++i) z[i] = z[i + 1] - z[i];
    z.pop_back();
    cur = z;
  }
}

std::optional<int> identify_noise(std::span<const double> data, DataType type,
                                  std::span<const double> phase, std::size_t m, double tau0,
                                  DevType dev) {
  const int d = difference_order(dev);
  const int alpha_min = d == 2 ? -2 : -4;
  // The analysis points: m-averaged frequencies. Phase data have one point more (the decimated
  // phase); counting the averages for both keeps phase and frequency input of the same record
  // on the same method at every τ.
  const std::size_t n_avg = phase.empty() ? 0 : (phase.size() - 1) / m;
  if (n_avg < kMinIdPoints) return std::nullopt;
  int alpha = 0;
  if (n_avg >= kMinAcfPoints) {
    thread_local std::vector<double> decimated;
    std::span<const double> z;
    if (type == DataType::phase) {
      // Riley & Greenhall: phase data are decimated, not averaged; α = p + 2.
      decimated.clear();
      for (std::size_t i = 0; i < data.size(); i += m) decimated.push_back(data[i]);
      z = decimated;
    } else {
      z = averaged_freq(phase, m, tau0);
    }
    const int p = acf_noise_exponent(z, d);
    alpha = type == DataType::phase ? p + 2 : p;
  } else {
    // Too few points for the autocorrelation: the B1 ratio of the m-averaged frequencies.
    const std::vector<double>& ybar = averaged_freq(phase, m, tau0);
    const double M = static_cast<double>(ybar.size());
    const double mean = std::accumulate(ybar.begin(), ybar.end(), 0.0) / M;
    double svar = 0.0;
    double avar = 0.0;
    for (std::size_t i = 0; i < ybar.size(); ++i) {
      svar += (ybar[i] - mean) * (ybar[i] - mean);
      if (i + 1 < ybar.size()) avar += (ybar[i + 1] - ybar[i]) * (ybar[i + 1] - ybar[i]);
    }
    svar /= M - 1.0;
    avar = 0.5 * avar / (M - 1.0);
    // The measured ratio comes from the m-averages; the expected ratios are evaluated at the
    // run's number of terms (see identify_noise() in noise_id.hpp).
    const double n_terms = static_cast<double>(number_of_terms(dev, phase.size(), m));
    const int mu = avar > 0.0 ? b1_mu(svar / avar, std::max(n_terms, 2.0)) : -1;
    if (mu == -2) {
      // White and flicker PM share μ = −2: R(n) = MVAR/AVAR separates them.
      const Variance mv = variance(DevType::mdev, phase, m, tau0);
      const double mm = static_cast<double>(m);
      const double pi = 3.14159265358979323846;
      const double rn_flicker = 3.37 / (1.04 + 3.0 * std::log(pi * mm));
      const double rn_white = 1.0 / mm;
      const double rn = mv.var / avar;  // μ = −2 only comes from avar > 0
      alpha = rn > std::sqrt(rn_flicker * rn_white) ? 1 : 2;
    } else {
      alpha = -mu - 1;  // μ 1 → α −2, 0 → −1, −1 → 0, 2 → −3
    }
  }
  return std::clamp(alpha, alpha_min, 2);
}

}  // namespace armtrack::noise
