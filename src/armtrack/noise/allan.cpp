#include "armtrack/noise/allan.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "armtrack/noise/allan_cost_model.hpp"
#include "armtrack/noise/edf.hpp"
#include "armtrack/noise/fast_oadev.hpp"
#include "armtrack/noise/fast_totdev.hpp"
#include "armtrack/noise/noise_id.hpp"

namespace armtrack::noise {

std::optional<DevType> parse_dev_type(std::string_view name) {
  static constexpr std::pair<std::string_view, DevType> kNames[] = {
      {"adev", DevType::adev},    {"oadev", DevType::oadev}, {"mdev", DevType::mdev},
      {"hdev", DevType::hdev},    {"ohdev", DevType::ohdev}, {"tdev", DevType::tdev},
      {"totdev", DevType::totdev}};
  for (const auto& [n, d] : kNames)
    if (n == name) return d;
  return std::nullopt;
}

const char* dev_name(DevType dev) {
  switch (dev) {
    case DevType::adev:
      return "adev";
    case DevType::oadev:
      return "oadev";
    case DevType::mdev:
      return "mdev";
    case DevType::hdev:
      return "hdev";
    case DevType::ohdev:
      return "ohdev";
    case DevType::tdev:
      return "tdev";
    case DevType::totdev:
      return "totdev";
  }
  return "?";
}

int difference_order(DevType dev) {
  return dev == DevType::hdev || dev == DevType::ohdev ? 3 : 2;
}

int stop_ratio(DevType dev) {
  switch (dev) {
    case DevType::adev:
    case DevType::hdev:
      return 5;
    case DevType::totdev:
      return 2;
    default:
      return 4;
  }
}

std::size_t max_averaging_factor(DevType dev, std::size_t n_data) {
  return n_data / static_cast<std::size_t>(stop_ratio(dev));
}

std::vector<std::size_t> octave_factors(std::size_t max_af) {
  std::vector<std::size_t> out;
  for (std::size_t m = 1; m <= max_af; m *= 2) out.push_back(m);
  return out;
}

std::vector<std::size_t> decade_factors(std::size_t max_af) {
  std::vector<std::size_t> out;
  for (std::size_t dec = 1; dec <= max_af; dec *= 10)
    for (std::size_t k : {1, 2, 4})
      if (k * dec <= max_af) out.push_back(k * dec);
  return out;
}

std::vector<std::size_t> all_factors(std::size_t max_af) {
  std::vector<std::size_t> out;
  for (std::size_t m = 1; m <= max_af; ++m) out.push_back(m);
  return out;
}

std::vector<std::size_t> log_factors(std::size_t lo, std::size_t hi, std::size_t count) {
  std::vector<std::size_t> out;
  if (lo == 0 || hi < lo || count == 0) return out;
  const double a = std::log(static_cast<double>(lo));
  const double b = std::log(static_cast<double>(hi));
  for (std::size_t k = 0; k < count; ++k) {
    const double f = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
    const auto m = static_cast<std::size_t>(std::llround(std::exp(a + f * (b - a))));
    if (out.empty() || m > out.back()) out.push_back(std::clamp(m, lo, hi));
  }
  return out;
}

std::vector<double> freq_to_phase(std::span<const double> freq, double tau0) {
  // Appended rather than zero-filled first: on long records the fill was a pass of its own.
  std::vector<double> x;
  x.reserve(freq.size() + 1);
  double acc = 0.0;
  x.push_back(acc);
  for (double f : freq) x.push_back(acc = acc + f * tau0);
  return x;
}

std::vector<double> phase_to_freq(std::span<const double> phase, double tau0) {
  std::vector<double> y(phase.empty() ? 0 : phase.size() - 1);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = (phase[i + 1] - phase[i]) / tau0;
  return y;
}

namespace {

// Σ_{k<count} term(k)² with four independent accumulators: the O(N)-per-factor sums are bound by
// the latency of one running addition otherwise (docs/noise-and-calibration.md, 'Exactness').
template <class Term>
double sum_of_squares(std::size_t count, Term term) {
  double a[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t k = 0;
  for (; k + 4 <= count; k += 4)
    for (std::size_t u = 0; u < 4; ++u) {
      const double v = term(k + u);
      a[u] += v * v;
    }
  for (; k < count; ++k) {
    const double v = term(k);
    a[0] += v * v;
  }
  return (a[0] + a[1]) + (a[2] + a[3]);
}

// Σ of squared d-th differences of x at spacing m, taken every `stride` samples.
Variance difference_sum(std::span<const double> x, std::size_t m, std::size_t stride, int d) {
  const std::size_t N = x.size();
  const std::size_t span = static_cast<std::size_t>(d) * m;
  if (N <= span) return {0.0, 0};
  const std::size_t n = (N - 1 - span) / stride + 1;
  const double* p = x.data();
  const double s = d == 2 ? sum_of_squares(n,
                                           [&](std::size_t k) {
                                             const std::size_t i = k * stride;
                                             return p[i + 2 * m] - 2.0 * p[i + m] + p[i];
                                           })
                          : sum_of_squares(n, [&](std::size_t k) {
                              const std::size_t i = k * stride;
                              return p[i + 3 * m] - 3.0 * p[i + 2 * m] + 3.0 * p[i + m] - p[i];
                            });
  return {s, n};
}

// Prefix sums of the phase in long double: the phase of a long record is large compared with its
// second differences. Built once per analysis and shared by every averaging factor.
std::vector<long double> phase_prefix(std::span<const double> x) {
  std::vector<long double> P(x.size() + 1, 0.0L);
  for (std::size_t i = 0; i < x.size(); ++i) P[i + 1] = P[i] + x[i];
  return P;
}

// MVAR from the sum s of n squared third differences of the phase prefix sums at factor m; for
// tdev TVAR = τ²/3·MVAR.
Variance modified_from_sum(DevType dev, double s, std::size_t m, double tau, std::size_t n) {
  const double mm = static_cast<double>(m);
  Variance v{s / (2.0 * mm * mm * tau * tau * static_cast<double>(n)), n};
  if (dev == DevType::tdev) v.var *= tau * tau / 3.0;
  return v;
}

// MVAR (TVAR for tdev) from the phase prefix sums P.
Variance modified_var(DevType dev, std::span<const long double> P, std::size_t m, double tau) {
  const std::size_t N = P.size() - 1;
  if (N < 3 * m + 1) return {0.0, 0};
  const std::size_t n = N - 3 * m + 1;
  long double s = 0.0L;
  for (std::size_t j = 0; j < n; ++j) {
    const long double v =
        (P[j + 3 * m] - P[j + 2 * m]) - 2.0L * (P[j + 2 * m] - P[j + m]) + (P[j + m] - P[j]);
    s += v * v;
  }
  return modified_from_sum(dev, static_cast<double>(s), m, tau, n);
}

// The prefix sums again, as double residuals about a quadratic in j (third differences cancel
// a quadratic exactly), so the O(N) sum per factor runs in double arithmetic rather than long
// double (docs/noise-and-calibration.md, 'Exactness'). rmax bounds the rounding per term. Rlo
// holds what the double R drops of the long double residual (R + Rlo is it to ~ε²).
struct ModPrefix {
  std::vector<long double> P;
  std::vector<double> R, Rlo;
  double rmax = 0.0;
};

ModPrefix mod_prefix(std::span<const double> x) {
  ModPrefix mp;
  mp.P = phase_prefix(x);
  const std::size_t n = mp.P.size();
  // Projection on 1, t, (3t² − 1)/2 over t ∈ [−1, 1] (near-orthogonal on a uniform grid); any
  // quadratic would do, a close one keeps the residuals small.
  long double c[3] = {0, 0, 0}, w[3] = {0, 0, 0};
  auto basis = [&](std::size_t j, int k) -> long double {
    const long double t = n > 1 ? 2.0L * static_cast<long double>(j) / (n - 1) - 1.0L : 0.0L;
    return k == 0 ? 1.0L : k == 1 ? t : 1.5L * t * t - 0.5L;
  };
  for (std::size_t j = 0; j < n; ++j)
    for (int k = 0; k < 3; ++k) {
      const long double b = basis(j, k);
      c[k] += mp.P[j] * b;
      w[k] += b * b;
    }
  for (int k = 0; k < 3; ++k) c[k] = w[k] > 0 ? c[k] / w[k] : 0.0L;
  mp.R.resize(n);
  mp.Rlo.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const long double q = c[0] + c[1] * basis(j, 1) + c[2] * basis(j, 2);
    const long double r = mp.P[j] - q;
    mp.R[j] = static_cast<double>(r);
    mp.Rlo[j] = static_cast<double>(r - mp.R[j]);
    mp.rmax = std::max(mp.rmax, std::abs(mp.R[j]));
  }
  return mp;
}

// The double sum's guard: each term is off by at most ~8ε·rmax; the double result is kept only
// where that is below 1e-10 of the rms term.
bool double_sum_precise(const ModPrefix& mp, double s, std::size_t n) {
  const double rms = std::sqrt(s / static_cast<double>(n));
  return 8.0 * std::numeric_limits<double>::epsilon() * mp.rmax < 1e-10 * rms;
}

// MVAR where the double sum may fail its guard: one pass gives that sum (the same terms in the
// same order as the double pass, so the same result where the guard holds) and the sum with the
// residuals in double-double (R + Rlo), whose rounding of term v_j is at most e_j = 4ε·I_j with
// I_j = |R(j+3m) − R(j)| + 3·|R(j+2m) − R(j+m)| (local sums of the phase), not 8ε·rmax.
// Independent roundings move Σv² by about 2·√Σ(v_j·e_j)² (the typical-rounding estimate the FFT
// guards use too); where that is not below 1e-10·Σv² either, the factor is redone in long double.
Variance modified_var_dd(DevType dev, const ModPrefix& mp, std::size_t m, double tau) {
  const std::size_t n = mp.R.size() - 3 * m;
  const double* H = mp.R.data();
  const double* L = mp.Rlo.data();
  double sh[4] = {0.0, 0.0, 0.0, 0.0};
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  double si[4] = {0.0, 0.0, 0.0, 0.0};
  auto add = [&](std::size_t j, std::size_t u) {
    const double a = H[j + 3 * m] - H[j];
    const double b = H[j + 2 * m] - H[j + m];
    const double hi = a - 3.0 * b;
    const double v = hi + ((L[j + 3 * m] - L[j]) - 3.0 * (L[j + 2 * m] - L[j + m]));
    const double i = std::abs(a) + 3.0 * std::abs(b);
    sh[u] += hi * hi;
    s[u] += v * v;
    si[u] += (v * i) * (v * i);
  };
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4)
    for (std::size_t u = 0; u < 4; ++u) add(j + u, u);
  for (; j < n; ++j) add(j, 0);
  const double sum_hi = (sh[0] + sh[1]) + (sh[2] + sh[3]);
  if (double_sum_precise(mp, sum_hi, n)) return modified_from_sum(dev, sum_hi, m, tau, n);
  const double sum = (s[0] + s[1]) + (s[2] + s[3]);
  const double sum_i = (si[0] + si[1]) + (si[2] + si[3]);
  if (!(8.0 * std::numeric_limits<double>::epsilon() * std::sqrt(sum_i) < 1e-10 * sum))
    return modified_var(dev, std::span<const long double>(mp.P), m, tau);
  return modified_from_sum(dev, sum, m, tau, n);
}

Variance modified_var(DevType dev, const ModPrefix& mp, std::size_t m, double tau) {
  const std::size_t N = mp.R.size() - 1;
  if (N < 3 * m + 1) return {0.0, 0};
  const std::size_t n = N - 3 * m + 1;
  const double* R = mp.R.data();
  auto term = [&](std::size_t j) { return (R[j + 3 * m] - R[j]) - 3.0 * (R[j + 2 * m] - R[j + m]); };
  // The guard judged on every 61st term first: where it clearly holds, the double pass alone;
  // else the pass that also carries the double-double sum.
  double sample = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < n; k += 61, ++count) sample += term(k) * term(k);
  if (!double_sum_precise(mp, 0.25 * sample * static_cast<double>(n) / static_cast<double>(count),
                          n))
    return modified_var_dd(dev, mp, m, tau);
  const double s = sum_of_squares(n, term);
  if (!double_sum_precise(mp, s, n)) return modified_var_dd(dev, mp, m, tau);
  return modified_from_sum(dev, s, m, tau, n);
}

Variance total_var(std::span<const double> x, std::size_t m, double tau) {
  const std::size_t N = x.size();
  if (N < 3 || m > N - 1) return {0.0, 0};
  // Extension by odd (inverted) reflection about both end points (SP 1065 §5.2.11):
  // x*(−j) = 2x(0) − x(j), x*(N−1+j) = 2x(N−1) − x(N−1−j).
  auto ext = [&](std::ptrdiff_t j) {
    const auto last = static_cast<std::ptrdiff_t>(N - 1);
    if (j < 0) return 2.0 * x[0] - x[static_cast<std::size_t>(-j)];
    if (j > last) return 2.0 * x[N - 1] - x[static_cast<std::size_t>(2 * last - j)];
    return x[static_cast<std::size_t>(j)];
  };
  const auto mi = static_cast<std::ptrdiff_t>(m);
  double s = 0.0;
  auto reflected = [&](std::size_t from, std::size_t to) {  // centres [from, to)
    for (std::size_t i = from; i < to; ++i) {
      const auto ii = static_cast<std::ptrdiff_t>(i);
      const double v = ext(ii - mi) - 2.0 * x[i] + ext(ii + mi);
      s += v * v;
    }
  };
  // Centres 1 … N−2; those in [m, N−1−m] need no reflection (the hot loop).
  const std::size_t first = std::max<std::size_t>(1, m);
  const std::size_t last = std::min(N - 2, N - 1 - m);  // m ≤ N − 1
  if (first <= last) {
    reflected(1, first);
    const double* c = x.data() + first;
    const double* before = c - m;  // first ≥ m
    const double* after = c + m;
    s += sum_of_squares(last - first + 1,
                        [&](std::size_t k) { return before[k] - 2.0 * c[k] + after[k]; });
    reflected(last + 1, N - 1);
  } else {
    reflected(1, N - 1);
  }
  const std::size_t n = N - 2;
  return {s / (2.0 * tau * tau * static_cast<double>(n)), n};
}

// Normalised bias of TOTVAR for the FM noises (Howe, "Total variance explained", 1999).
double totvar_bias(int alpha, std::size_t m, std::size_t n_phase) {
  const double a = alpha == -1 ? 1.0 / (3.0 * std::log(2.0)) : alpha == -2 ? 0.75 : 0.0;
  const double ratio = static_cast<double>(m) / static_cast<double>(n_phase);
  if (ratio > 0.5) return 1.0;
  return 1.0 - a * ratio;
}

}  // namespace

Variance variance(DevType dev, std::span<const double> x, std::size_t m, double tau0) {
  if (m == 0) return {0.0, 0};
  const double tau = static_cast<double>(m) * tau0;
  switch (dev) {
    case DevType::adev:
    case DevType::oadev: {
      Variance v = difference_sum(x, m, dev == DevType::adev ? m : 1, 2);
      if (v.n) v.var /= 2.0 * tau * tau * static_cast<double>(v.n);
      return v;
    }
    case DevType::hdev:
    case DevType::ohdev: {
      Variance v = difference_sum(x, m, dev == DevType::hdev ? m : 1, 3);
      if (v.n) v.var /= 6.0 * tau * tau * static_cast<double>(v.n);
      return v;
    }
    case DevType::mdev:
    case DevType::tdev:
      if (x.size() < 3 * m + 1) return {0.0, 0};
      return modified_var(dev, phase_prefix(x), m, tau);
    case DevType::totdev:
      return total_var(x, m, tau);
  }
  return {0.0, 0};
}

std::size_t number_of_terms(DevType dev, std::size_t N, std::size_t m) {
  if (m == 0) return 0;
  switch (dev) {
    case DevType::adev:
      return N > 2 * m ? (N - 1 - 2 * m) / m + 1 : 0;
    case DevType::oadev:
      return N > 2 * m ? N - 2 * m : 0;
    case DevType::hdev:
      return N > 3 * m ? (N - 1 - 3 * m) / m + 1 : 0;
    case DevType::ohdev:
      return N > 3 * m ? N - 3 * m : 0;
    case DevType::mdev:
    case DevType::tdev:
      return N >= 3 * m + 1 ? N - 3 * m + 1 : 0;
    case DevType::totdev:
      return N >= 3 && m <= N - 1 ? N - 2 : 0;
  }
  return 0;
}

double equivalent_dof(DevType dev, int alpha, std::size_t m, std::size_t n_phase) {
  switch (dev) {
    case DevType::adev:
      return greenhall_edf(alpha, 2, m, n_phase, false, false);
    case DevType::oadev:
      return greenhall_edf(alpha, 2, m, n_phase, true, false);
    case DevType::mdev:
    case DevType::tdev:
      return greenhall_edf(alpha, 2, m, n_phase, true, true);
    case DevType::hdev:
      return greenhall_edf(alpha, 3, m, n_phase, false, false);
    case DevType::ohdev:
      return greenhall_edf(alpha, 3, m, n_phase, true, false);
    case DevType::totdev:
      return totvar_edf(alpha, m, n_phase);
  }
  return 0.0;
}

namespace {

// The raw estimator with the phase prefix sums shared across factors (mdev/tdev).
Variance raw_variance(DevType dev, std::span<const double> phase, const ModPrefix& prefix,
                      std::size_t m, double tau0) {
  if (dev != DevType::mdev && dev != DevType::tdev) return variance(dev, phase, m, tau0);
  return modified_var(dev, prefix, m, static_cast<double>(m) * tau0);
}

}  // namespace

std::vector<AllanPoint> analyse(std::span<const double> data, const AllanOptions& opt,
                                std::span<const std::size_t> factors, const Progress& progress) {
  const double tau0 = 1.0 / opt.rate_hz;
  std::vector<double> phase_storage;
  std::span<const double> phase = data;
  if (opt.data == DataType::freq) {
    phase_storage = freq_to_phase(data, tau0);
    phase = phase_storage;
  }
  ModPrefix prefix;
  if (opt.dev == DevType::mdev || opt.dev == DevType::tdev) prefix = mod_prefix(phase);
  // Where the cost model finds them cheaper than a direct sum per factor: the sums from FFT
  // products (fast_totdev.hpp, fast_oadev.hpp); the factors they leave to direct summation are
  // done by the workers below.
  const bool by_fft = cost::prefer_fft(opt.dev, phase.size(), factors, opt.threads);
  std::vector<std::optional<Variance>> fft;
  if (opt.dev == DevType::totdev && by_fft) fft = totvar_many_fft(phase, tau0, factors);
  if (opt.dev == DevType::oadev && by_fft) fft = oavar_all_fft(phase, tau0, factors);
  // OHVAR and MVAR are sums of squared third differences: of the phase, and of its prefix sums
  // (their residuals about a quadratic, which third differences cancel).
  const bool third =
      opt.dev == DevType::ohdev || opt.dev == DevType::mdev || opt.dev == DevType::tdev;
  if (third && by_fft) {
    const auto sums =
        third_difference_sums(opt.dev == DevType::ohdev ? std::span<const double>(phase)
                                                        : std::span<const double>(prefix.R),
                              factors);
    fft.resize(factors.size());
    const std::size_t len = opt.dev == DevType::ohdev ? phase.size() : prefix.R.size();
    for (std::size_t k = 0; k < factors.size(); ++k) {
      if (!sums[k]) continue;
      const double tau = static_cast<double>(factors[k]) * tau0;
      const std::size_t n = len - 3 * factors[k];
      fft[k] = opt.dev == DevType::ohdev
                   ? Variance{*sums[k] / (6.0 * tau * tau * static_cast<double>(n)), n}
                   : modified_from_sum(opt.dev, *sums[k], factors[k], tau, n);
    }
  }

  // Per factor: the raw variance and the noise exponent if one can be identified there. The
  // factors are independent, so they are shared out over threads; only the fallback to the
  // previous τ's exponent below is sequential.
  struct Raw {
    Variance v;
    std::optional<int> alpha;
  };
  std::vector<Raw> raw(factors.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  // About 200 progress calls per run (250 000 factors would otherwise print 250 000 bars).
  const std::size_t report_every = std::max<std::size_t>(1, factors.size() / 200);
  auto work = [&](bool report) {
    for (std::size_t k; (k = next.fetch_add(1)) < factors.size();) {
      const std::size_t m = factors[k];
      raw[k].v = !fft.empty() && fft[k] ? *fft[k] : raw_variance(opt.dev, phase, prefix, m, tau0);
      if (raw[k].v.n > 0) raw[k].alpha = identify_noise(data, opt.data, phase, m, tau0, opt.dev);
      const std::size_t d = done.fetch_add(1) + 1;
      if (report && progress && d < factors.size() && d % report_every == 0)
        progress(d, factors.size());
    }
  };
  const unsigned threads =
      std::max(1u, std::min<unsigned>(opt.threads, static_cast<unsigned>(factors.size())));
  if (progress) progress(0, factors.size());
  {
    std::vector<std::jthread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back([&] { work(false); });
    work(true);
  }

  std::vector<AllanPoint> out;
  int last_alpha = 0;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const std::size_t m = factors[k];
    Variance v = raw[k].v;
    if (v.n == 0 || !(v.var >= 0.0)) continue;
    AllanPoint p;
    p.m = m;
    p.tau = static_cast<double>(m) * tau0;
    p.n = v.n;
    p.alpha = raw[k].alpha.value_or(last_alpha);
    last_alpha = p.alpha;
    if (opt.dev == DevType::totdev) v.var /= totvar_bias(p.alpha, m, phase.size());
    p.dev = std::sqrt(v.var);
    p.edf = equivalent_dof(opt.dev, p.alpha, m, phase.size());
    const Bounds b = chi2_bounds(p.dev, p.edf, opt.confidence);
    p.dev_lo = b.lo;
    p.dev_hi = b.hi;
    out.push_back(p);
  }
  if (progress) progress(factors.size(), factors.size());
  return out;
}

}  // namespace armtrack::noise
