#include "armtrack/sim/cable_foreign.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace armtrack::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

double gauss(std::mt19937_64& rng) {
  return std::normal_distribution<double>(0.0, 1.0)(rng);
}

/// x reflected into [lo, hi].
double reflect(double x, double lo, double hi) {
  if (hi <= lo) return lo;
  for (int i = 0; i < 8 && (x < lo || x > hi); ++i) x = x < lo ? 2 * lo - x : 2 * hi - x;
  return std::clamp(x, lo, hi);
}

}  // namespace

ForeignCableParams ForeignCableParams::draw(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull ^ 0xF0E1D2C3ull);
  ForeignCableParams p;
  p.stroke_mm = uniform(rng, 100.0, 150.0);
  static const int kBits[] = {9, 10, 10, 11};
  p.adc_bits = kBits[std::uniform_int_distribution<int>(0, 3)(rng)];
  p.direction = uniform(rng, 0, 1) < 0.5 ? 1 : -1;
  p.rest_mm = p.direction > 0 ? uniform(rng, 15.0, 40.0) : p.stroke_mm - uniform(rng, 15.0, 40.0);
  p.gain_error = uniform(rng, -0.002, 0.002);
  p.bow = uniform(rng, -0.0008, 0.0008);
  p.noise_lsb = uniform(rng, 0.2, 1.2);
  p.spike_rate = uniform(rng, 0, 1) < 0.5 ? 0.0 : uniform(rng, 0.0, 0.002);
  p.spike_mm = uniform(rng, 5.0, 30.0);
  p.temp_drift_mm = uniform(rng, -0.8, 0.8);
  p.temp_tau_s = uniform(rng, 100.0, 600.0);
  p.backlash_mm = uniform(rng, 0.0, 0.2);
  p.rest_step_mm = uniform(rng, 0.3, 1.2);
  p.rest_span_mm = uniform(rng, 1.5, 3.0);
  p.rest_shift_probability = uniform(rng, 0.4, 1.0);
  p.open_slip_rate = uniform(rng, 0.0, 0.05);
  p.open_slip_mm = uniform(rng, 0.2, 0.8);
  p.stretch_per_mm = uniform(rng, 0.0, 0.003);
  p.creep_mm = uniform(rng, 0.0, 0.3);
  p.creep_tau_s = uniform(rng, 3.0, 15.0);
  return p;
}

std::string ForeignCableParams::summary() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "%d-bit/%.0fmm (%.3f mm/LSB) dir %+d noise %.2f LSB spikes %.4f/sample drift "
                "%+.2f mm play %.2f mm rest walk %.2f mm in %.1f mm (p %.2f) slips %.3f/s "
                "stretch %.4f creep %.2f mm bow %+.4f gain %+.4f",
                adc_bits, stroke_mm, stroke_mm / std::ldexp(1.0, adc_bits), direction, noise_lsb,
                spike_rate, temp_drift_mm, backlash_mm, rest_step_mm, rest_span_mm,
                rest_shift_probability, open_slip_rate, stretch_per_mm, creep_mm, bow,
                gain_error);
  return b;
}

ForeignCableParams ForeignCableParams::with_stroke_at_most(double max_stroke_mm) const {
  ForeignCableParams p = *this;
  if (p.stroke_mm <= max_stroke_mm) return p;
  if (p.direction < 0) p.rest_mm -= p.stroke_mm - max_stroke_mm;
  p.stroke_mm = max_stroke_mm;
  p.rest_mm = std::clamp(p.rest_mm, 0.0, p.stroke_mm);
  return p;
}

ForeignCableModel::ForeignCableModel(const ForeignCableParams& p, std::uint64_t seed)
    : p_(p), rng_(seed ^ 0x5EED0F0E1Cull), rest_mm_(p.rest_mm), carrier_(0.5 * p.backlash_mm) {}

double ForeignCableModel::reading_mm(double t, double cable_pull_mm) {
  const double dt = std::max(0.0, t - last_t_);
  last_t_ = t;
  const double pull = std::isfinite(cable_pull_mm) ? std::max(0.0, cable_pull_mm) : 0.0;
  const double lo = p_.rest_mm - 0.5 * p_.rest_span_mm, hi = p_.rest_mm + 0.5 * p_.rest_span_mm;

  // Every sample draws the same random numbers whatever the parameters, so that switching one
  // error source off leaves the others' draws as they were.
  const double r_event = uniform(rng_, 0, 1), r_size = gauss(rng_);
  const double r_spike = uniform(rng_, 0, 1), r_spike_len = uniform(rng_, 0, 1);
  const double r_spike_sign = uniform(rng_, 0, 1), r_spike_size = uniform(rng_, 0.2, 1.0);
  const double r_noise = gauss(rng_);
  // The magnet settles elsewhere just before the hook is fully closed (sometimes not at all).
  if (pull > 1.0) {
    was_open_ = true;
    // Abrupt slips of the magnet along the cable while it is under tension.
    if (r_event < p_.open_slip_rate * dt) rest_mm_ = reflect(rest_mm_ + p_.open_slip_mm * r_size, lo, hi);
  } else if (pull < 0.3 && was_open_) {
    was_open_ = false;
    if (r_event < p_.rest_shift_probability) {
      rest_mm_ = reflect(rest_mm_ + p_.rest_step_mm * r_size, lo, hi);
    }
  }
  // Cable at the sensor: stretch under the elastics' tension plus viscoelastic creep.
  const double creep_target = p_.creep_mm * pull / 30.0;
  creep_ += (creep_target - creep_) * (1.0 - std::exp(-dt / std::max(p_.creep_tau_s, 1e-3)));
  const double at_sensor = pull * (1.0 + p_.stretch_per_mm) + creep_;
  // The magnet carrier has play on the cable: it moves only once the cable has taken it up.
  const double half = 0.5 * p_.backlash_mm;
  if (at_sensor > carrier_ + half) carrier_ = at_sensor - half;
  if (at_sensor < carrier_ - half) carrier_ = at_sensor + half;
  const double magnet = rest_mm_ + p_.direction * carrier_;

  // The sensor: non-linearity, warm-up drift, noise, glitches, then the ADC.
  const double u = std::clamp(magnet / p_.stroke_mm, 0.0, 1.0);
  double e = magnet + 4.0 * p_.bow * p_.stroke_mm * u * (1.0 - u) +
             p_.temp_drift_mm * (1.0 - std::exp(-t / std::max(p_.temp_tau_s, 1e-3)));
  if (spike_left_ == 0 && r_spike < p_.spike_rate) {
    spike_left_ = r_spike_len < 0.7 ? 1 : 2;
    spike_ = (r_spike_sign < 0.5 ? -1 : 1) * r_spike_size * p_.spike_mm;
  }
  if (spike_left_ > 0) {
    e += spike_;
    --spike_left_;
  }
  const double full = std::ldexp(1.0, p_.adc_bits);
  const double step = p_.stroke_mm / full;
  const double counts = std::clamp(std::round(e / step + p_.noise_lsb * r_noise), 0.0, full - 1);
  return counts * step * (1.0 + p_.gain_error);
}

// ---- opening patterns ------------------------------------------------------------------------

namespace {

struct Key {
  double t, mm;
};

class PatternBuilder {
 public:
  explicit PatternBuilder(std::uint64_t seed) : rng_(seed * 0xD1B54A32D192ED03ull + 7) {}
  double u(double lo, double hi) { return uniform(rng_, lo, hi); }
  double now() const { return keys_.back().t; }
  void to(double mm, double seconds) { keys_.push_back({now() + seconds, mm}); }
  /// To a random opening in [lo, hi] mm over a random time in [t_lo, t_hi] s. The two draws are
  /// sequenced here (time first): as two arguments of to() their order would be the compiler's
  /// (gcc and clang differ), and so would every pattern.
  void to_random(double lo, double hi, double t_lo, double t_hi) {
    const double seconds = u(t_lo, t_hi);
    to(u(lo, hi), seconds);
  }
  void hold(double seconds) { to(keys_.back().mm, seconds); }

  void event() {
    switch (std::uniform_int_distribution<int>(0, 6)(rng_)) {
      case 0:  // closed rest
        hold(u(0.5, 4.0));
        break;
      case 1:  // a small opening held for seconds
        to_random(5, 15, 0.3, 0.8);
        hold(u(2, 6));
        to(0, u(0.3, 0.6));
        break;
      case 2:  // fast grasp of an object and release
        to_random(40, 75, 0.12, 0.25);
        hold(u(0.2, 0.8));
        to_random(20, 35, 0.1, 0.2);
        hold(u(1, 3));
        to_random(45, 70, 0.15, 0.3);
        to(0, u(0.15, 0.3));
        break;
      case 3:  // partial closes
        to_random(50, 70, 0.4, 0.7);
        hold(u(0.3, 1));
        to_random(8, 25, 0.4, 0.7);
        hold(u(1, 3));
        to_random(30, 50, 0.3, 0.6);
        hold(u(0.3, 1));
        to(0, u(0.3, 0.6));
        break;
      case 4:  // long hold open
        to_random(20, 60, 0.4, 0.8);
        hold(u(5, 20));
        to(0, u(0.3, 0.7));
        break;
      case 5: {  // a tremor while open: direction reversals at 3–6 Hz
        const double mid = u(15, 40), amp = u(0.5, 2.0), half_period = 0.5 / u(3, 6);
        to(mid, u(0.3, 0.6));
        const int n = static_cast<int>(u(2, 5) / half_period);
        for (int i = 0; i < n; ++i) to(mid + (i % 2 ? -amp : amp), half_period);
        to(mid, half_period);
        to(0, u(0.3, 0.6));
        break;
      }
      default:  // slow opening and closing
        to_random(30, 60, 1.5, 3);
        hold(u(0.5, 2));
        to(0, u(1.5, 3));
        break;
    }
    hold(u(0.3, 2.0));  // closed between events
  }

  std::vector<Key> keys_{{0.0, 0.0}};

 private:
  std::mt19937_64 rng_;
};

}  // namespace

std::vector<double> foreign_hook_pattern(std::uint64_t seed, double seconds, double rate_hz) {
  PatternBuilder b(seed);
  b.hold(2.0);  // the session starts closed
  while (b.now() < seconds) b.event();
  const std::size_t n = static_cast<std::size_t>(std::max(0.0, seconds * rate_hz));
  std::vector<double> out(n);
  std::size_t i = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    while (i + 1 < b.keys_.size() && b.keys_[i].t <= t) ++i;
    const Key& a = b.keys_[i - 1];
    const Key& c = b.keys_[i];
    const double tau = c.t > a.t ? std::clamp((t - a.t) / (c.t - a.t), 0.0, 1.0) : 1.0;
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);  // minimum jerk
    out[k] = std::max(0.0, a.mm + (c.mm - a.mm) * s);
  }
  return out;
}

}  // namespace armtrack::sim
