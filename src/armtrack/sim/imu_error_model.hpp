// The IMU error model: true rate and specific force (SI, sensor frame) → what the ADIS16350's sense
// elements report. See docs/simulation.md, 'IMU error model' (and its 'API').
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "armtrack/sim/board_source.hpp"
#include "armtrack/sim/imu_error_profile.hpp"

namespace armtrack::sim {

/// True values at the sensor at one instant (sensor frame, SI).
struct TrueImu {
  Vec3 gyr = Vec3::Zero();  ///< angular rate of the sensor, rad/s
  Vec3 acc = Vec3::Zero();  ///< specific force at the mounting point, m/s² (+9.81 on an up axis)
  double temp_c = 25.0;     ///< temperature reported by the die's temperature sensor, °C
};

/// Errors of one device that stay fixed during a power cycle (drawn from the seed).
struct DeviceErrors {
  Eigen::Matrix3d gyro_matrix =
      Eigen::Matrix3d::Identity();  ///< (1 + scale) on the diagonal, cross axis off it
  Eigen::Matrix3d acc_matrix = Eigen::Matrix3d::Identity();
  Vec3 gyro_bias = Vec3::Zero();  ///< power-on bias of this power cycle, rad/s
  Vec3 acc_bias = Vec3::Zero();   ///< power-on bias of this power cycle, m/s²
};

/// Most Gauss–Markov terms one axis's bias instability uses (one per decade of the flicker band).
inline constexpr int kMaxBiasTerms = 12;

/// One first-order Gauss–Markov term of the bias-instability model (stationary σ, correlation
/// time T).
struct GaussMarkovTerm {
  double correlation_time_s = 0.0;
  double sigma = 0.0;
};

/// The Gauss–Markov terms realising one axis's bias instability: for BiasModel::kFlicker, equal
/// variances at correlation times log-spaced one per decade from 0.1 × flicker_tau_min_s to
/// 3 × flicker_tau_max_s (so the summed PSD ≈ h₋₁/f), scaled so the Allan deviation averages
/// 0.664·B over the band (flat within ±2 %); for kGaussMarkov, the single legacy process.
/// Empty when B is 0.
std::vector<GaussMarkovTerm> bias_instability_terms(const TriadErrorParams& triad, int axis);

/// Random state of one triad: bias-instability terms (and their sum) and rate-random-walk term.
struct TriadNoiseState {
  Vec3 gauss_markov = Vec3::Zero();  ///< sum of the bias-instability terms
  Vec3 random_walk = Vec3::Zero();
  std::array<std::array<double, kMaxBiasTerms>, 3> bias_terms{};  ///< per axis, per term
};

class ImuErrorModel {
 public:
  explicit ImuErrorModel(ImuErrorProfile profile = ImuErrorProfile::adis16350(),
                         std::uint64_t seed = 1);

  /// A new power cycle: draws a new power-on bias and restarts the random processes (scale
  /// factor and cross axis belong to the device and stay).
  void power_cycle();

  /// Errors applied to the true values at time `t` (s, strictly increasing between calls). The
  /// averaging filter is NOT applied here (it needs the signal between samples; see sample()).
  ImuReading apply(const TrueImu& truth, double t);

  /// One output sample at nominal time `t`: draws the jitter of the sampling instant, averages
  /// `truth_at` over the filter taps (the two-tap filter spans 1/internal_rate_hz), then apply().
  ImuReading sample(const std::function<TrueImu(double)>& truth_at, double t);

  /// Offsets (s, ≤ 0) of the filter taps relative to the sampling instant.
  std::vector<double> filter_tap_offsets() const;
  /// Draws the offset of the actual sampling instant from its nominal time, s.
  double draw_jitter();

  /// Deterministic bias (power-on + temperature) at a sense-element temperature, without the
  /// random processes: the truth the calibration tests compare against.
  Vec3 gyro_bias_at(double element_temp_c) const;
  Vec3 acc_bias_at(double element_temp_c) const;

  const ImuErrorProfile& profile() const { return profile_; }
  const DeviceErrors& device() const { return device_; }
  const TriadNoiseState& gyro_noise_state() const { return gyro_state_; }
  const TriadNoiseState& acc_noise_state() const { return acc_state_; }

 private:
  ImuErrorProfile profile_;
  std::mt19937_64 rng_;
  std::uint64_t seed_;
  std::uint64_t power_cycles_ = 0;
  DeviceErrors device_;
  TriadNoiseState gyro_state_, acc_state_;
  std::array<std::vector<GaussMarkovTerm>, 3> gyro_bias_terms_, acc_bias_terms_;
  double element_temp_c_ = 25.0;
  double last_t_ = 0.0;
  bool started_ = false;
};

// ---- batch path for long stationary captures ------------------------------------------------

/// The six channels of one IMU, in CSV order.
enum class ImuChannel : int { kGx = 0, kGy, kGz, kAx, kAy, kAz };

struct StationaryCaptureOptions {
  double seconds = 45.0 * 3600.0;       ///< length, s (thesis: 45 h ≈ 8.1 million samples)
  double rate_hz = kThesisAllanRateHz;  ///< output rate, Hz; 0 = the profile's sample_rate_hz
  std::uint64_t seed = 1;
  /// True specific force in the sensor frame, m/s² (default: z axis up).
  Vec3 specific_force = Vec3(0.0, 0.0, 9.80665);
  /// True angular rate in the sensor frame, rad/s (earth rate is far below the noise: 0 default).
  Vec3 angular_rate = Vec3::Zero();
  /// Constant die temperature, °C (a temperature-compensated capture: the thesis removed the
  /// temperature drift before its Allan analysis).
  double temp_c = 25.0;
  /// Quantise and clip like the device's output stage (apply_device_output_stage()).
  bool device_output_stage = true;
};

/// One stationary capture, SI units, channel-major (each vector holds `samples` values).
struct StationaryCapture {
  double rate_hz = 0.0;
  std::size_t samples = 0;
  std::array<std::vector<double>, 6> channel;  ///< indexed by ImuChannel
  DeviceErrors device;                         ///< the errors drawn for this capture
  const std::vector<double>& operator[](ImuChannel c) const { return channel[static_cast<int>(c)]; }
};

/// Generates one channel of a stationary capture. Each channel has its own random stream derived
/// from (seed, channel), so channels generated one by one equal those of the full capture.
std::vector<double> generate_stationary_channel(const ImuErrorProfile& profile, ImuChannel channel,
                                                const StationaryCaptureOptions& options);
/// All six channels (generated in parallel on the available cores).
StationaryCapture generate_stationary_capture(const ImuErrorProfile& profile,
                                              const StationaryCaptureOptions& options);

/// The device's output stage in SI: rounds to the LSB and clips to the 14-bit two's-complement
/// range (±8191 LSB, further limited by the profile's `range`). The emulated ADIS16350 register
/// model owns the real one; this mirror exists only for the batch path.
double apply_device_output_stage(double value, const TriadErrorParams& triad);

/// Theoretical Allan deviation of one axis of a triad at averaging time `tau` (s), from its white
/// noise, bias instability (the sum of its Gauss–Markov terms) and rate random walk — what a
/// capture must reproduce.
double theoretical_allan_deviation(const TriadErrorParams& triad, int axis, double tau);
/// σ of the single Gauss–Markov process (BiasModel::kGaussMarkov) that realises bias
/// instability `b` (Allan peak = 0.664·b).
double gauss_markov_sigma_for_bias_instability(double b);

}  // namespace armtrack::sim
