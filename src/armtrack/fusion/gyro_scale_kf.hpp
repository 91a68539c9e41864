// armtrack extension of VQF: the gyro's per-axis scale-factor error estimated in motion jointly
// with the bias, from the same inclination disagreement (a 6-state Kalman filter in place of
// VQF's 3-state bias filter). Measured rate = (1 + s)·true + bias; scale s dimensionless.
#pragma once

#include <Eigen/Core>

#include "armtrack/core/rotation.hpp"
#include "armtrack/fusion/lowpass.hpp"

namespace armtrack::fusion {

struct VqfParams;
struct VqfCoefficients;
struct VqfState;

struct GyroScaleParams {
  bool enabled = false;
  double sigma_init = 0.01;        ///< 1σ initial scale-factor uncertainty (1 = 100 %)
  double clip = 0.03;              ///< largest scale-factor error accepted
  double forgetting_time = 600.0;  ///< s, time for the scale uncertainty to grow by 0.001
  /// The Kalman update runs every this many samples (with the noises scaled so the steady state
  /// is unchanged); 1 = every sample.
  int kf_decimation = 1;
};

struct GyroScaleState {
  Vec3 scale = Vec3::Zero();
  /// Covariance of [bias, scale] in SI units (set from the params at reset).
  Eigen::Matrix<double, 6, 6> p = Eigen::Matrix<double, 6, 6>::Zero();
  LowPass<9> rd_lp;    ///< low-passed R·diag(ω), the scale columns of H
  LowPass<2> pred_lp;  ///< low-passed predicted integration error (horizontal)
  int kf_count = 0;    ///< samples since the last Kalman update
};

/// The initial covariance of [bias, scale]: VQF's initial bias σ and `sigma_init`.
Eigen::Matrix<double, 6, 6> gyro_scale_initial_cov(const VqfParams& p);

/// One accelerometer sample: `a` is the inclination-corrected gravity direction, `r_now` the
/// current 6-D orientation (sensor → earth). Replaces VQF's bias update: updates the bias, its
/// covariance and the scale of `s`.
void gyro_scale_update(const VqfParams& p, const VqfCoefficients& c, const Vec3& a,
                       const Eigen::Matrix3d& r_now, VqfState& s);

}  // namespace armtrack::fusion
