// The device codec: raw ADIS16350/CS109AV values ↔ SI units, the one place where LSB, degrees, g
// and the device's sign convention are converted. See docs/protocol.md, 'Field values'.
#pragma once

#include <cstdint>

#include "armtrack/core/sample.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::protocol {

enum class GyroRange : std::uint16_t { kDps75 = 75, kDps150 = 150, kDps300 = 300 };

inline constexpr double kAccelGPerLsb = 2.522e-3;
inline constexpr double kTempLsbPerC = 6.88;
inline constexpr double kTempReferenceC = 25.0;
inline constexpr double kCableZeroCounts = 11.0;
inline constexpr double kCableLsbPerMm = 35.5;
/// Saturation of the outputs at the sense elements' range: ±10 g, and ±range for the gyros
/// (±4095 LSB in every range, §3.4.3).
inline constexpr int kAccelSaturationLsb = 3965;
inline constexpr int kGyroSaturationLsb = 4095;

constexpr double gyro_dps_per_lsb(GyroRange r) {
  return r == GyroRange::kDps300 ? 0.07326 : r == GyroRange::kDps150 ? 0.03663 : 0.01832;
}
constexpr bool parse_gyro_range(int dps, GyroRange& out) {
  if (dps != 75 && dps != 150 && dps != 300) return false;
  out = static_cast<GyroRange>(dps);
  return true;
}

/// The thesis' sample period: "the sample time of the sensor is 10 ms" (§5.3) and 268 196 samples
/// in 46 min 22 s (ch. 4, temperature test) ≈ 96.4 Hz; armtrack uses 10 380 µs = 96.34 Hz, the rate
/// of arm.json.
inline constexpr std::uint32_t kDefaultSamplePeriodUs = 10380;

/// What the PC needs to know about the device's configuration to convert its frames.
struct DeviceConfig {
  GyroRange gyro_range = GyroRange::kDps300;
  std::uint32_t sample_period_us = kDefaultSamplePeriodUs;
  double sample_period_s() const { return sample_period_us * 1e-6; }
  double rate_hz() const { return 1e6 / sample_period_us; }
};

/// Raw frame → SI sample: t = counter × period; cable_mm NaN for the thesis format (no cable
/// field); host_time left default (the acquisition stamps it).
ImuSample to_imu_sample(const RawFrame& frame, const DeviceConfig& config, Format format);

/// SI → LSB (rounded, saturated as the device does): used by the register models.
std::int16_t gyro_to_lsb(double rad_per_s, GyroRange range);
/// Specific force (m/s², +g on an up axis) → device LSB (−1 g on an up axis).
std::int16_t accel_to_lsb(double specific_force);
std::int16_t temp_to_lsb(double temp_c);
std::uint16_t cable_to_adc(double cable_mm);

}  // namespace armtrack::protocol
