// VQF (Laidig & Seel, Information Fusion 91, 2023), implemented from the paper; q sensor → earth.
// See docs/orientation.md, 'How `armtrack` works' (the extensions and the code layout).
#pragma once

#include <Eigen/Core>

#include "armtrack/core/rotation.hpp"
#include "armtrack/fusion/gyro_scale_kf.hpp"
#include "armtrack/fusion/gyro_step.hpp"
#include "armtrack/fusion/heading_kf.hpp"
#include "armtrack/fusion/lowpass.hpp"
#include "armtrack/fusion/mag_consistency.hpp"
#include "armtrack/fusion/mag_delay.hpp"
#include "armtrack/fusion/orientation_filter.hpp"

namespace armtrack::fusion {

/// VQF keeps the bias covariance in units of (0.01 °/s)², to keep its numbers near 1.
inline constexpr double kBiasCovUnitDps = 0.01;

/// Parameters. Angles in degrees and rates in °/s where the name says so (as VQF documents them);
/// everything else SI.
struct VqfParams {
  double tau_acc = 3.0;         ///< s, time constant of the inclination correction (acc low-pass)
  double tau_mag = 9.0;         ///< s, time constant of the heading correction
  bool motion_bias_est = true;  ///< estimate gyro bias in motion from the inclination
  bool rest_bias_est = true;    ///< estimate gyro bias at rest
  bool mag_dist_rejection = true;    ///< detect and reject magnetic disturbances
  double bias_sigma_init_dps = 0.5;  ///< °/s, initial bias uncertainty (1σ)
  double bias_forgetting_time =
      100.0;                   ///< s, time for the bias uncertainty to grow back by 0.1 °/s
  double bias_clip_dps = 2.0;  ///< °/s, largest bias / disagreement the estimator accepts
  double bias_sigma_motion_dps = 0.1;  ///< °/s, measurement noise (1σ) of the in-motion update
  double bias_vertical_forgetting_factor = 0.0001;  ///< weight of the vertical axis in motion
  double bias_sigma_rest_dps = 0.03;  ///< °/s, measurement noise (1σ) of the rest update
  double rest_min_t = 1.5;            ///< s, how long the sensor must be still to count as rest
  double rest_filter_tau = 0.5;       ///< s, low-pass of gyro and acc for rest detection
  double rest_th_gyr_dps = 2.0;       ///< °/s, gyro deviation threshold for rest
  double rest_th_acc = 0.5;           ///< m/s², accelerometer deviation threshold for rest
  double mag_current_tau = 0.05;      ///< s, low-pass of the field's norm and dip
  double mag_ref_tau = 20.0;          ///< s, adaptation of the reference norm and dip
  double mag_norm_th = 0.1;           ///< relative norm deviation counted as a disturbance
  double mag_dip_th_deg = 10.0;       ///< °, dip-angle deviation counted as a disturbance
  double mag_new_time = 20.0;         ///< s, time a new constant field must last to be accepted
  double mag_new_first_time = 5.0;    ///< s, same for the first field after start
  double mag_new_min_gyr_dps = 20.0;  ///< °/s, rotation needed to count time towards a new field
  double mag_min_undisturbed_time = 0.5;  ///< s, undisturbed time before the field is trusted
  double mag_max_rejection_time = 60.0;   ///< s, longest time the magnetometer is fully ignored
  double mag_rejection_factor = 2.0;      ///< gain divisor after that time; also the recovery speed

  // --- armtrack extensions (defaults = VQF behaviour) ---
  /// °/s, mag_new_min_gyr_dps for the first field after start (the first field needs no rotation
  /// in armtrack: a still start would otherwise leave the heading uncorrected until the sensor
  /// turns); < 0 = mag_new_min_gyr_dps.
  double mag_new_first_min_gyr_dps = -1.0;
  /// Gyro measurement range, rad/s (|ω| at or beyond it on any axis flags saturation); 0 = unknown.
  double gyr_range = 0.0;
  bool coning_correction = false;        ///< two-sample coning correction of the strapdown step
  GyroScaleParams gyro_scale;            ///< scale-factor estimation (gyro_scale_kf.hpp)
  MagConsistencyParams mag_consistency;  ///< gyro-consistency test (mag_consistency.hpp)
  MagDelayParams mag_delay;              ///< magnetometer delay (mag_delay.hpp)
  HeadingKfParams heading;               ///< Kalman heading correction (heading_kf.hpp)
};

/// VQF's published defaults.
VqfParams vqf_params();

/// What the params and the sample period fix: filter coefficients, gains, noise weights.
struct VqfCoefficients {
  double ts = 0;  ///< s, sample period
  ButterworthCoeffs acc_lp, rest_lp, mag_norm_dip;
  double k_mag = 0, k_mag_ref = 0;  ///< first-order gains of τ_mag and mag_ref_tau
  double rest_th_gyr2 = 0;          ///< (rad/s)², squared rest threshold of the gyro
  /// Bias Kalman filter, in (kBiasCovUnitDps °/s)²: initial variance, random-walk growth per
  /// sample, measurement weights in motion (horizontal, vertical) and at rest.
  double bias_p0 = 0, bias_v = 0, bias_motion_w = 0, bias_vertical_w = 0, bias_rest_w = 0;
  double scale_p0 = 0;  ///< initial (and largest) scale-factor variance
  HeadingKfCoefficients heading;

  VqfCoefficients() = default;
  VqfCoefficients(const VqfParams& p, double rate_hz);
};

/// Everything that changes sample by sample; the defaults are the state at start (reset()),
/// except the covariances that depend on the params (set by reset()).
struct VqfState {
  Quat gyr_quat = Quat::Identity();  ///< strapdown integration, sensor → quasi-inertial
  Quat acc_quat = Quat::Identity();  ///< inclination correction, quasi-inertial → 6-D earth
  double delta = 0;                  ///< rad, heading offset, 6-D earth → earth (about z)
  bool mag_used = false;             ///< a magnetometer sample has been used
  bool saturated = false;            ///< the last gyro sample was at the range
  Vec3 last_gyr_nb = Vec3::Zero();   ///< the last gyro sample minus the bias, rad/s
  ConingState coning;

  LowPass<3> acc_lp;        ///< acc in the quasi-inertial frame
  double k_mag_init = 1.0;  ///< gain floor of the first heading samples (1/N for the N-th)

  Vec3 bias = Vec3::Zero();                          ///< rad/s
  Eigen::Matrix3d bias_p = Eigen::Matrix3d::Zero();  ///< in (kBiasCovUnitDps °/s)²
  LowPass<9> motion_r_lp;  ///< the low-passed 6-D orientation of the in-motion update
  LowPass<2> motion_bias_lp;

  bool rest_detected = false;
  double rest_t = 0;  ///< s, still so far
  Vec3 rest_last_gyr_lp = Vec3::Zero();
  LowPass<3> rest_gyr_lp, rest_acc_lp;

  bool mag_dist_detected = true;
  double mag_ref_norm = 0, mag_ref_dip = 0;  ///< reference field norm (µT) and dip (rad)
  double mag_undisturbed_t = 0, mag_reject_t = 0;
  double mag_candidate_norm = -1, mag_candidate_dip = 0, mag_candidate_t = 0;
  LowPass<2> mag_norm_dip_lp;
  Eigen::Vector2d last_norm_dip = Eigen::Vector2d::Zero();  ///< field norm (µT), dip of the sample

  GyroScaleState scale;
  MagConsistencyState consistency;
  MagDelayState mag_delay;
  HeadingKfState heading;
};

/// a wrapped to [−π, π] (from at most one turn beyond).
double wrap_pi(double a);

class Vqf final : public OrientationFilter {
 public:
  Vqf(const VqfParams& params, double rate_hz);

  void update(const Vec3& gyr, const Vec3& acc, const Vec3* mag) override;
  void update_gyr(const Vec3& gyr);
  void update_acc(const Vec3& acc);
  void update_mag(const Vec3& mag);

  Quat quat() const override { return state_.mag_used ? quat9d() : quat6d(); }
  Quat quat6d() const { return (state_.acc_quat * state_.gyr_quat).normalized(); }
  Quat quat9d() const {
    return (quat_about_z(state_.delta) * state_.acc_quat * state_.gyr_quat).normalized();
  }
  Vec3 gyro_bias() const override { return state_.bias; }
  /// Bias covariance, (rad/s)².
  Eigen::Matrix3d gyro_bias_cov() const;
  bool at_rest() const override { return state_.rest_detected; }
  bool mag_disturbed() const { return state_.mag_dist_detected; }
  bool gyro_saturated() const override { return state_.saturated; }
  Vec3 gyro_scale() const { return state_.scale.scale; }
  /// Covariance of the scale-factor estimate (only with gyro_scale.enabled).
  Eigen::Matrix3d gyro_scale_cov() const { return state_.scale.p.bottomRightCorner<3, 3>(); }
  double heading_offset() const { return state_.delta; }
  /// Variance of the heading offset, rad² (only with heading.enabled).
  double heading_var() const { return state_.heading.p; }
  /// Heading drift rate of the 6-D estimate in motion, rad/s (only with heading.drift_rw).
  double heading_drift() const { return state_.heading.drift; }
  /// Variance of the last magnetometer heading used (rad²), +inf when rejected (heading.enabled).
  double heading_mag_var() const { return state_.heading.r; }
  /// Magnetometer delay compensated, s (mag_delay.fixed or its online estimate).
  double mag_delay() const { return mag_delay_now(params_.mag_delay, state_.mag_delay); }
  void reset() override;

  const VqfParams& params() const { return params_; }
  const VqfCoefficients& coefficients() const { return coeffs_; }
  const VqfState& state() const { return state_; }

 private:
  void update_bias(const Vec3& a);
  void update_mag_rejection(const Vec3& m_earth, bool inconsistent);
  void update_heading_fixed_gain(const Vec3& m_earth);

  VqfParams params_;
  VqfCoefficients coeffs_;
  VqfState state_;
};

}  // namespace armtrack::fusion
