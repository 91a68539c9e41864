// arm.json of design.md: segment lengths and mountings, sensor calibrations, the hook
// transfer and the start protocol. Parsing rejects incomplete or impossible configs with one line.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>

#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::arm {

/// One rigid segment and the IMU strapped to it.
struct SegmentConfig {
  double length_m = 0.0;  ///< shoulder→elbow centre (upper arm); elbow centre→hook tip (forearm)
  /// Nominal strap-on, v_segment = mounting · v_sensor. The real one may differ by up to 15°;
  /// the start protocol measures it.
  Eigen::Matrix3d mounting = Eigen::Matrix3d::Identity();
  /// Sensor position in the segment frame, m, relative to the segment's proximal joint centre
  /// (optional key "sensor_position_m"; default: half-way down the bone, 4 cm off the axis).
  Vec3 sensor_position_m = Vec3::Zero();
  bool has_sensor_position = false;
};

/// Calibration of one IMU (calib/calibration_file.hpp): gyro bias, accelerometer offset and
/// matrix, temperature coefficients — arm.json's `sensors.<segment>`, either inline or as
/// `"calibration": "FILE"` (a file from `armtrack calibrate`, relative to arm.json).
using SensorConfig = calib::Calibration;

struct ArmConfig {
  double rate_hz = kDefaultRateHz;  ///< IMU sample rate, Hz
  /// segments.upper_arm describes an IMU (has a "mounting"); false for a forearm-only
  /// (table-top) arm.json, whose upper arm is a length (or only the elbow pivot) without a sensor.
  bool upper_arm_imu = true;
  SegmentConfig upper_arm;
  SegmentConfig forearm;
  SensorConfig upper_arm_sensor;
  SensorConfig forearm_sensor;
  double hook_per_cable = 2.22;  ///< hook-tip travel per cable travel (r_hook / r_cable, §4.1)
  std::string start = "npose-elbow-shoulder";
  /// The joint the `free-motion` start assumes between the two sensors: "hinge" (one axis; the
  /// sensors' segments otherwise free, e.g. the RING chain) or "flexion-pronation" (an
  /// anatomical elbow on a fixed shoulder: flexion fixed in the upper arm, pronation along the
  /// forearm; the two-segment filter tracks once calibrated). Key "elbow"; free-motion only.
  std::string elbow = "hinge";
  /// Table-top mode: the elbow centre resting on the armrest / table, body frame, m (optional key
  /// "elbow_pivot_m"; unset: default_elbow_pivot(upper_arm.length_m)).
  std::optional<Vec3> elbow_pivot_m;
  /// A torso IMU (docs/arm.md, 'Moving trunk'): optional `segments.torso` with its nominal
  /// `mounting` (v_trunk = mounting · v_sensor; its heading about the trunk's vertical is taken
  /// from it) and `sensor_position_m` (relative to the shoulder centre, trunk frame, m; no
  /// length), and `sensors.torso`. Two-IMU (free-space) boards with the scripted start only.
  bool torso_imu = false;
  SegmentConfig torso;
  SensorConfig torso_sensor;

  /// The table-top elbow pivot: elbow_pivot_m, or the default posture.
  Vec3 elbow_pivot() const { return elbow_pivot_m.value_or(default_elbow_pivot(upper_arm.length_m)); }
  /// Elbow on the armrest with the upper arm flexed 20° forward from hanging:
  /// L_ua · (0, sin 20°, −cos 20°) (docs/arm.md, "Table-top mode").
  static Vec3 default_elbow_pivot(double upper_arm_m);
  /// Start protocols this version understands: "npose-elbow-shoulder" and "free-motion" (two
  /// IMUs), "table-top" (forearm IMU only).
  static bool known_protocol(const std::string& name) {
    return name == "npose-elbow-shoulder" || name == "free-motion" || name == "table-top";
  }
};

/// Parses arm.json text. `source` names the file in error messages; sensor calibration files are
/// looked up relative to `base_dir`. Throws InputError ("arm.json: segments.forearm: missing",
/// "...length_m must be > 0", "unknown start protocol …").
ArmConfig parse_arm_config(const std::string& text, const std::string& source = "arm.json",
                           const std::filesystem::path& base_dir = {});
/// Reads and parses an arm.json file (InputError if it cannot be read).
ArmConfig read_arm_config(const std::filesystem::path& path);
/// Writes `config` as arm.json text (the format parse_arm_config reads).
std::string arm_config_json(const ArmConfig& config);

}  // namespace armtrack::arm
