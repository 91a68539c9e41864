#include "armtrack/noise/fast_oadev.hpp"

#include <fftw3.h>

#include "armtrack/noise/allan_cost_model.hpp"
#include "armtrack/noise/fftw_util.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <thread>

namespace armtrack::noise {
namespace {

// Factors up to this go through the block tier (locally detrended, small FFTs).
constexpr std::size_t kBlockMax = 16384;

// FFT work arrays kept per thread and slot: first touch of fresh memory (page faults) cost more
// than the transforms on this class of machine when every axis allocated its own.
struct FftwCache {
  std::pair<double*, std::size_t> slots[3] = {};
  ~FftwCache() {
    for (auto& s : slots) fftw_free(s.first);
  }
};
struct FftwBuffer {
  FftwBuffer(std::size_t n, int slot) {
    thread_local FftwCache cache;
    auto& c = cache.slots[slot];
    if (c.second < n) {
      fftw_free(c.first);
      c = {fftw_alloc_real(n), n};
    }
    p = c.first;
  }
  double* p;
};

// Full autocorrelation R[k] = Σ_j x[j]·x[j+k] for k < kmax by zero-padded FFT.
std::vector<double> autocorrelation(const std::vector<double>& x, std::size_t kmax) {
  const std::size_t n = x.size();
  const std::size_t L = fft_fast_size(n + kmax);
  const std::size_t nc = L / 2 + 1;
  FftwBuffer buf(2 * nc, 0);
  const FftwPlan fwd = plan_r2c(L, buf.p);
  const FftwPlan inv = plan_c2r(L, buf.p);
  std::copy(x.begin(), x.end(), buf.p);
  std::fill(buf.p + n, buf.p + 2 * nc, 0.0);
  fftw_execute(fwd.get());
  for (std::size_t k = 0; k < nc; ++k) {
    const double re = buf.p[2 * k];
    const double im = buf.p[2 * k + 1];
    buf.p[2 * k] = re * re + im * im;
    buf.p[2 * k + 1] = 0.0;
  }
  fftw_execute(inv.get());
  std::vector<double> R(kmax);
  const double scale = 1.0 / static_cast<double>(L);
  for (std::size_t k = 0; k < kmax; ++k) R[k] = buf.p[k] * scale;
  return R;
}

double direct_sum(const std::vector<double>& x, std::size_t m) {
  double s = 0.0;
  const std::size_t L = x.size() - 2 * m;
  for (std::size_t i = 0; i < L; ++i) {
    const double v = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
    s += v * v;
  }
  return s;
}

// Least-squares line icpt + slope·j through x[j], j = 0 … size−1.
struct Line {
  double icpt, slope;
};
Line line_fit(std::span<const double> x) {
  double sj = 0, sx = 0, sjj = 0, sjx = 0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double jj = static_cast<double>(j);
    sj += jj;
    sx += x[j];
    sjj += jj * jj;
    sjx += jj * x[j];
  }
  const double n = static_cast<double>(x.size());
  const double den = n * sjj - sj * sj;
  const double slope = den > 0 ? (n * sjx - sj * sx) / den : 0.0;
  return {(sx - slope * sj) / n, slope};
}

// Short averaging factors, where the global FFT's rounding (relative to Σx² of the whole,
// random-walk-like phase) would swamp the small sums: the record is cut into blocks of B terms,
// each block's window (B + 2·mmax samples) has its own least-squares line removed — exact, since
// second differences cancel any line — and the block's lagged products come from a small FFT
// cross-correlation of the block with its window.
struct BlockTier {
  std::vector<double> sums;  // Σ of squared second differences per factor
  double err = 0.0;          // rounding bound of the FFT part
};

BlockTier block_tier(const std::vector<double>& x, std::span<const std::size_t> ms) {
  const std::size_t N = x.size();
  std::size_t mmax = 0;
  for (std::size_t m : ms) mmax = std::max(mmax, m);
  const std::size_t B = std::max<std::size_t>(16 * mmax, 1 << 15);
  const std::size_t W = B + 2 * mmax;
  const std::size_t P = fft_fast_size(W);
  const std::size_t nc = P / 2 + 1;
  FftwBuffer a(2 * nc, 1), u(2 * nc, 2);
  const FftwPlan pa = plan_r2c(P, a.p);
  const FftwPlan pu = plan_r2c(P, u.p);
  const FftwPlan pinv = plan_c2r(P, a.p);
  BlockTier out;
  out.sums.assign(ms.size(), 0.0);
  std::vector<double> w(W), q(W + 1);
  for (std::size_t s = 0; s < N; s += B) {
    const std::size_t wl = std::min(W, N - s);
    // Local line through the window.
    const auto [icpt, slope] = line_fit(std::span<const double>(x).subspan(s, wl));
    q[0] = 0.0;
    for (std::size_t j = 0; j < wl; ++j) {
      w[j] = x[s + j] - icpt - slope * static_cast<double>(j);
      q[j + 1] = q[j] + w[j] * w[j];
    }
    const std::size_t bl = std::min(B, wl);  // terms i = s … s+bl−1 at most
    // C[k] = Σ_{j<bl} w_j w_{j+k} for k ≤ 2·mmax.
    std::fill(a.p, a.p + 2 * nc, 0.0);
    std::fill(u.p, u.p + 2 * nc, 0.0);
    std::copy(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(bl), a.p);
    std::copy(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(wl), u.p);
    fftw_execute(pa.get());
    fftw_execute(pu.get());
    for (std::size_t k = 0; k < nc; ++k) {
      const std::complex<double> A(a.p[2 * k], a.p[2 * k + 1]);
      const std::complex<double> U(u.p[2 * k], u.p[2 * k + 1]);
      const std::complex<double> c = std::conj(A) * U;
      a.p[2 * k] = c.real();
      a.p[2 * k + 1] = c.imag();
    }
    fftw_execute(pinv.get());
    const double scale = 1.0 / static_cast<double>(P);
    out.err +=
        10.0 * std::numeric_limits<double>::epsilon() * std::log2(static_cast<double>(P)) * q[wl];
    for (std::size_t k = 0; k < ms.size(); ++k) {
      const std::size_t m = ms[k];
      if (s + 2 * m >= N) continue;
      const std::size_t terms = std::min(bl, N - 2 * m - s);  // i in [s, s+terms)
      if (terms < bl) {
        // Last, partial block: direct.
        double d = 0.0;
        for (std::size_t i = 0; i < terms; ++i) {
          const double v = w[i + 2 * m] - 2.0 * w[i + m] + w[i];
          d += v * v;
        }
        out.sums[k] += d;
        continue;
      }
      double head = 0.0, tail = 0.0;
      for (std::size_t j = 0; j < m; ++j) {
        head += w[j] * w[j + m];
        tail += w[bl + j] * w[bl + j + m];
      }
      const double Cm = a.p[m] * scale;
      const double C2m = a.p[2 * m] * scale;
      const double Bm = Cm - head + tail;  // Σ_{i<bl} w_{i+m} w_{i+2m}
      auto sq = [&](std::size_t off) { return q[off + bl] - q[off]; };
      out.sums[k] += sq(2 * m) + 4.0 * sq(m) + sq(0) - 4.0 * Bm - 4.0 * Cm + 2.0 * C2m;
    }
  }
  return out;
}

}  // namespace

std::vector<Variance> oavar_many(std::span<const double> freq, double tau0,
                                 std::span<const std::size_t> factors,
                                 const std::function<void(std::size_t)>& progress,
                                 FastOadevStats* stats, std::vector<double>* phase) {
  // Phase of the mean-removed frequency: a constant frequency offset is a linear phase ramp,
  // which second differences cancel exactly, and removing it keeps Σx² (the FFT's error scale)
  // small.
  const double mean = std::accumulate(freq.begin(), freq.end(), 0.0) /
                      static_cast<double>(std::max<std::size_t>(freq.size(), 1));
  std::vector<double> local;
  std::vector<double>& x = phase ? *phase : local;
  x.resize(freq.size() + 1);
  x[0] = 0.0;
  for (std::size_t i = 0; i < freq.size(); ++i) x[i + 1] = x[i] + (freq[i] - mean);
  const std::size_t N = x.size();

  const std::size_t mmax = largest_factor(factors, 2, N);
  std::vector<Variance> out(factors.size());
  if (mmax == 0) return out;

  // Σx² of the whole record; sums over [a, a+L) are taken as the total minus the ≤ 2m samples
  // outside, so no N-long prefix array is needed.
  double total_sq = 0.0;
  for (double v : x) total_sq += v * v;
  const std::vector<double> R =
      mmax > kBlockMax ? autocorrelation(x, 2 * mmax + 1) : std::vector<double>{};
  // Rounding of the FFT autocorrelation is about ε·log2(L)·Σx² per lag; the combination below
  // has weights summing to 10.
  const double fft_err = 10.0 * std::numeric_limits<double>::epsilon() *
                         std::log2(static_cast<double>(2 * N)) * total_sq;

  std::vector<std::size_t> small;
  for (std::size_t m : factors)
    if (m > 0 && m <= kBlockMax && 2 * m < N) small.push_back(m);
  const BlockTier tier = small.empty() ? BlockTier{} : block_tier(x, small);
  std::size_t next_small = 0;

  for (std::size_t k = 0; k < factors.size(); ++k) {
    const std::size_t m = factors[k];
    if (m == 0 || 2 * m >= N) {
      if (progress) progress(k);
      continue;
    }
    if (m <= kBlockMax) {
      const std::size_t L = N - 2 * m;
      double s = tier.sums[next_small++];
      if (!(s > 1e6 * tier.err)) {
        s = direct_sum(x, m);
        if (stats) ++stats->direct;
      }
      const double tau = static_cast<double>(m) * tau0;
      out[k] = {s * tau0 * tau0 / (2.0 * tau * tau * static_cast<double>(L)), L};
      if (progress) progress(k);
      continue;
    }
    const std::size_t L = N - 2 * m;
    auto sq = [&](std::size_t a) {
      double outside = 0.0;
      for (std::size_t j = 0; j < a; ++j) outside += x[j] * x[j];
      for (std::size_t j = a + L; j < N; ++j) outside += x[j] * x[j];
      return total_sq - outside;
    };
    double head = 0.0;  // Σ_{j<m} x_j x_{j+m}
    double tail = 0.0;  // Σ_{j=L}^{L+m-1} x_j x_{j+m}
    for (std::size_t j = 0; j < m; ++j) {
      head += x[j] * x[j + m];
      tail += x[L + j] * x[L + j + m];
    }
    const double A = R[m] - tail;
    const double B = R[m] - head;
    double s = sq(2 * m) + 4.0 * sq(m) + sq(0) - 4.0 * A - 4.0 * B + 2.0 * R[2 * m];
    if (!(s > 1e6 * fft_err)) {
      s = direct_sum(x, m);
      if (stats) ++stats->direct;
    }
    const double tau = static_cast<double>(m) * tau0;
    // x is in units of frequency·samples; τ0² converts the sum to phase units.
    out[k] = {s * tau0 * tau0 / (2.0 * tau * tau * static_cast<double>(L)), L};
    if (progress) progress(k);
  }
  return out;
}

namespace {

// Σ_{j<n} a_j·b_j with four accumulators (a single running sum is latency-bound).
double dot(const double* a, const double* b, std::size_t n) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4)
    for (std::size_t u = 0; u < 4; ++u) s[u] += a[j + u] * b[j + u];
  for (; j < n; ++j) s[0] += a[j] * b[j];
  return (s[0] + s[1]) + (s[2] + s[3]);
}

// G_k = Σ_{j < c·m_k} x_j·x_{j+d·m_k} at ascending, distinct factors ms ((c + d)·max ≤ x.size()
// assumed), all from one table: blocks [a, b) of j with b ≤ c·m count whole, their
// cross-correlation with x at every needed lag from one FFT (or directly for short blocks); the
// rest, j ∈ [b*, c·m) with b* the last block end ≤ c·m, is summed directly (at most a fifth of
// c·m, blocks grow by 1.25). Only the requested factors are accumulated. `err` accumulates the
// FFTs' rounding bounds.
std::vector<double> partial_products(const std::vector<double>& x, std::size_t c, std::size_t d,
                                     std::span<const std::size_t> ms, double* err) {
  const std::size_t N = x.size();
  const std::size_t K = ms.size();
  std::vector<double> G(K, 0.0);
  if (K == 0) return G;
  std::vector<std::size_t> last_end(K, 0);  // b* per factor
  const std::size_t mmax = ms.back();
  const std::size_t jmax = c * mmax;
  for (std::size_t a = 0; a < jmax;) {
    const std::size_t b = cost::next_block_end(a, jmax);
    const std::size_t m_lo = (b + c - 1) / c;  // first m with b ≤ c·m
    const auto lo =
        static_cast<std::size_t>(std::lower_bound(ms.begin(), ms.end(), m_lo) - ms.begin());
    const std::size_t len = b - a;
    if (lo < K) {
      if (len <= cost::kDirectBlock) {
        for (std::size_t k = lo; k < K; ++k) G[k] += dot(&x[a], &x[a + d * ms[k]], len);
      } else {
        const std::size_t lag_lo = d * ms[lo];
        const std::size_t lag_hi = d * mmax;
        const std::size_t vend = std::min(N, b + lag_hi);
        const std::span<const double> u(x.data() + a, len);
        const std::span<const double> v(x.data() + a + lag_lo, vend - (a + lag_lo));
        const std::vector<double> C = cross_correlation(u, v, lag_hi - lag_lo + 1);
        double uu = 0.0;
        double vv = 0.0;
        for (double t : u) uu += t * t;
        for (double t : v) vv += t * t;
        *err += 10.0 * std::numeric_limits<double>::epsilon() *
                std::log2(static_cast<double>(v.size() + C.size())) * std::sqrt(uu * vv);
        for (std::size_t k = lo; k < K; ++k) G[k] += C[d * ms[k] - lag_lo];
      }
      for (std::size_t k = lo; k < K; ++k) last_end[k] = b;
    }
    a = b;
  }
  for (std::size_t k = 0; k < K; ++k)
    if (last_end[k] < c * ms[k])
      G[k] += dot(&x[last_end[k]], &x[last_end[k] + d * ms[k]], c * ms[k] - last_end[k]);
  return G;
}

// The end products G_k = Σ_{j < c·m_k} x_j·x_{j+d·m_k} at ascending, distinct factors ms as the
// cost model plans them: the first plan.table factors from the block table, the others by direct
// dots of c·m terms, each with its own rounding bound (≈ 2ε·√terms·√(Σu²·Σv²), the typical
// growth of a running sum) in `err`. `sq(lo, count)` is Σ of x² over [lo, lo + count).
struct EndProducts {
  std::vector<double> G, err;
};
template <class RangeSq>
EndProducts end_products(const std::vector<double>& x, std::size_t c, std::size_t d,
                         std::span<const std::size_t> ms, RangeSq sq, double* table_err) {
  const cost::EndPlan plan = cost::plan_end_products(ms, c, d, x.size());
  EndProducts out;
  out.G = partial_products(x, c, d, ms.first(plan.table), table_err);
  out.G.resize(ms.size(), 0.0);
  out.err.assign(ms.size(), 0.0);
  for (std::size_t k = plan.table; k < ms.size(); ++k) {
    const std::size_t len = c * ms[k];
    out.G[k] = dot(x.data(), x.data() + d * ms[k], len);
    out.err[k] = 2.0 * std::numeric_limits<double>::epsilon() *
                 std::sqrt(static_cast<double>(len)) * std::sqrt(sq(0, len) * sq(d * ms[k], len));
  }
  return out;
}

// The valid factors (0 < m, order·m < n) ascending and distinct, and where each of `factors`
// sits in that list (kNotValid: not valid).
constexpr std::size_t kNotValid = static_cast<std::size_t>(-1);
struct FactorIndex {
  std::vector<std::size_t> ms, at;
};
FactorIndex index_factors(std::span<const std::size_t> factors, std::size_t order, std::size_t n) {
  FactorIndex f;
  for (std::size_t m : factors)
    if (m > 0 && order * m < n) f.ms.push_back(m);
  std::sort(f.ms.begin(), f.ms.end());
  f.ms.erase(std::unique(f.ms.begin(), f.ms.end()), f.ms.end());
  for (std::size_t m : factors) {
    const auto it = std::lower_bound(f.ms.begin(), f.ms.end(), m);
    f.at.push_back(it != f.ms.end() && *it == m ? static_cast<std::size_t>(it - f.ms.begin())
                                                : kNotValid);
  }
  return f;
}

// x minus its least-squares line.
std::vector<double> without_line(std::span<const double> phase) {
  const auto [icpt, slope] = line_fit(phase);
  std::vector<double> x(phase.size());
  for (std::size_t j = 0; j < x.size(); ++j)
    x[j] = phase[j] - icpt - slope * static_cast<double>(j);
  return x;
}

// The pieces both all-factor sums start from: the record without its least-squares line
// (differences of order ≥ 2 cancel it, and the rounding scale Σx² drops), prefix sums of x², the
// autocorrelation up to max_lag, and the rounding bound of the FFT products so far.
struct EndSums {
  std::vector<double> x, Q, R;
  double err = 0.0;
  double sq(std::size_t lo, std::size_t count) const { return Q[lo + count] - Q[lo]; }
};
EndSums end_sums(std::span<const double> seq, std::size_t max_lag) {
  EndSums e;
  e.x = without_line(seq);
  const std::size_t N = e.x.size();
  e.Q.assign(N + 1, 0.0);
  for (std::size_t i = 0; i < N; ++i) e.Q[i + 1] = e.Q[i] + e.x[i] * e.x[i];
  e.R = autocorrelation(e.x, max_lag + 1);
  e.err = 10.0 * std::numeric_limits<double>::epsilon() * std::log2(static_cast<double>(2 * N)) *
          e.Q[N];
  return e;
}

}  // namespace

std::vector<std::optional<Variance>> oavar_all_fft(std::span<const double> phase, double tau0,
                                                   std::span<const std::size_t> factors) {
  const std::size_t N = phase.size();
  std::vector<std::optional<Variance>> out(factors.size());
  const FactorIndex fi = index_factors(factors, 2, N);
  if (fi.ms.empty()) return out;
  EndSums e = end_sums(phase, 2 * fi.ms.back());
  const std::vector<double>& R = e.R;
  auto sq = [&](std::size_t lo, std::size_t count) { return e.sq(lo, count); };
  auto sq_rev = [&](std::size_t lo, std::size_t count) { return e.sq(N - lo - count, count); };
  const EndProducts H = end_products(e.x, 1, 1, fi.ms, sq, &e.err);
  const std::vector<double> xr(e.x.rbegin(), e.x.rend());
  const EndProducts T = end_products(xr, 1, 1, fi.ms, sq_rev, &e.err);  // tails: x reversed
  // Weights: 4 on each of R(m), H, T, 2 on R(2m), the squares' prefix sums.
  const double base = 16.0 * std::numeric_limits<double>::epsilon() * e.Q[N];
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const std::size_t i = fi.at[k];
    if (i == kNotValid) continue;
    const std::size_t m = fi.ms[i];
    const std::size_t L = N - 2 * m;
    const double S = e.sq(0, L) + 4.0 * e.sq(m, L) + e.sq(2 * m, L) - 4.0 * (R[m] - T.G[i]) -
                     4.0 * (R[m] - H.G[i]) + 2.0 * R[2 * m];
    const double bound = 20.0 * (e.err + H.err[i] + T.err[i]) + base;
    if (!(S > 1e9 * bound)) continue;
    const double tau = static_cast<double>(m) * tau0;
    out[k] = Variance{S / (2.0 * tau * tau * static_cast<double>(L)), L};
  }
  return out;
}

std::vector<std::optional<double>> third_difference_sums(std::span<const double> seq,
                                                         std::span<const std::size_t> factors) {
  const std::size_t N = seq.size();
  std::vector<std::optional<double>> out(factors.size());
  const FactorIndex fi = index_factors(factors, 3, N);
  if (fi.ms.empty()) return out;
  EndSums e = end_sums(seq, 3 * fi.ms.back());
  const std::vector<double>& R = e.R;
  const std::vector<double>& x = e.x;
  auto sq = [&](std::size_t lo, std::size_t count) { return e.sq(lo, count); };
  auto sq_rev = [&](std::size_t lo, std::size_t count) { return e.sq(N - lo - count, count); };
  // Head(len, lag) = Σ_{j<len} x_j x_{j+lag}; tails are heads of x reversed.
  const std::vector<double> xr(x.rbegin(), x.rend());
  // Six independent pieces: the ends are read on two threads.
  double err_r = 0.0;
  EndProducts t11, t21, t12;
  std::thread tails([&] {
    t11 = end_products(xr, 1, 1, fi.ms, sq_rev, &err_r);
    t21 = end_products(xr, 2, 1, fi.ms, sq_rev, &err_r);
    t12 = end_products(xr, 1, 2, fi.ms, sq_rev, &err_r);
  });
  const EndProducts h11 = end_products(x, 1, 1, fi.ms, sq, &e.err);
  const EndProducts h21 = end_products(x, 2, 1, fi.ms, sq, &e.err);
  const EndProducts h12 = end_products(x, 1, 2, fi.ms, sq, &e.err);
  tails.join();
  const double base = 40.0 * std::numeric_limits<double>::epsilon() * e.Q[N];
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const std::size_t i = fi.at[k];
    if (i == kNotValid) continue;
    const std::size_t m = fi.ms[i];
    const std::size_t L = N - 3 * m;
    // Σ_{i<L} x_{i+am}·x_{i+bm} = R((b−a)m) − Head(am, (b−a)m) − Tail((3−b)m, (b−a)m).
    const double p01 = R[m] - t21.G[i];
    const double p02 = R[2 * m] - t12.G[i];
    const double p03 = R[3 * m];
    const double p12 = R[m] - h11.G[i] - t11.G[i];
    const double p13 = R[2 * m] - h12.G[i];
    const double p23 = R[m] - h21.G[i];
    // Coefficients −1, 3, −3, 1 at offsets 0, m, 2m, 3m.
    const double S = e.sq(0, L) + 9.0 * e.sq(m, L) + 9.0 * e.sq(2 * m, L) + e.sq(3 * m, L) +
                     2.0 * (-3.0 * p01 + 3.0 * p02 - p03 - 9.0 * p12 + 3.0 * p13 - 3.0 * p23);
    const double own = t11.err[i] + t21.err[i] + t12.err[i] + h11.err[i] + h21.err[i] + h12.err[i];
    const double bound = 50.0 * (e.err + err_r + own) + base;
    if (!(S > 1e9 * bound)) continue;
    out[k] = S;
  }
  return out;
}

}  // namespace armtrack::noise
