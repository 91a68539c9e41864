// The IMU error model's parameters per sensor and axis (SI, project sign convention), default the
// thesis' ADIS16350; JSON. See docs/simulation.md, 'IMU error model'.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::sim {

/// Sample rate of the thesis' 45-hour Allan capture, Hz: its shortest averaging time, 40.28 ms,
/// was two samples (4 million bins of 8.1 million samples), i.e. a 20.14 ms period.
inline constexpr double kThesisAllanRateHz = 1.0 / 0.02014;

/// Error parameters of one triad (the three gyros, or the three accelerometers). Units: "U" is
/// rad/s for the gyro and m/s² for the accelerometer.
struct TriadErrorParams {
  /// 1σ of the bias drawn at every power cycle, U (Tables 4.5 and 4.8 as magnitudes).
  Vec3 power_on_bias_sigma = Vec3::Zero();
  /// Linear temperature coefficient about `ImuErrorProfile::reference_temp_c`, U/°C
  /// (Tables 4.4, 4.7).
  Vec3 temp_coeff = Vec3::Zero();
  /// Quadratic temperature term, U/°C² (the x gyro's non-linear response of Figure 4.17).
  Vec3 temp_coeff2 = Vec3::Zero();
  /// White noise density of the sense element (angle/velocity random walk), U·√s = U/√Hz, before
  /// the LSB quantisation (which adds LSB²/12 per sample). Per sample σ = density / √Δt.
  Vec3 white_noise_density = Vec3::Zero();
  /// Bias instability B, U (IEEE Std 952: the Allan-deviation floor is 0.664·B). Realised as
  /// flicker (1/f) noise over [flicker_tau_min_s, flicker_tau_max_s] (see `bias_model`).
  Vec3 bias_instability = Vec3::Zero();
  /// How B is realised. kFlicker: a sum of first-order Gauss–Markov processes, one per decade,
  /// whose Allan deviation is flat at 0.664·B (within ±2 %) over the flicker band. kGaussMarkov:
  /// the older single process with `bias_correlation_time_s`, whose Allan deviation is only a
  /// bump peaking at 0.664·B near 1.89 × that time.
  enum class BiasModel { kFlicker, kGaussMarkov };
  BiasModel bias_model = BiasModel::kFlicker;
  /// Averaging times between which the flicker floor is flat, s. The default 0.5…5000 s spans the
  /// ADIS16350's region between white-noise and rate-random-walk dominance (gyro ≈ 70…1000 s,
  /// accelerometer ≈ 30…1000 s) with margin.
  double flicker_tau_min_s = 0.5;
  double flicker_tau_max_s = 5000.0;
  /// Correlation time of the single Gauss–Markov process of BiasModel::kGaussMarkov, s.
  double bias_correlation_time_s = 100.0;
  /// Rate random walk K, U/√s (Allan deviation K·√(τ/3)).
  Vec3 rate_random_walk = Vec3::Zero();
  /// 1σ of the per-device scale-factor error, fraction (0.01 = 1 %).
  Vec3 scale_factor_sigma = Vec3::Zero();
  /// 1σ of each off-diagonal cross-axis (misalignment) term, rad.
  double cross_axis_sigma_rad = 0.0;
  /// Full-scale range, U (saturation in the device's output stage).
  double range = 0.0;
  /// Size of one LSB of the device output, U.
  double lsb = 0.0;
};

/// Which error terms are active. All on by default; `ImuErrorProfile::ideal()` switches all off.
struct ErrorSwitches {
  bool power_on_bias = true;
  bool temperature = true;
  bool white_noise = true;
  bool bias_instability = true;
  bool rate_random_walk = true;
  bool scale_and_cross_axis = true;
  bool filter = true;  ///< the two-tap averaging filter on the signal
  bool jitter = true;  ///< sample-time jitter
};

/// Everything the error model needs for one IMU.
struct ImuErrorProfile {
  std::string name = "adis16350-thesis";
  TriadErrorParams gyro;
  TriadErrorParams acc;
  /// Temperature at which the temperature terms vanish, °C (the device is trimmed at 25 °C).
  double reference_temp_c = 25.0;
  /// Lag of the sense elements behind the temperature sensor, s: fast temperature changes make
  /// the drift look non-linear (hysteresis) against the reported temperature (§4.2.1); slow ones
  /// (minutes) leave the fitted slope within ~1 %.
  double thermal_lag_s = 5.0;
  /// Taps of the device's averaging filter (ADIS16350 SENS_AVG: 2 in the thesis' setting).
  int filter_taps = 2;
  /// Internal sample rate of the sense elements, Hz (ADIS16350 fast mode: 819.2 SPS).
  double internal_rate_hz = 819.2;
  /// Output sample rate of the board, Hz (10.38 ms in the thesis).
  double sample_rate_hz = kDefaultRateHz;
  /// 1σ of the sampling instant around its nominal time, s (dsPIC timer + SPI latency).
  double sample_jitter_s = 20e-6;
  ErrorSwitches enabled;

  /// The thesis' ADIS16350 (Tables 4.4–4.9, §3.3.1; datasheet values where the thesis measured
  /// nothing: bias instability, rate random walk, scale factor, cross axis — for the
  /// accelerometer scaled with Table 4.6's VRW, see the definition).
  static ImuErrorProfile adis16350();
  /// Same device with every error term switched off (filter and jitter too): the truth, exactly.
  static ImuErrorProfile ideal();

  /// Parses a JSON profile; keys not given keep the ADIS16350 defaults. Throws InputError naming
  /// the file and the bad key.
  static ImuErrorProfile from_json_text(const std::string& text,
                                        const std::string& source = "profile");
  static ImuErrorProfile load(const std::filesystem::path& path);
  /// The profile as JSON text (pretty-printed), readable by from_json_text().
  std::string to_json_text() const;
};

}  // namespace armtrack::sim
