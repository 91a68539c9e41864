// The thesis' chapter-4 sensor figures from a stationary IMU recording as one HTML page:
// temperature drift per axis with the fitted line and r, raw vs temperature-compensated data
// and the Allan deviation of every axis with its IEEE Std 952 fits. `armtrack report` is this.
#pragma once

#include <string>

#include "armtrack/noise/allan.hpp"

namespace armtrack::offline {

struct SensorReportRun {
  std::string input;     ///< stationary IMU CSV (temperature figures only with a temp column)
  std::string output;    ///< HTML page to write
  double rate_hz = 0.0;  ///< sample rate, Hz (<= 0: from the file's t)
};

/// Progress: the Allan analysis's (factors done over all axes, total). Throws InputError for an
/// unreadable input, fewer than 100 samples, an unknown rate or an output that cannot be written.
void write_sensor_report(const SensorReportRun& run, const noise::Progress& progress = {});

}  // namespace armtrack::offline
