// The one input-range layer: generous physical limits (well beyond any real sensor or arm) that
// every value read from a file or estimated by a calibration must meet, so that one huge finite
// value is refused with one line instead of turning the output into NaN (design.md, "Input limits").
#pragma once

#include <string>

#include <Eigen/Core>

namespace armtrack::ranges {

/// A closed interval [lo, hi] of accepted values, with the unit shown in error messages.
struct Range {
  double lo;
  double hi;
  const char* unit;
};

// IMU CSV cells (SI units of design.md; magnetometer µT).
inline constexpr Range kGyroRadS{-100.0, 100.0, "rad/s"};
inline constexpr Range kAccelMS2{-2000.0, 2000.0, "m/s²"};
inline constexpr Range kMagUT{-10000.0, 10000.0, "µT"};
inline constexpr Range kTemperatureC{-60.0, 150.0, "°C"};
inline constexpr Range kCableMm{-1000.0, 1000.0, "mm"};

// arm.json geometry, body/segment frames, m.
inline constexpr Range kSensorPositionM{-2.0, 2.0, "m"};

// Calibration files and the estimates `calibrate` writes.
inline constexpr Range kGyroBiasRadS{-1.0, 1.0, "rad/s"};
inline constexpr Range kAccOffsetMS2{-5.0, 5.0, "m/s²"};
inline constexpr Range kAccMatrixDiagonal{0.5, 2.0, ""};
inline constexpr Range kAccMatrixOffDiagonal{-0.5, 0.5, ""};
inline constexpr Range kGyroTempCoeff{-0.01, 0.01, "rad/s/°C"};
inline constexpr Range kAccTempCoeff{-0.1, 0.1, "m/s²/°C"};
inline constexpr Range kCableLsbPerMm{1e-3, 1e6, "LSB/mm"};  ///< |scale|
inline constexpr Range kCableZeroLsb{-1e9, 1e9, "LSB"};
inline constexpr Range kHookPerCable{1e-3, 100.0, ""};

/// True when `v` is finite and inside `r`.
bool in_range(double v, const Range& r);
/// "[lo, hi] unit", as the error messages show it.
std::string range_text(const Range& r);
/// Throws InputError "WHERE: NAME = VALUE is outside the accepted range [lo, hi] UNIT" unless
/// `v` is finite and inside `r`. `where` names the file and line (or key path), `name` the value.
void check(double v, const Range& r, const std::string& where, const std::string& name);
/// check() on each component, named NAME[0], NAME[1], NAME[2].
void check(const Eigen::Vector3d& v, const Range& r, const std::string& where,
           const std::string& name);

}  // namespace armtrack::ranges
