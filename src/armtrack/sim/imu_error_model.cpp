#include "armtrack/sim/imu_error_model.hpp"

#include <algorithm>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <thread>

namespace armtrack::sim {

namespace {

// Boost's normal distribution is a ziggurat: several times faster than std::normal_distribution,
// which matters for the 8.1-million-sample captures.
using Normal = boost::random::normal_distribution<double>;

/// Random streams: one for the device (scale, cross axis), one per power cycle, one per batch
/// channel, so switching one error term on or off does not reshuffle the others.
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t purpose, std::uint64_t index = 0) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(purpose), static_cast<std::uint32_t>(index)};
  return std::mt19937_64(seq);
}

constexpr std::uint64_t kDeviceStream = 0xDE71CE;
constexpr std::uint64_t kPowerCycleStream = 0xB1A5;
constexpr std::uint64_t kBatchStream = 0xBA7C4;

Eigen::Matrix3d draw_matrix(const TriadErrorParams& t, std::mt19937_64& rng) {
  Normal n;
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m(i, j) += i == j ? t.scale_factor_sigma[i] * n(rng) : t.cross_axis_sigma_rad * n(rng);
    }
  }
  return m;
}

Vec3 draw_bias(const TriadErrorParams& t, std::mt19937_64& rng) {
  Normal n;
  // Sequenced z, y, x (the order the gcc builds that made the figures drew them in): as three
  // constructor arguments the order is the compiler's, and a seed's sensor would differ by it.
  const double z = t.power_on_bias_sigma.z() * n(rng);
  const double y = t.power_on_bias_sigma.y() * n(rng);
  const double x = t.power_on_bias_sigma.x() * n(rng);
  return Vec3(x, y, z);
}

DeviceErrors draw_device(const ImuErrorProfile& p, std::uint64_t seed, std::uint64_t power_cycle) {
  DeviceErrors d;
  if (p.enabled.scale_and_cross_axis) {
    std::mt19937_64 rng = stream(seed, kDeviceStream);
    d.gyro_matrix = draw_matrix(p.gyro, rng);
    d.acc_matrix = draw_matrix(p.acc, rng);
  }
  if (p.enabled.power_on_bias) {
    std::mt19937_64 rng = stream(seed, kPowerCycleStream, power_cycle);
    d.gyro_bias = draw_bias(p.gyro, rng);
    d.acc_bias = draw_bias(p.acc, rng);
  }
  return d;
}

double temperature_bias(const TriadErrorParams& t, int axis, double delta_c) {
  return t.temp_coeff[axis] * delta_c + t.temp_coeff2[axis] * delta_c * delta_c;
}

/// Allan variance of a unit-variance first-order Gauss–Markov process at x = τ/T (IEEE Std 952
/// Annex C).
double gauss_markov_avar_unit(double x) {
  return (2.0 / x) * (1.0 - (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)) / (2.0 * x));
}

/// The batch path updates a slow term only every T/kUpdatesPerCorrelation seconds and holds it in
/// between: the held steps change its Allan variance only at τ ≪ T, where it is < 2 % of its
/// peak and far below the other terms, and a 45-h capture then costs a few normal draws per
/// sample for the bias instability instead of one per term (docs/simulation.md).
constexpr double kUpdatesPerCorrelation = 50.0;

/// The random processes of one axis, advanced one sample of length dt at a time. Shared by the
/// online model and the batch generator so both have the same statistics.
struct AxisNoise {
  double white_sigma = 0.0;  // per sample
  double rw_step = 0.0;
  bool white = false, rw = false;
  int terms = 0;  // bias-instability Gauss–Markov terms
  std::array<double, kMaxBiasTerms> gm_a{}, gm_drive{}, gm_sigma{};
  std::array<std::uint32_t, kMaxBiasTerms> gm_every{};  // update period, samples

  AxisNoise(const TriadErrorParams& t, int axis, const ErrorSwitches& on, double dt,
            const std::vector<GaussMarkovTerm>& bias, bool hold_slow_terms) {
    white = on.white_noise && t.white_noise_density[axis] > 0;
    white_sigma = t.white_noise_density[axis] / std::sqrt(dt);
    if (on.bias_instability) {
      terms = static_cast<int>(std::min<std::size_t>(bias.size(), kMaxBiasTerms));
      for (int i = 0; i < terms; ++i) {
        const double tc = bias[static_cast<std::size_t>(i)].correlation_time_s;
        const double every =
            hold_slow_terms ? std::max(1.0, std::floor(tc / (kUpdatesPerCorrelation * dt))) : 1.0;
        gm_every[i] = static_cast<std::uint32_t>(std::min(every, 1e9));
        gm_sigma[i] = bias[static_cast<std::size_t>(i)].sigma;
        gm_a[i] = std::exp(-static_cast<double>(gm_every[i]) * dt / tc);
        gm_drive[i] = gm_sigma[i] * std::sqrt(1.0 - gm_a[i] * gm_a[i]);
      }
    }
    rw = on.rate_random_walk && t.rate_random_walk[axis] > 0;
    rw_step = t.rate_random_walk[axis] * std::sqrt(dt);
  }
  /// Draws every term from its stationary distribution: a capture that begins at power-up is not
  /// special for it.
  template <class Rng>
  void start(Rng& rng, Normal& n, double* gm, std::uint32_t* left) const {
    for (int i = 0; i < terms; ++i) {
      gm[i] = gm_sigma[i] * n(rng);
      left[i] = 1;
    }
  }
  /// One sample; `gm` and `left` hold `terms` values (left = samples until the term's update).
  template <class Rng>
  double step(Rng& rng, Normal& n, double* gm, std::uint32_t* left, double& gm_sum,
              double& rw_state) const {
    double e = 0.0;
    for (int i = 0; i < terms; ++i) {
      if (--left[i] == 0) {
        left[i] = gm_every[i];
        gm[i] = gm_a[i] * gm[i] + gm_drive[i] * n(rng);
      }
      e += gm[i];
    }
    gm_sum = e;
    if (rw) {
      rw_state += rw_step * n(rng);
      e += rw_state;
    }
    if (white) e += white_sigma * n(rng);
    return e;
  }
};

}  // namespace

ImuErrorModel::ImuErrorModel(ImuErrorProfile profile, std::uint64_t seed)
    : profile_(std::move(profile)), rng_(stream(seed, 0)), seed_(seed) {
  device_ = draw_device(profile_, seed_, power_cycles_);
  for (int i = 0; i < 3; ++i) {
    gyro_bias_terms_[i] = bias_instability_terms(profile_.gyro, i);
    acc_bias_terms_[i] = bias_instability_terms(profile_.acc, i);
  }
}

void ImuErrorModel::power_cycle() {
  ++power_cycles_;
  device_ = draw_device(profile_, seed_, power_cycles_);
  gyro_state_ = {};
  acc_state_ = {};
  started_ = false;
}

Vec3 ImuErrorModel::gyro_bias_at(double element_temp_c) const {
  Vec3 b = device_.gyro_bias;
  if (profile_.enabled.temperature) {
    const double d = element_temp_c - profile_.reference_temp_c;
    for (int i = 0; i < 3; ++i) b[i] += temperature_bias(profile_.gyro, i, d);
  }
  return b;
}

Vec3 ImuErrorModel::acc_bias_at(double element_temp_c) const {
  Vec3 b = device_.acc_bias;
  if (profile_.enabled.temperature) {
    const double d = element_temp_c - profile_.reference_temp_c;
    for (int i = 0; i < 3; ++i) b[i] += temperature_bias(profile_.acc, i, d);
  }
  return b;
}

ImuReading ImuErrorModel::apply(const TrueImu& truth, double t) {
  const ErrorSwitches& on = profile_.enabled;
  Normal n;
  double dt = 1.0 / profile_.sample_rate_hz;
  // Online samples have irregular Δt, so every term is advanced every sample (no holding).
  auto noise = [&](const TriadErrorParams& triad, int axis,
                   const std::vector<GaussMarkovTerm>& bias) {
    return AxisNoise(triad, axis, on, dt, bias, /*hold_slow_terms=*/false);
  };
  std::array<std::uint32_t, kMaxBiasTerms> left{};
  if (!started_) {
    element_temp_c_ = truth.temp_c;
    for (int i = 0; i < 3; ++i) {
      noise(profile_.gyro, i, gyro_bias_terms_[i])
          .start(rng_, n, gyro_state_.bias_terms[i].data(), left.data());
      noise(profile_.acc, i, acc_bias_terms_[i])
          .start(rng_, n, acc_state_.bias_terms[i].data(), left.data());
    }
    started_ = true;
  } else {
    dt = t - last_t_;
    if (!(dt > 0)) dt = 1e-9;
    element_temp_c_ = profile_.thermal_lag_s > 0
                          ? element_temp_c_ + (truth.temp_c - element_temp_c_) *
                                                  (1.0 - std::exp(-dt / profile_.thermal_lag_s))
                          : truth.temp_c;
  }
  last_t_ = t;

  ImuReading r;
  r.temp_c = truth.temp_c;
  r.gyr = device_.gyro_matrix * truth.gyr + gyro_bias_at(element_temp_c_);
  r.acc = device_.acc_matrix * truth.acc + acc_bias_at(element_temp_c_);
  for (int i = 0; i < 3; ++i) {
    left.fill(1);
    r.gyr[i] += noise(profile_.gyro, i, gyro_bias_terms_[i])
                    .step(rng_, n, gyro_state_.bias_terms[i].data(), left.data(),
                          gyro_state_.gauss_markov[i], gyro_state_.random_walk[i]);
    left.fill(1);
    r.acc[i] += noise(profile_.acc, i, acc_bias_terms_[i])
                    .step(rng_, n, acc_state_.bias_terms[i].data(), left.data(),
                          acc_state_.gauss_markov[i], acc_state_.random_walk[i]);
  }
  return r;
}

std::vector<double> ImuErrorModel::filter_tap_offsets() const {
  std::vector<double> taps{0.0};
  if (profile_.enabled.filter) {
    for (int k = 1; k < profile_.filter_taps; ++k) taps.push_back(-k / profile_.internal_rate_hz);
  }
  return taps;
}

double ImuErrorModel::draw_jitter() {
  if (!profile_.enabled.jitter || profile_.sample_jitter_s <= 0) return 0.0;
  Normal n;
  return profile_.sample_jitter_s * n(rng_);
}

ImuReading ImuErrorModel::sample(const std::function<TrueImu(double)>& truth_at, double t) {
  const double ts = t + draw_jitter();
  const std::vector<double> taps = filter_tap_offsets();
  TrueImu avg = truth_at(ts + taps[0]);
  if (taps.size() > 1) {
    for (std::size_t k = 1; k < taps.size(); ++k) {
      const TrueImu tk = truth_at(ts + taps[k]);
      avg.gyr += tk.gyr;
      avg.acc += tk.acc;
    }
    avg.gyr /= static_cast<double>(taps.size());
    avg.acc /= static_cast<double>(taps.size());
  }
  return apply(avg, t);
}

// ---- batch -----------------------------------------------------------------------------------

double apply_device_output_stage(double value, const TriadErrorParams& triad) {
  const double limit = std::min(8191.0, std::floor(triad.range / triad.lsb + 0.5));
  const double counts = std::clamp(std::round(value / triad.lsb), -limit, limit);
  return counts * triad.lsb;
}

std::vector<double> generate_stationary_channel(const ImuErrorProfile& profile, ImuChannel channel,
                                                const StationaryCaptureOptions& o) {
  const double rate = o.rate_hz > 0 ? o.rate_hz : profile.sample_rate_hz;
  const auto samples = static_cast<std::size_t>(std::floor(o.seconds * rate));
  const int c = static_cast<int>(channel);
  const bool is_gyro = c < 3;
  const int axis = c % 3;
  const TriadErrorParams& triad = is_gyro ? profile.gyro : profile.acc;
  const DeviceErrors dev = draw_device(profile, o.seed, 0);
  const Eigen::Matrix3d& m = is_gyro ? dev.gyro_matrix : dev.acc_matrix;
  const Vec3& truth = is_gyro ? o.angular_rate : o.specific_force;
  double constant = m.row(axis).dot(truth) + (is_gyro ? dev.gyro_bias : dev.acc_bias)[axis];
  if (profile.enabled.temperature) {
    constant += temperature_bias(triad, axis, o.temp_c - profile.reference_temp_c);
  }

  std::mt19937_64 rng = stream(o.seed, kBatchStream, static_cast<std::uint64_t>(c));
  Normal n;
  const AxisNoise noise(triad, axis, profile.enabled, 1.0 / rate,
                        bias_instability_terms(triad, axis), /*hold_slow_terms=*/true);
  std::array<double, kMaxBiasTerms> gm{};
  std::array<std::uint32_t, kMaxBiasTerms> left{};
  noise.start(rng, n, gm.data(), left.data());
  double gm_sum = 0.0, rw = 0.0;
  std::vector<double> out(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    out[k] = constant + noise.step(rng, n, gm.data(), left.data(), gm_sum, rw);
  }
  if (o.device_output_stage) {
    const double inv_lsb = 1.0 / triad.lsb;
    const double limit = std::min(8191.0, std::floor(triad.range * inv_lsb + 0.5));
    for (double& v : out) v = std::clamp(std::round(v * inv_lsb), -limit, limit) * triad.lsb;
  }
  return out;
}

StationaryCapture generate_stationary_capture(const ImuErrorProfile& profile,
                                              const StationaryCaptureOptions& o) {
  StationaryCapture cap;
  cap.rate_hz = o.rate_hz > 0 ? o.rate_hz : profile.sample_rate_hz;
  cap.device = draw_device(profile, o.seed, 0);
  const unsigned workers = std::max(1u, std::min(6u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      for (unsigned c = w; c < 6; c += workers) {
        cap.channel[c] = generate_stationary_channel(profile, static_cast<ImuChannel>(c), o);
      }
    });
  }
  for (auto& th : pool) th.join();
  cap.samples = cap.channel[0].size();
  return cap;
}

double gauss_markov_sigma_for_bias_instability(double b) {
  // Peak over x = τ/T of AVAR/σ² = (2/x)·[1 − (3 − 4e^(−x) + e^(−2x))/(2x)] (first-order
  // Gauss–Markov, IEEE Std 952 Annex C); found once by golden-section search.
  static const double peak = [] {
    auto f = gauss_markov_avar_unit;
    double lo = 0.5, hi = 5.0;
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int i = 0; i < 100; ++i) {
      const double a = hi - g * (hi - lo), c = lo + g * (hi - lo);
      if (f(a) > f(c))
        hi = c;
      else
        lo = a;
    }
    return std::sqrt(f(0.5 * (lo + hi)));
  }();
  return 0.664 * b / peak;
}

std::vector<GaussMarkovTerm> bias_instability_terms(const TriadErrorParams& t, int axis) {
  const double b = t.bias_instability[axis];
  if (!(b > 0)) return {};
  if (t.bias_model == TriadErrorParams::BiasModel::kGaussMarkov) {
    return {{t.bias_correlation_time_s, gauss_markov_sigma_for_bias_instability(b)}};
  }
  // One term per decade from 0.1 τmin to 3 τmax: a process's Allan variance rises as τ/T below
  // T and falls as T/τ above it, so terms beyond the band's ends keep its edges from sagging
  // (one per decade is flat within ±2 %; denser spacing is not flatter).
  const double lo = 0.1 * t.flicker_tau_min_s;
  const double hi = 3.0 * t.flicker_tau_max_s;
  const int n = std::clamp(static_cast<int>(std::ceil(std::log10(hi / lo))) + 1, 2, kMaxBiasTerms);
  std::vector<GaussMarkovTerm> terms(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    terms[static_cast<std::size_t>(i)].correlation_time_s =
        lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
  }
  // Equal variances: the summed Allan variance (unit σ per term), geometric mean over the band,
  // is scaled to (0.664·B)².
  constexpr int kProbes = 200;
  double log_sum = 0.0;
  for (int k = 0; k < kProbes; ++k) {
    const double tau = t.flicker_tau_min_s * std::pow(t.flicker_tau_max_s / t.flicker_tau_min_s,
                                                      static_cast<double>(k) / (kProbes - 1));
    double avar = 0.0;
    for (const GaussMarkovTerm& g : terms)
      avar += gauss_markov_avar_unit(tau / g.correlation_time_s);
    log_sum += std::log(avar);
  }
  const double unit_avar = std::exp(log_sum / kProbes);
  const double sigma = 0.664 * b / std::sqrt(unit_avar);
  for (GaussMarkovTerm& g : terms) g.sigma = sigma;
  return terms;
}

double theoretical_allan_deviation(const TriadErrorParams& t, int axis, double tau) {
  const double n = t.white_noise_density[axis];
  const double k = t.rate_random_walk[axis];
  double avar = n * n / tau + k * k * tau / 3.0;
  for (const GaussMarkovTerm& g : bias_instability_terms(t, axis)) {
    avar += g.sigma * g.sigma * gauss_markov_avar_unit(tau / g.correlation_time_s);
  }
  return std::sqrt(avar);
}

}  // namespace armtrack::sim
