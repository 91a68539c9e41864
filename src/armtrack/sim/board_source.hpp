// What the sensor board's sense elements see, sample by sample: the seam between the sensor
// physics (motion + error models of sim/) and the emulated board (register models + firmware).
#pragma once

#include <array>

#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::sim {

inline constexpr int kMaxImus = 4;

/// One IMU's sensed values at one instant, in SI units in the sensor frame, with every error of
/// the sensor model already applied (bias, noise, temperature, scale, cross-axis, filter) but
/// before the device's own output stage (sign convention, LSB quantisation, range clipping),
/// which the register model (the emulated ADIS16350) applies.
struct ImuReading {
  Vec3 gyr = Vec3::Zero();  ///< rad/s
  Vec3 acc = Vec3::Zero();  ///< specific force, m/s² (+9.81 on an up axis)
  double temp_c = 25.0;     ///< die temperature, °C
};

/// `r` as the sample a recording holds at time `t`, s.
inline ImuSample imu_sample(const ImuReading& r, double t) {
  ImuSample s;
  s.t = t;
  s.gyr = r.gyr;
  s.acc = r.acc;
  s.temp_c = r.temp_c;
  return s;
}

/// All sensors of a board at one instant.
struct BoardReading {
  std::array<ImuReading, kMaxImus> imu{};
  /// Position of the hook-cable sensor's magnet along the stroke, mm (0 = fully retracted).
  double cable_mm = 0.0;
};

/// A source of board readings: a scenario's motion seen through the sensor models.
class BoardSource {
 public:
  virtual ~BoardSource() = default;
  /// Number of IMUs on the board (1..kMaxImus).
  virtual int imu_count() const = 0;
  /// Readings at time `t` (s since power-up). Called with strictly increasing `t`.
  virtual BoardReading sample(double t) = 0;
  /// Length of the scenario, s (infinity for a source that never ends).
  virtual double duration() const = 0;
};

}  // namespace armtrack::sim
