// armtrack extension of VQF: the magnetometer's delay behind the gyro, fixed or estimated online.
// A delay Δt makes the uncompensated heading lag by Δt·ω_z (ω_z: rate about the earth vertical);
// the field is turned forward by the gyro to compensate. Delay s, rates rad/s, heading rad.
#pragma once

#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {

struct MagDelayParams {
  double fixed = 0.0;  ///< s, delay compensated when `estimate` is off (0 = none)
  /// Estimate the delay online instead (with the heading Kalman filter only): regression of the
  /// heading innovation on ω_z while the field is trusted; clipped to [0, max].
  bool estimate = false;
  double max = 0.1;    ///< s, largest delay the estimate may take
  double tau = 100.0;  ///< s, forgetting time of the regression sums
};

struct MagDelayState {
  double sxy = 0, sxx = 0;  ///< regression sums of innovation·ω_z and ω_z², exponentially forgotten
  double estimate = 0;      ///< s
};

/// The delay compensated now, s.
inline double mag_delay_now(const MagDelayParams& p, const MagDelayState& s) {
  return p.estimate ? s.estimate : p.fixed;
}

/// The field with the delay compensated: a fixed earth field seen by a turning sensor (rate ω,
/// bias-corrected, sensor frame) changes as −ω × m.
inline Vec3 mag_delay_compensated(const Vec3& mag, const Vec3& gyr, double delay) {
  return delay > 0 ? Vec3(mag - delay * gyr.cross(mag)) : mag;
}

/// One trusted heading innovation (rad) at the vertical rate `wz` (rad/s): least squares of the
/// innovation on ω_z with exponential forgetting. Errors of the heading offset are slow and do not
/// correlate with the back-and-forth rotation rate.
void mag_delay_update(const MagDelayParams& p, double ts, double innovation, double wz,
                      MagDelayState& s);

}  // namespace armtrack::fusion
