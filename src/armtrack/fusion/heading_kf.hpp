// armtrack extension of VQF: the heading offset δ as a Kalman filter instead of the τ_mag low-pass.
// Angles rad (params in degrees where the name says so), times s. docs/orientation.md, 'Heading'.
#pragma once

#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {

struct VqfParams;
struct VqfCoefficients;
struct VqfState;

struct HeadingKfParams {
  bool enabled = false;        ///< off: VQF's fixed-gain heading correction (τ_mag)
  double mag_sigma_deg = 3.0;  ///< °, 1σ heading noise of one undisturbed mag sample
  /// Hz, the sample rate mag_sigma_deg (and the disturbance variance) refer to: the magnetometer
  /// variance is scaled by rate / this, so the gain's time constant does not change with the
  /// sample rate (magnetometer errors are slow, not white per sample); 0 = per sample at any rate.
  double mag_ref_rate_hz = 0.0;
  double rw_dps = 0.006;  ///< °/√s, heading random walk of the strapdown integration
  /// Mag variance grows by (κ·deviation)² with deviation = the field's norm and dip deviation from
  /// the reference expressed as a horizontal-direction error (0 = off).
  double dist_gain = 0.0;
  /// °/s/√s: random walk of a heading drift-rate state (2-state filter [δ, δ̇], δ̇ acting only in
  /// motion: motion-induced drift that rest bias estimation cannot see); 0 = 1-state.
  double drift_rw = 0.0;
  double drift_max_dps = 0.2;          ///< °/s, clip of the drift-rate state
  double drift_sigma_init_dps = 0.02;  ///< °/s, initial 1σ of the drift-rate state
  double drift_tau = 0.0;  ///< s, the drift rate decays to 0 with this time constant (0 = no)
  /// s, the magnetometer is used from the start for this long even while flagged disturbed (no
  /// reference field is known yet), as VQF averages the first τ_mag seconds.
  double init_time = 9.0;
};

/// Per-sample noises derived from the params and the sample period.
struct HeadingKfCoefficients {
  double q = 0;        ///< rad², process noise of δ per sample
  double qd = 0;       ///< (rad/s)², process noise of the drift rate per sample
  double r0 = 0;       ///< rad², variance of one undisturbed magnetometer heading
  double r_scale = 1;  ///< factor of the magnetometer variance for the sample rate
  double pdd0 = 0;     ///< (rad/s)², initial variance of the drift rate
};
HeadingKfCoefficients heading_kf_coefficients(const HeadingKfParams& p, double ts);

struct HeadingKfState {
  /// rad², variance of δ: the heading is unknown at the start.
  double p = 1e6;
  double r = 0;      ///< rad², variance of the last magnetometer heading (+inf: rejected)
  double mag_t = 0;  ///< s since the first magnetometer sample
  double drift = 0;  ///< rad/s, drift rate of the 6-D heading in motion
  double pdd = 0;    ///< (rad/s)², its variance (set to pdd0 at reset)
  double pd = 0;     ///< rad²/s, covariance of δ and the drift rate
};

/// One magnetometer sample: `mag_heading` is the field's heading in the 6-D earth frame (rad),
/// `m_earth` the field there. Updates δ (state.delta), the rejection timer and the delay estimate.
void heading_kf_update(const VqfParams& p, const VqfCoefficients& c, double mag_heading,
                       const Vec3& m_earth, VqfState& s);

}  // namespace armtrack::fusion
