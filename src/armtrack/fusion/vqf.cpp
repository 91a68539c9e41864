#include "armtrack/fusion/vqf.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"

namespace armtrack::fusion {

using units::deg_to_rad;

double wrap_pi(double a) {
  if (a > units::kPi) return a - 2 * units::kPi;
  if (a < -units::kPi) return a + 2 * units::kPi;
  return a;
}

VqfParams vqf_params() {
  return VqfParams{};
}

VqfCoefficients::VqfCoefficients(const VqfParams& p, double rate_hz) : ts(1.0 / rate_hz) {
  // °/s by which the bias uncertainty grows back per bias_forgetting_time (VQF's definition).
  constexpr double kBiasForgettingDps = 0.1;
  constexpr double kPerUnit = 1.0 / kBiasCovUnitDps;  // °/s → covariance units
  acc_lp = ButterworthCoeffs::from_tau(p.tau_acc, ts);
  rest_lp = ButterworthCoeffs::from_tau(p.rest_filter_tau, ts);
  mag_norm_dip = ButterworthCoeffs::from_tau(p.mag_current_tau, ts);
  k_mag = gain_from_tau(p.tau_mag, ts);
  k_mag_ref = gain_from_tau(p.mag_ref_tau, ts);
  auto sq = [](double x) { return x * x; };
  bias_p0 = sq(p.bias_sigma_init_dps * kPerUnit);
  bias_v = sq(kBiasForgettingDps * kPerUnit) * ts / p.bias_forgetting_time;
  const double p_motion = sq(p.bias_sigma_motion_dps * kPerUnit);
  bias_motion_w = sq(p_motion) / bias_v + p_motion;
  // The vertical weight's divisor is floored so that a factor of 0 does not divide by zero.
  constexpr double kMinVerticalFactor = 1e-10;
  bias_vertical_w = bias_motion_w / std::max(p.bias_vertical_forgetting_factor, kMinVerticalFactor);
  const double p_rest = sq(p.bias_sigma_rest_dps * kPerUnit);
  bias_rest_w = sq(p_rest) / bias_v + p_rest;
  rest_th_gyr2 = sq(deg_to_rad(p.rest_th_gyr_dps));
  scale_p0 = sq(p.gyro_scale.sigma_init);
  heading = heading_kf_coefficients(p.heading, ts);
}

Vqf::Vqf(const VqfParams& params, double rate_hz) : params_(params), coeffs_(params, rate_hz) {
  reset();
}

void Vqf::reset() {
  state_ = {};
  // The initial covariances depend on the params (as in VQF's resetState).
  state_.bias_p = Eigen::Matrix3d::Identity() * coeffs_.bias_p0;
  state_.scale.p = gyro_scale_initial_cov(params_);
  state_.heading.pdd = coeffs_.heading.pdd0;
}

Eigen::Matrix3d Vqf::gyro_bias_cov() const {
  const double s = deg_to_rad(kBiasCovUnitDps);
  return state_.bias_p * (s * s);
}

void Vqf::update(const Vec3& gyr, const Vec3& acc, const Vec3* mag) {
  update_gyr(gyr);
  update_acc(acc);
  if (mag) update_mag(*mag);
}

void Vqf::update_gyr(const Vec3& gyr) {
  const VqfParams& p = params_;
  VqfState& s = state_;
  s.saturated = p.gyr_range > 0 && gyr.cwiseAbs().maxCoeff() >= p.gyr_range;
  if (p.rest_bias_est || p.mag_dist_rejection) {
    Vec3 lp = gyr;
    s.rest_gyr_lp.step(coeffs_.rest_lp, lp);
    const double dev2 = (gyr - lp).squaredNorm();
    const double clip = deg_to_rad(p.bias_clip_dps);
    if (dev2 >= coeffs_.rest_th_gyr2 || lp.cwiseAbs().maxCoeff() > clip) {
      s.rest_t = 0;
      s.rest_detected = false;
    }
    s.rest_last_gyr_lp = lp;
  }
  s.last_gyr_nb = gyr - s.bias;
  const Vec3 w = p.gyro_scale.enabled
                     ? Vec3(s.last_gyr_nb.cwiseProduct(Vec3::Ones() + s.scale.scale))
                     : s.last_gyr_nb;
  const Quat step =
      p.coning_correction ? coning_step(w, coeffs_.ts, s.coning) : gyro_step(w, coeffs_.ts);
  s.gyr_quat = s.gyr_quat * step;
  s.gyr_quat.normalize();
  if (p.mag_consistency.th > 0) mag_consistency_turn(step, s.consistency);
}

void Vqf::update_acc(const Vec3& acc) {
  if (acc.isZero()) return;
  const VqfParams& p = params_;
  VqfState& s = state_;
  const double ts = coeffs_.ts;
  if (p.rest_bias_est) {
    Vec3 lp = acc;
    s.rest_acc_lp.step(coeffs_.rest_lp, lp);
    const double dev2 = (acc - lp).squaredNorm();
    if (dev2 >= p.rest_th_acc * p.rest_th_acc) {
      s.rest_t = 0;
      s.rest_detected = false;
    } else {
      s.rest_t += ts;
      if (s.rest_t >= p.rest_min_t) s.rest_detected = true;
    }
  }

  Vec3 acc_earth = s.gyr_quat * acc;
  s.acc_lp.step(coeffs_.acc_lp, acc_earth);

  const Vec3 a = (s.acc_quat * acc_earth).normalized();
  // Shortest rotation taking the filtered gravity direction to +z; below this w the gravity
  // points down (turned by 180°) and the rotation is about x.
  constexpr double kMinQw = 1e-6;
  Quat corr;
  const double qw = std::sqrt(std::max(0.0, (a.z() + 1.0) / 2.0));
  if (qw > kMinQw) {
    corr = Quat(qw, 0.5 * a.y() / qw, -0.5 * a.x() / qw, 0.0);
  } else {
    corr = Quat(0.0, 1.0, 0.0, 0.0);
  }
  s.acc_quat = corr * s.acc_quat;
  s.acc_quat.normalize();

  if (!(p.motion_bias_est || p.rest_bias_est)) return;
  if (p.gyro_scale.enabled) {
    gyro_scale_update(p, coeffs_, a, (s.acc_quat * s.gyr_quat).toRotationMatrix(), s);
    return;
  }
  update_bias(a);
}

void Vqf::update_bias(const Vec3& a) {
  const VqfParams& p = params_;
  const VqfCoefficients& c = coeffs_;
  VqfState& s = state_;
  const double clip = deg_to_rad(p.bias_clip_dps);
  const Eigen::Matrix3d r_now = (s.acc_quat * s.gyr_quat).toRotationMatrix();
  Eigen::Matrix<double, 2, 1> bias_lp = (r_now * s.bias).head<2>();
  Eigen::Matrix<double, 9, 1> r_vec = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r_now.data());
  s.motion_r_lp.step(c.acc_lp, r_vec);
  s.motion_bias_lp.step(c.acc_lp, bias_lp);
  const Eigen::Matrix3d r_lp = Eigen::Map<const Eigen::Matrix3d>(r_vec.data());

  Vec3 e, w;
  Eigen::Matrix3d h;
  if (s.rest_detected && p.rest_bias_est) {
    e = s.rest_last_gyr_lp - s.bias;
    h.setIdentity();
    w.setConstant(c.bias_rest_w);
  } else if (p.motion_bias_est) {
    const Vec3 rb = r_lp * s.bias;
    e.x() = -a.y() / c.ts + bias_lp.x() - rb.x();
    e.y() = a.x() / c.ts + bias_lp.y() - rb.y();
    e.z() = -rb.z();
    h = r_lp;
    w = Vec3(c.bias_motion_w, c.bias_motion_w, c.bias_vertical_w);
  } else {
    w.setConstant(-1);
  }

  for (int i = 0; i < 3; ++i) {
    if (s.bias_p(i, i) < c.bias_p0) s.bias_p(i, i) += c.bias_v;
  }
  if (w.x() >= 0) {
    e = e.cwiseMax(-clip).cwiseMin(clip);
    const Eigen::Matrix3d ph = s.bias_p * h.transpose();
    Eigen::Matrix3d sm = h * ph;
    sm.diagonal() += w;
    const Eigen::Matrix3d k = ph * sm.inverse();
    s.bias += k * e;
    s.bias_p -= k * ph.transpose();  // K·H·P with H·P = (P·Hᵀ)ᵀ, P symmetric
    s.bias = s.bias.cwiseMax(-clip).cwiseMin(clip);
  }
}

void Vqf::update_mag(const Vec3& mag_raw) {
  if (mag_raw.isZero()) return;
  const VqfParams& p = params_;
  VqfState& s = state_;
  s.mag_used = true;
  const Vec3 mag = mag_delay_compensated(mag_raw, s.last_gyr_nb, mag_delay());
  const bool inconsistent = p.mag_consistency.th > 0 &&
                            mag_inconsistent(p.mag_consistency, coeffs_.ts, mag, s.consistency);

  const Vec3 m_earth = quat6d() * mag;
  if (p.mag_dist_rejection) update_mag_rejection(m_earth, inconsistent);
  if (p.heading.enabled) {
    heading_kf_update(p, coeffs_, std::atan2(m_earth.x(), m_earth.y()), m_earth, s);
  } else {
    update_heading_fixed_gain(m_earth);
  }
}

void Vqf::update_mag_rejection(const Vec3& m_earth, bool inconsistent) {
  const VqfParams& p = params_;
  const VqfCoefficients& c = coeffs_;
  VqfState& s = state_;
  Eigen::Vector2d nd(m_earth.norm(), 0.0);
  nd.y() = -std::asin(std::clamp(m_earth.z() / nd.x(), -1.0, 1.0));
  s.mag_norm_dip_lp.step(c.mag_norm_dip, nd);
  s.last_norm_dip = nd;
  const double dip_th = deg_to_rad(p.mag_dip_th_deg);
  if (!inconsistent && std::abs(nd.x() - s.mag_ref_norm) < p.mag_norm_th * s.mag_ref_norm &&
      std::abs(nd.y() - s.mag_ref_dip) < dip_th) {
    s.mag_undisturbed_t += c.ts;
    if (s.mag_undisturbed_t >= p.mag_min_undisturbed_time) {
      s.mag_dist_detected = false;
      s.mag_ref_norm += c.k_mag_ref * (nd.x() - s.mag_ref_norm);
      s.mag_ref_dip += c.k_mag_ref * (nd.y() - s.mag_ref_dip);
    }
  } else {
    s.mag_undisturbed_t = 0;
    s.mag_dist_detected = true;
  }
  if (std::abs(nd.x() - s.mag_candidate_norm) < p.mag_norm_th * s.mag_candidate_norm &&
      std::abs(nd.y() - s.mag_candidate_dip) < dip_th) {
    const double min_gyr_dps = s.mag_ref_norm == 0.0 && p.mag_new_first_min_gyr_dps >= 0
                                   ? p.mag_new_first_min_gyr_dps
                                   : p.mag_new_min_gyr_dps;
    if (s.rest_last_gyr_lp.norm() >= deg_to_rad(min_gyr_dps)) s.mag_candidate_t += c.ts;
    s.mag_candidate_norm += c.k_mag_ref * (nd.x() - s.mag_candidate_norm);
    s.mag_candidate_dip += c.k_mag_ref * (nd.y() - s.mag_candidate_dip);
    if (s.mag_dist_detected &&
        (s.mag_candidate_t >= p.mag_new_time ||
         (s.mag_ref_norm == 0.0 && s.mag_candidate_t >= p.mag_new_first_time))) {
      s.mag_ref_norm = s.mag_candidate_norm;
      s.mag_ref_dip = s.mag_candidate_dip;
      s.mag_dist_detected = false;
      s.mag_undisturbed_t = p.mag_min_undisturbed_time;
    }
  } else {
    s.mag_candidate_t = 0;
    s.mag_candidate_norm = nd.x();
    s.mag_candidate_dip = nd.y();
  }
}

void Vqf::update_heading_fixed_gain(const Vec3& m_earth) {
  const VqfParams& p = params_;
  const double ts = coeffs_.ts;
  VqfState& s = state_;
  const double dis = wrap_pi(std::atan2(m_earth.x(), m_earth.y()) - s.delta);
  double k = coeffs_.k_mag;
  if (p.mag_dist_rejection) {
    if (s.mag_dist_detected) {
      if (s.mag_reject_t <= p.mag_max_rejection_time) {
        s.mag_reject_t += ts;
        k = 0;
      } else {
        k /= p.mag_rejection_factor;
      }
    } else {
      s.mag_reject_t = std::max(s.mag_reject_t - p.mag_rejection_factor * ts, 0.0);
    }
  }
  if (s.k_mag_init != 0.0) {
    // Gain at least 1/N for the N-th sample: the first heading is the average of the samples so
    // far.
    if (k < s.k_mag_init) k = s.k_mag_init;
    s.k_mag_init = s.k_mag_init / (s.k_mag_init + 1);
    if (s.k_mag_init * p.tau_mag < ts) s.k_mag_init = 0.0;
  }
  s.delta = wrap_pi(s.delta + k * dis);
}

}  // namespace armtrack::fusion
