// What is written down about a simulated arm before tracking, as data: the content of its arm.json
// (docs/arm.md). sim/ does not know the tracker's config; simulate/simulated_arm.hpp turns this
// into arm::ArmConfig, which arm::arm_config_json writes.
#pragma once

#include <Eigen/Core>
#include <array>

#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::sim {

struct ArmDescription {
  /// One segment as measured and the IMU's calibration (segment frame, relative to the proximal
  /// joint centre).
  struct Segment {
    double length_m = 0.0;
    /// Nominal strap-on, v_segment = mounting · v_sensor (the true one differs; the tracker's
    /// start protocol measures it).
    Eigen::Matrix3d mounting = Eigen::Matrix3d::Identity();
    Vec3 sensor_position_m = Vec3::Zero();  ///< as a clinician measures it, to the centimetre
    Vec3 gyro_temp_coeff = Vec3::Zero();    ///< rad/s/°C, what a calibration would have found
    Vec3 acc_temp_coeff = Vec3::Zero();     ///< m/s²/°C
    double reference_temp_c = 25.0;
  };
  double rate_hz = kDefaultRateHz;
  std::array<Segment, 2> segments{};  ///< [0] upper arm, [1] forearm
  double hook_per_cable = 2.22;       ///< hook-tip travel per cable travel (r_hook / r_cable)
  /// The one-IMU board (forearm sensor only, `table-top` start protocol) with the elbow resting
  /// on `elbow_pivot_m` (body frame, m); segments[0] is then the upper arm's length only.
  bool table_top = false;
  /// No start protocol: arm.json says `"start": "free-motion"`, `"elbow": "flexion-pronation"`.
  bool free_motion = false;
  Vec3 elbow_pivot_m = Vec3::Zero();
  /// A torso IMU (segment `torso`): `torso_segment` is its nominal mounting (sensor → trunk)
  /// and position relative to the shoulder centre in the trunk frame (length unused).
  bool torso = false;
  Segment torso_segment{};
};

}  // namespace armtrack::sim
