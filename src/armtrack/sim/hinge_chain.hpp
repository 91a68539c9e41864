// A two-segment hinge chain in free, everyday-like motion (no protocol): the proximal end sways,
// the upper segment turns about all three axes, the hinge flexes; error-free gyro (rad/s) and
// specific force (m/s²) of one IMU per segment, sensor frames, with optional bias and white noise.
// For the free-motion calibration's tests and benchmark. Earth ENU, z up.
#pragma once

#include <cstdint>
#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::sim {

struct HingeChainParams {
  double rate_hz = 100.0;
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  double upper_length_m = 0.3;  ///< proximal joint → hinge
  /// Sensor positions in the segment frames (z along the segment towards the proximal joint,
  /// x the hinge), m.
  Vec3 upper_sensor_m{0.04, 0.0, -0.15};
  Vec3 fore_sensor_m{0.04, 0.0, -0.15};
  /// Sensor → segment (v_segment = mounting · v_sensor).
  Quat upper_mounting = Quat::Identity();
  Quat fore_mounting = Quat::Identity();
  double motion_scale = 1.0;     ///< 0 = the chain holds still (no usable motion)
  double hinge_amplitude = 0.7;  ///< rad, amplitude of the hinge motion about its mid angle
  double sway_m = 0.03;          ///< amplitude of the proximal end's sway (trunk), m
  double still_start_s = 0.0;    ///< seconds still at the start
  Vec3 upper_gyro_bias = Vec3::Zero(), fore_gyro_bias = Vec3::Zero();  ///< rad/s
  double gyro_noise = 0.0;                                             ///< rad/s/√Hz
  double acc_noise = 0.0;                                              ///< m/s²/√Hz
};

struct HingeChainSample {
  double t = 0;
  Vec3 upper_gyr, upper_acc, fore_gyr, fore_acc;  ///< sensor frames
  Quat upper_sensor, fore_sensor;                 ///< true sensor → earth
  double hinge = 0;                               ///< true hinge angle, rad
};

/// The whole session, one entry per sample.
std::vector<HingeChainSample> hinge_chain_session(const HingeChainParams& params);

}  // namespace armtrack::sim
