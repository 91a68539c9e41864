// The hook-cable sensor (MTS CS109AV, 12-bit ADC) and the hook's transfer (thesis §4.1, Eq. 4.1):
// counts ↔ mm, zero point, hook opening. See docs/noise-and-calibration.md, '`armtrack calibrate`'.
#pragma once

#include <span>
#include <vector>

namespace armtrack::calib {

/// Scale in LSB/mm between two readings `distance_mm` apart (thesis: (3588 − 11)/99.4 = 36).
double two_point_scale(double lsb_a, double lsb_b, double distance_mm);
/// Median of the sizes of nominal 1 mm steps, LSB/mm (thesis Fig. 4.4: 35.5).
double median_step_scale(std::span<const double> step_sizes_lsb);
/// Sizes of the steps in a staircase trace: the difference of the medians of consecutive plateaus,
/// a plateau being a run of samples within `tolerance_lsb` of its first sample and at least
/// `min_samples` long.
std::vector<double> staircase_steps(std::span<const double> trace_lsb, double tolerance_lsb,
                                    std::size_t min_samples);
/// Zero point averaged over repeated zero readings, rounded to a whole LSB (thesis: 3074).
double average_zero(std::span<const double> zero_readings_lsb);
/// Hook-to-cable ratio r_hook / r_cable, rounded to two decimals as the thesis does (10/4.5
/// → 2.22).
double hook_ratio(double r_hook, double r_cable);

/// The thesis' percentage difference |a − b| / ((a + b)/2) · 100.
double percent_difference(double a, double b);
/// Rounds to `decimals` decimals (half away from zero) and to `digits` significant digits.
double round_decimals(double v, int decimals);
double round_significant(double v, int digits);

/// One row of Tables 4.1/4.2: the thesis rounds the calculated distance to 0.01 mm before
/// comparing and the difference to three significant digits.
struct CableRow {
  double zero_lsb = 0, open_lsb = 0, difference_lsb = 0;
  double calculated_mm = 0, measured_mm = 0, difference_pct = 0;
};
CableRow cable_row(double zero_lsb, double open_lsb, double measured_mm, double lsb_per_mm);

/// One row of Table 4.3.
struct HookRow {
  double cable_mm = 0, hook_calculated_mm = 0, hook_measured_mm = 0, difference_pct = 0;
};
HookRow hook_row(double cable_mm, double hook_measured_mm, double hook_per_cable);

}  // namespace armtrack::calib
