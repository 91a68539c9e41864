#include "armtrack/sim/hinge_chain.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <random>

namespace armtrack::sim {
namespace {

constexpr double kG = 9.81;
/// Components of each smooth random signal: a sum of sines with periods between 1.5 and 8 s.
constexpr int kTerms = 4;

struct Signal {
  std::array<double, kTerms> amp{}, freq{}, phase{};
  double operator()(double t) const {
    double v = 0;
    for (int i = 0; i < kTerms; ++i)
      v += amp[i] * std::sin(2 * std::numbers::pi * freq[i] * t + phase[i]);
    return v;
  }
};

Signal make_signal(std::mt19937_64& rng, double amplitude) {
  std::uniform_real_distribution<double> f(1.0 / 8.0, 1.0 / 1.5), ph(0, 2 * std::numbers::pi),
      a(0.5, 1.0);
  Signal s;
  double total = 0;
  for (int i = 0; i < kTerms; ++i) {
    s.amp[i] = a(rng);
    total += s.amp[i];
    s.freq[i] = f(rng);
    s.phase[i] = ph(rng);
  }
  for (auto& v : s.amp) v *= amplitude / total;
  return s;
}

struct Chain {
  HingeChainParams p;
  Signal yaw, pitch, roll, hinge, sx, sy, sz;
  double hinge_mid = 0.8;

  /// Motion weight: 0 while still at the start, easing in over one second.
  double weight(double t) const {
    const double u = std::clamp(t - p.still_start_s, 0.0, 1.0);
    return p.motion_scale * u * u * (3 - 2 * u);
  }
  Quat upper(double t) const {
    const double w = weight(t);
    // Arm hanging, swinging forward/sideways and turning about the vertical.
    return (quat_about_z(w * yaw(t)) * quat_from_rotvec(Vec3(w * pitch(t), w * roll(t), 0)))
        .normalized();
  }
  double angle(double t) const { return hinge_mid + weight(t) * hinge(t); }
  Quat fore(double t) const {
    return (upper(t) * quat_from_rotvec(Vec3(angle(t), 0, 0))).normalized();
  }
  Vec3 root(double t) const { return weight(t) * Vec3(sx(t), sy(t), sz(t)); }
  Vec3 upper_pos(double t) const { return root(t) + upper(t) * p.upper_sensor_m; }
  Vec3 fore_pos(double t) const {
    return root(t) + upper(t) * Vec3(0, 0, -p.upper_length_m) + fore(t) * p.fore_sensor_m;
  }
};

Vec3 rate(const Quat& a, const Quat& b, double h) {
  return rotvec_from_quat((a.conjugate() * b).normalized()) / h;
}

}  // namespace

std::vector<HingeChainSample> hinge_chain_session(const HingeChainParams& params) {
  std::mt19937_64 rng(params.seed);
  Chain c;
  c.p = params;
  c.yaw = make_signal(rng, 1.2);
  c.pitch = make_signal(rng, 0.9);
  c.roll = make_signal(rng, 0.5);
  c.hinge = make_signal(rng, params.hinge_amplitude);
  c.sx = make_signal(rng, params.sway_m);
  c.sy = make_signal(rng, params.sway_m);
  c.sz = make_signal(rng, 0.5 * params.sway_m);
  std::normal_distribution<double> n01(0, 1);
  const auto noise = [&](double density) {
    const double s = density * std::sqrt(params.rate_hz);
    // Sequenced z, y, x (as gcc evaluated the three arguments; their order is the compiler's).
    const double z = s * n01(rng);
    const double y = s * n01(rng);
    return Vec3(s * n01(rng), y, z);
  };
  const auto count = static_cast<std::size_t>(params.duration_s * params.rate_hz);
  std::vector<HingeChainSample> out(count);
  const double h = 1e-4, ha = 1e-3;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / params.rate_hz;
    HingeChainSample& s = out[i];
    s.t = t;
    s.hinge = c.angle(t);
    const Quat su = c.upper(t) * params.upper_mounting;
    const Quat sf = c.fore(t) * params.fore_mounting;
    s.upper_sensor = su;
    s.fore_sensor = sf;
    s.upper_gyr =
        rate(c.upper(t - h) * params.upper_mounting, c.upper(t + h) * params.upper_mounting, 2 * h);
    s.fore_gyr =
        rate(c.fore(t - h) * params.fore_mounting, c.fore(t + h) * params.fore_mounting, 2 * h);
    const Vec3 g(0, 0, kG);
    const Vec3 au = (c.upper_pos(t + ha) - 2 * c.upper_pos(t) + c.upper_pos(t - ha)) / (ha * ha);
    const Vec3 af = (c.fore_pos(t + ha) - 2 * c.fore_pos(t) + c.fore_pos(t - ha)) / (ha * ha);
    s.upper_acc = su.conjugate() * (au + g);
    s.fore_acc = sf.conjugate() * (af + g);
    s.upper_gyr += params.upper_gyro_bias + noise(params.gyro_noise);
    s.fore_gyr += params.fore_gyro_bias + noise(params.gyro_noise);
    s.upper_acc += noise(params.acc_noise);
    s.fore_acc += noise(params.acc_noise);
  }
  return out;
}

}  // namespace armtrack::sim
