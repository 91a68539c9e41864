#include "armtrack/fusion/heading_kf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::fusion {

using units::deg_to_rad;

HeadingKfCoefficients heading_kf_coefficients(const HeadingKfParams& p, double ts) {
  auto sq = [](double x) { return x * x; };
  HeadingKfCoefficients c;
  c.q = sq(deg_to_rad(p.rw_dps)) * ts;
  c.qd = sq(deg_to_rad(p.drift_rw)) * ts;
  c.r0 = sq(deg_to_rad(p.mag_sigma_deg));
  c.r_scale = p.mag_ref_rate_hz > 0 ? 1.0 / (ts * p.mag_ref_rate_hz) : 1.0;
  c.pdd0 = std::pow(deg_to_rad(p.drift_sigma_init_dps), 2);
  return c;
}

void heading_kf_update(const VqfParams& p, const VqfCoefficients& c, double mag_heading,
                       const Vec3& m_earth, VqfState& s) {
  // Floor of the horizontal field relative to the total (a near-vertical field has no heading).
  constexpr double kMinHorizontalFraction = 1e-3;
  const HeadingKfParams& hp = p.heading;
  HeadingKfState& h = s.heading;
  const double ts = c.ts;
  // Prediction: what makes the strapdown heading drift since the last sample.
  if (hp.drift_rw > 0) {
    // x = [δ, d], δ_k+1 = δ_k − m·Ts·d_k (the 6-D heading drifts by d, δ compensates) with m = 1 in
    // motion; P ← F P Fᵀ + Q.
    const double f = s.rest_detected ? 0.0 : -ts;
    h.p += 2 * f * h.pd + f * f * h.pdd;
    h.pd += f * h.pdd;
    h.pdd += c.heading.qd;
    s.delta = wrap_pi(s.delta + f * h.drift);
    if (hp.drift_tau > 0) {
      const double a = 1.0 - ts / hp.drift_tau;
      h.drift *= a;
      h.pd *= a;
      h.pdd *= a * a;
    }
  }
  h.p += c.heading.q;
  const double innovation = wrap_pi(mag_heading - s.delta);

  bool use = true;
  double r = c.heading.r0;
  if (p.mag_dist_rejection) {
    h.mag_t += ts;
    if (s.mag_dist_detected && h.mag_t > hp.init_time) {
      if (s.mag_reject_t <= p.mag_max_rejection_time) {
        s.mag_reject_t += ts;
        use = false;
      } else {
        r *= p.mag_rejection_factor * p.mag_rejection_factor;
      }
    } else {
      s.mag_reject_t = std::max(s.mag_reject_t - p.mag_rejection_factor * ts, 0.0);
    }
    if (hp.dist_gain > 0 && s.mag_ref_norm > 0) {
      // A disturbance vector d turns the horizontal field by up to |d_h|/|B_h|; norm and dip show
      // its components along and across the field, the one perpendicular to both is assumed alike.
      const Eigen::Vector2d& nd = s.last_norm_dip;
      const double bh =
          std::max(std::hypot(m_earth.x(), m_earth.y()), kMinHorizontalFraction * nd.x());
      const double dev2 = std::pow(nd.x() - s.mag_ref_norm, 2) +
                          std::pow(s.mag_ref_norm * (nd.y() - s.mag_ref_dip), 2);
      r += hp.dist_gain * hp.dist_gain * dev2 / (bh * bh);
    }
  }
  r *= c.heading.r_scale;
  h.r = use ? r : std::numeric_limits<double>::infinity();
  if (p.mag_delay.estimate && use && !s.mag_dist_detected) {
    const double wz = ((s.acc_quat * s.gyr_quat) * s.last_gyr_nb).z();
    mag_delay_update(p.mag_delay, ts, innovation, wz, s.mag_delay);
  }
  if (use) {
    const double sum = h.p + r;
    const double k = h.p / sum;
    s.delta = wrap_pi(s.delta + k * innovation);
    if (hp.drift_rw > 0) {
      const double kd = h.pd / sum;
      const double dmax = deg_to_rad(hp.drift_max_dps);
      h.drift = std::clamp(h.drift + kd * innovation, -dmax, dmax);
      h.pdd -= kd * h.pd;
      h.pd -= k * h.pd;
    }
    h.p *= 1.0 - k;
  }
}

}  // namespace armtrack::fusion
