// Allan-deviation charts of the HTML pages of `armtrack allan --plot` and `armtrack report`:
// one axis's curve (τ in s, σ(τ) in the axis's unit) with its IEEE Std 952 fits.
#pragma once

#include <string>

#include "armtrack/io/html_report.hpp"
#include "armtrack/noise/imu_allan.hpp"

namespace armtrack::offline {

/// Log–log ADEV chart of one axis with its 68.3 % bounds, the fitted IEEE 952 lines and the
/// read-off points (N at 1 s, K at 3 s, B at the minimum).
io::Chart allan_chart(const noise::AxisResult& axis);
/// One-line summary of the parameters of an axis.
std::string params_note(const noise::AxisResult& axis);

}  // namespace armtrack::offline
