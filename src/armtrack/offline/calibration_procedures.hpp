// The calibration procedures of thesis chapter 4 over recorded files (IMU CSVs; the cable
// procedure's readings CSV): each returns the calibration to save (SI units, calib/) and reports
// its findings line by line as it goes. `armtrack calibrate` is these functions.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "armtrack/calib/calibration_file.hpp"

namespace armtrack::offline {

struct CalibrationStart {
  std::vector<std::string> inputs;  ///< the recordings (their file names become `sources`)
  std::string update;               ///< calibration JSON to start from ("": the identity)
  std::string device = "unknown";   ///< device id ("unknown" keeps the updated file's)
};

/// One line of a procedure's report (no newline), given as soon as it is known.
using ReportLine = std::function<void(const std::string&)>;

/// Gyro bias from the still periods (automatic rest detection), or from the first `power_up`
/// samples when non-zero. Throws InputError for an unreadable or too short recording.
calib::Calibration gyro_bias_calibration(const CalibrationStart& start, std::size_t power_up,
                                         const ReportLine& report = {});
/// Smallest change of the temperature reading, °C, a temperature calibration accepts.
inline constexpr double kMinTemperatureSpanC = 2.0;

/// Temperature coefficients per axis (after undoing the sense elements' thermal lag). Throws
/// InputError when the temperature changed by less than kMinTemperatureSpanC.
calib::Calibration temperature_calibration(const CalibrationStart& start,
                                           const ReportLine& report = {});
/// Accelerometer offset by the flip test: inputs[0] before, inputs[1] after the flip.
calib::Calibration flip_calibration(const CalibrationStart& start, const ReportLine& report = {});
/// Accelerometer offset, scale and misalignment from six recordings: +x, −x, +y, −y, +z, −z up.
calib::Calibration six_position_calibration(const CalibrationStart& start,
                                            const ReportLine& report = {});

struct CableProcedure {
  double scale = 0.0;    ///< LSB/mm, used unless the readings have a step_lsb column
  double r_hook = 10.0;  ///< hook tip to pivot, cm
  double r_cable = 4.5;  ///< cable attachment to pivot, cm
};
/// Cable-sensor scale, zero point and hook transfer from inputs[0] (step_lsb and/or
/// zero_lsb, open_lsb, measured_mm[, hook_measured_mm]). Throws UsageError without a scale.
calib::Calibration cable_calibration(const CalibrationStart& start, const CableProcedure& cable,
                                     const ReportLine& report = {});

}  // namespace armtrack::offline
