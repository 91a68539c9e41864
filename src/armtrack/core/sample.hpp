// The sample types every stage passes along.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <limits>

namespace armtrack {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Default IMU sample rate, Hz: the thesis board's 10.38 ms period (protocol's
/// kDefaultSamplePeriodUs, 10 380 µs, is the same period in the device's whole microseconds).
inline constexpr double kDefaultRateHz = 96.34;

/// One calibrated-unit IMU sample (SI units, sensor frame).
///
/// Time: `counter` is the device's sample counter and `t` the device time derived from it with the
/// configured sample period (never from the wall clock); `host_time` is when the host received it.
struct ImuSample {
  std::uint32_t counter = 0;   ///< device sample counter (wraps as the device's counter does)
  std::uint8_t sensor_id = 0;  ///< IMU on the board (0..3), e.g. forearm and upper arm
  double t = 0.0;              ///< device time, s
  std::chrono::steady_clock::time_point host_time{};
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();  ///< angular rate, rad/s
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();  ///< specific force, m/s² (+9.81 on an up axis)
  Eigen::Vector3d mag = Eigen::Vector3d::Constant(kNaN);  ///< magnetic field, µT; NaN if absent
  double temp_c = kNaN;    ///< sensor temperature, °C; NaN if absent
  double cable_mm = kNaN;  ///< hook-cable sensor position, mm; NaN if absent
  std::uint16_t status = 0;  ///< device status/alarm bits (see protocol/), 0 = all good

  bool has_mag() const { return !mag.hasNaN(); }
};

}  // namespace armtrack
