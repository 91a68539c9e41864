#include "armtrack/fusion/armtrack_filter.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"

namespace armtrack::fusion {

VqfParams armtrack_params() {
  VqfParams p;
  // The gyro's scale factor is learned in motion (docs/orientation.md, 'What armtrack adds').
  p.gyro_scale.enabled = true;
  p.gyro_scale.kf_decimation = 4;
  // Adaptive heading correction (docs/orientation.md, "Heading"): Kalman gain instead of τ_mag
  // (which is then unused). Base gain ≈ τ 6 s: σ_mag·√Ts / rw = 3°·√(1/286 s)/0.03 °/√s.
  // The drift-rate state (heading.drift_rw) stays off: with this base gain it adds no robust gain.
  p.heading.enabled = true;
  p.heading.mag_sigma_deg = 3.0;
  p.heading.rw_dps = 0.03;
  p.heading.dist_gain = 1.0;
  p.mag_delay.estimate = true;
  p.heading.mag_ref_rate_hz = 286.0;
  p.mag_new_first_min_gyr_dps = 0.0;
  return p;
}

VqfParams with_sensor_noise(VqfParams p, const SensorNoise& noise, double rate_hz) {
  // Thresholds at 3× the √3·σ deviation of a still sensor.
  constexpr double kThresholdSigmas = 3.0;
  constexpr double kDeviationPerSigma2 = 3.0;  // (√3)²
  const double k = kThresholdSigmas * std::sqrt(kDeviationPerSigma2 * rate_hz);
  p.rest_th_gyr_dps = std::max(p.rest_th_gyr_dps, units::rad_to_deg(k * noise.gyr_arw));
  p.rest_th_acc = std::max(p.rest_th_acc, k * noise.acc_vrw);
  return p;
}

}  // namespace armtrack::fusion
