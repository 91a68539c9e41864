// The calibration file (JSON) the pipeline applies to every ImuSample: gyro bias, accelerometer
// offset and scale/misalignment, temperature coefficients, cable-sensor scale and zero, hook ratio,
// with the device id, the date and the recordings it came from.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "armtrack/core/sample.hpp"

namespace armtrack::calib {

struct Calibration {
  std::string device_id;
  std::string date;                                           ///< ISO 8601
  std::vector<std::string> sources;                           ///< recordings used
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();        ///< rad/s at the reference temp
  Eigen::Vector3d acc_offset = Eigen::Vector3d::Zero();       ///< m/s²
  Eigen::Matrix3d acc_matrix = Eigen::Matrix3d::Identity();   ///< scale/misalignment
  Eigen::Vector3d gyro_temp_coeff = Eigen::Vector3d::Zero();  ///< rad/s/°C
  Eigen::Vector3d acc_temp_coeff = Eigen::Vector3d::Zero();   ///< m/s²/°C
  double reference_temp_c = 25.0;
  double cable_lsb_per_mm = 35.5;
  double cable_zero_lsb = 0.0;
  double hook_per_cable = 2.22;
};

/// Corrects one sample in place: temperature (when the sample has one), offsets, matrix.
void apply(const Calibration& cal, ImuSample& s);

/// Throws InputError "WHERE: KEY = VALUE is outside the accepted range …" unless every value is
/// finite and physical (limits: core/physical_ranges.hpp).
void check_calibration(const Calibration& cal, const std::string& where);

std::string to_json(const Calibration& cal);
/// Parses and range-checks; throws InputError naming `source` and the bad key.
Calibration from_json(const std::string& text, const std::string& source);
/// Writes atomically after check_calibration(): an estimate outside the physical limits (from
/// degenerate input) is refused and nothing is written.
void save(const std::filesystem::path& path, const Calibration& cal);
Calibration load(const std::filesystem::path& path);
/// Today's date, ISO 8601 (UTC).
std::string today();

}  // namespace armtrack::calib
