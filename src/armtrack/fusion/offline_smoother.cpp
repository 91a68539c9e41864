#include "armtrack/fusion/offline_smoother.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/lowpass.hpp"

namespace armtrack::fusion {
namespace {

struct BiasTrack {
  std::vector<Vec3> bias, scale;
  std::vector<Eigen::Matrix3d> cov, scale_cov;
  std::vector<Quat> quat;           ///< the online estimate (kept for the heading of 9-D runs)
  std::vector<double> heading_var;  ///< rad², its heading variance (heading.enabled), else empty
};

/// Runs the online filter over the series (backwards with negated gyro when `reverse`), recording
/// the bias estimate and covariance per sample in forward time.
BiasTrack bias_pass(const VqfParams& p, const ImuSeries& s, bool use_mag, bool reverse) {
  const std::size_t n = s.size();
  BiasTrack out;
  out.bias.resize(n);
  out.cov.resize(n);
  out.scale.resize(n);
  out.scale_cov.resize(n);
  out.quat.resize(n);
  if (p.heading.enabled && use_mag) out.heading_var.resize(n);
  Vqf f(p, s.rate_hz);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = reverse ? n - 1 - k : k;
    const Vec3 g = reverse ? Vec3(-s.gyr[i]) : s.gyr[i];
    f.update(g, s.acc[i], use_mag ? &s.mag[i] : nullptr);
    out.bias[i] = reverse ? Vec3(-f.gyro_bias()) : f.gyro_bias();
    out.cov[i] = f.gyro_bias_cov();
    out.scale[i] = f.gyro_scale();
    out.scale_cov[i] = f.gyro_scale_cov();
    out.quat[i] = f.quat();
    if (!out.heading_var.empty()) out.heading_var[i] = f.heading_var();
  }
  return out;
}

/// Zero-phase second-order Butterworth low-pass of a vector series (forward, then backward).
void filtfilt(std::vector<Vec3>& x, double tau, double ts) {
  const auto c = ButterworthCoeffs::from_tau(tau, ts);
  LowPass<3> lp;
  for (auto& v : x) lp.step(c, v);
  lp.reset();
  for (auto it = x.rbegin(); it != x.rend(); ++it) lp.step(c, *it);
}

/// Weighted two-sided exponential average (normalised convolution): out_i = Σ w_j x_j k(i−j) / Σ
/// w_j k(i−j) with k(d) = exp(−|d|·ts/τ). Where all weights are 0 the input is returned unchanged.
template <class V>
std::vector<V> weighted_two_sided(const std::vector<V>& x, const std::vector<double>& w, double tau,
                                  double ts) {
  const std::size_t n = x.size();
  const double a = std::exp(-ts / tau);
  std::vector<V> fx(n);
  std::vector<double> fw(n);
  V acc_x = V::Zero();
  double acc_w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    acc_x = a * acc_x + w[i] * x[i];
    acc_w = a * acc_w + w[i];
    fx[i] = acc_x;
    fw[i] = acc_w;
  }
  acc_x = V::Zero();
  acc_w = 0;
  std::vector<V> out(n);
  for (std::size_t k = n; k-- > 0;) {
    // The backward sum excludes sample k so that it is not counted twice.
    const V sx = fx[k] + acc_x;
    const double sw = fw[k] + acc_w;
    out[k] = sw > 1e-300 ? V(sx / sw) : x[k];
    acc_x = a * (acc_x + w[k] * x[k]);
    acc_w = a * (acc_w + w[k]);
  }
  return out;
}

}  // namespace

VqfParams smoother_online_params() {
  VqfParams p = armtrack_params();
  p.heading.rw_dps = 0.006;
  return p;
}

std::vector<std::string> offline_names() {
  return {"armtrack-offline"};
}

BatchResult smooth(const std::string& name, const ImuSeries& series, bool use_mag,
                   const Progress& progress) {
  if (name == "armtrack-offline") {
    SmootherParams p;
    p.online = with_sensor_noise(p.online, series.noise, series.rate_hz);
    return smooth(p, series, use_mag, progress);
  }
  throw UsageError("unknown offline estimator '" + name + "'");
}

BatchResult smooth(const SmootherParams& p, const ImuSeries& s, bool use_mag_in,
                   const Progress& progress) {
  const std::size_t n = s.size();
  const double ts = 1.0 / s.rate_hz;
  const bool use_mag = use_mag_in && s.mag.size() == n;
  BatchResult out;
  out.quat.resize(n);
  out.gyro_bias.resize(n);
  if (n == 0) return out;
  auto report = [&](double f) {
    if (progress) progress(f);
  };

  // 1. Two-filter bias smoothing.
  const BiasTrack fwd = bias_pass(p.online, s, use_mag, false);
  report(0.3);
  const BiasTrack bwd = bias_pass(p.online, s, use_mag, true);
  report(0.6);
  auto fuse = [](const Vec3& xf, const Eigen::Matrix3d& pf, const Vec3& xb,
                 const Eigen::Matrix3d& pb) {
    const Eigen::Matrix3d inf_f = pf.inverse();
    const Eigen::Matrix3d inf_b = pb.inverse();
    return Vec3((inf_f + inf_b).ldlt().solve(inf_f * xf + inf_b * xb));
  };
  const bool scale = p.online.gyro_scale.enabled;
  std::vector<Vec3> gyro_scale(n, Vec3::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    out.gyro_bias[i] = fuse(fwd.bias[i], fwd.cov[i], bwd.bias[i], bwd.cov[i]);
    if (scale) gyro_scale[i] = fuse(fwd.scale[i], fwd.scale_cov[i], bwd.scale[i], bwd.scale_cov[i]);
  }

  // 2. Strapdown integration.
  std::vector<Quat> qg(n);
  Quat q = Quat::Identity();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 w = (s.gyr[i] - out.gyro_bias[i]).cwiseProduct(Vec3::Ones() + gyro_scale[i]);
    q = (q * quat_from_rotvec(w * ts)).normalized();
    qg[i] = q;
  }

  // 3. Inclination from the zero-phase low-passed accelerometer in the strapdown frame.
  std::vector<Vec3> acc_g(n);
  for (std::size_t i = 0; i < n; ++i) {
    acc_g[i] = qg[i] * s.acc[i];
  }
  filtfilt(acc_g, p.tau_acc, ts);
  for (std::size_t i = 0; i < n; ++i) {
    const Quat c = Quat::FromTwoVectors(acc_g[i], Vec3::UnitZ());
    out.quat[i] = (c * qg[i]).normalized();
  }
  report(0.8);

  // 4. Heading: the online filter's magnetometer heading (with its disturbance rejection), from the
  //    forward and the backward pass, relative to the smoothed 6-D estimate; each pass weighted by
  //    how long it has had to converge, then averaged with a two-sided window.
  if (use_mag) {
    std::vector<Eigen::Vector2d> dir(n);
    std::vector<double> w(n, 1.0);
    const double t_end = (n - 1) * ts;
    // With the adaptive heading filter each pass knows its heading variance (it grows while the
    // field is rejected and after the start): inverse-variance weights. Otherwise the convergence
    // of the fixed-gain filter since its start.
    const bool var = !fwd.heading_var.empty();
    for (std::size_t i = 0; i < n; ++i) {
      const double t = i * ts;
      const double wf = var ? 1.0 / std::max(fwd.heading_var[i], 1e-12)
                            : 1e-6 + 1.0 - std::exp(-t / p.online.tau_mag);
      const double wb = var ? 1.0 / std::max(bwd.heading_var[i], 1e-12)
                            : 1e-6 + 1.0 - std::exp(-(t_end - t) / p.online.tau_mag);
      const double hf = heading_error_signed(fwd.quat[i], out.quat[i]);
      const double hb = heading_error_signed(bwd.quat[i], out.quat[i]);
      dir[i] = Eigen::Vector2d(wf * std::cos(hf) + wb * std::cos(hb),
                               wf * std::sin(hf) + wb * std::sin(hb)) /
               (wf + wb);
    }
    const auto avg = weighted_two_sided(dir, w, p.tau_mag, ts);
    for (std::size_t i = 0; i < n; ++i) {
      const double delta = std::atan2(avg[i].y(), avg[i].x());
      out.quat[i] = (quat_about_z(delta) * out.quat[i]).normalized();
    }
  }
  report(1.0);
  return out;
}

}  // namespace armtrack::fusion
