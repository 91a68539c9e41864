// Allan analysis of files: a column of phase or frequency data (Stable32 conventions) or every
// axis of an IMU CSV (overlapping ADEV with the IEEE Std 952 noise parameters), written as CSV,
// noise-params JSON and HTML plot pages. `armtrack allan` is these functions.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "armtrack/noise/allan.hpp"
#include "armtrack/noise/imu_allan.hpp"

namespace armtrack::offline {

/// The averaging factors to evaluate, given the largest one the data allow.
using FactorChoice = std::function<std::vector<std::size_t>(std::size_t max_af)>;

/// One number a line ('#' comments and blank lines skipped). Throws InputError naming the line of
/// anything else, or for fewer than 3 numbers.
std::vector<double> read_data_column(const std::string& path);

/// An IMU CSV as the six axis series gx…az (rad/s, m/s²). `rate_hz` <= 0 is replaced by the
/// file's rate. Throws InputError for fewer than 10 samples or an unknown rate.
std::vector<noise::AxisSeries> imu_axes(const std::string& path, double& rate_hz);

struct ColumnAllanRun {
  std::string input;           ///< data column file
  std::string output;          ///< CSV tau,m,n,dev,dev_lo,dev_hi,alpha
  noise::AllanOptions options;  ///< deviation, data type, rate
  FactorChoice factors;        ///< averaging factors
};

/// Reads, analyses and writes the CSV; returns the points. Throws InputError for an unreadable
/// input, too few points for any factor or an output that cannot be written.
std::vector<noise::AllanPoint> allan_of_column(const ColumnAllanRun& run,
                                               const noise::Progress& progress = {});

/// HTML page of a column's curve with the IEEE Std 952 fits; `dev_label` names its section.
void write_column_allan_plot(const std::string& path, const ColumnAllanRun& run,
                             const std::string& dev_label,
                             const std::vector<noise::AllanPoint>& points);

struct ImuAllanRun {
  std::string input;     ///< IMU CSV
  std::string output;    ///< CSV tau, m and per axis AXIS, AXIS_lo, AXIS_hi, AXIS_alpha
  double rate_hz = 0.0;  ///< sample rate, Hz (<= 0: from the file's t)
  FactorChoice factors;  ///< averaging factors
};

/// Reads, analyses every axis and writes the CSV; returns the axes' curves and parameters.
std::vector<noise::AxisResult> allan_of_imu(const ImuAllanRun& run,
                                            const noise::Progress& progress = {});

/// The noise parameters as JSON (noise/noise_params_file.hpp's format), written atomically.
void write_noise_params(const std::string& path, const std::vector<noise::AxisResult>& axes,
                        const std::string& source);

/// HTML page with one section per axis.
void write_imu_allan_plot(const std::string& path, const std::string& source,
                          const std::vector<noise::AxisResult>& axes);

}  // namespace armtrack::offline
