// Temperature coefficients by least squares (thesis §4.2, Tables 4.4 and 4.7), per axis, unit/°C.
// See docs/noise-and-calibration.md, 'Temperature coefficients'.
#pragma once

#include <span>
#include <vector>

namespace armtrack::calib {

struct LineFit {
  double slope = 0.0;      ///< units/°C
  double intercept = 0.0;  ///< value at 0 °C
  double r = 0.0;          ///< Pearson correlation coefficient
  double at(double x) const { return intercept + slope * x; }
};
LineFit fit_line(std::span<const double> x, std::span<const double> y);

/// Least-squares polynomial, coefficients c0 + c1·x + … (centred at `x0` for conditioning).
/// Samples in recording order where the fit's statistics matter (fit_temperature()).
struct PolyFit {
  double x0 = 0.0;
  std::vector<double> coef;
  double r = 0.0;    ///< correlation of the fitted values with the data
  double rss = 0.0;  ///< residual sum of squares
  double at(double x) const;
  double slope_at(double x) const;
};
PolyFit fit_poly(std::span<const double> x, std::span<const double> y, int order);

struct TemperatureModel {
  LineFit line;
  /// The order criterion chose a polynomial of order ≥ 2 (`poly`, `order`) over the line.
  bool use_poly = false;
  PolyFit poly;
  int order = 1;
  double reference_temp_c = 25.0;
  /// Bias change from the reference temperature to `temp_c`.
  double offset(double temp_c) const;
  /// The temperature coefficient, units/°C: the fitted curve's slope at `reference_temp_c`.
  double coefficient() const;
  /// Standard error of coefficient(), units/°C, from the residuals with their correlation
  /// (a slow bias wander counts as fewer independent samples): whether the sweep fixed it.
  double coefficient_se = 0.0;
};

struct TemperatureOptions {
  double reference_temp_c = 25.0;  ///< thesis: data normalised to 25 °C
  /// Highest polynomial order considered. The order is the one with the smallest Bayesian
  /// information criterion n·ln(RSS/n) + (order + 1)·ln n: a term must lower the residual by more
  /// than the noise alone would (a cubic on a truly quadratic axis only adds variance to the
  /// slope at the reference temperature).
  int max_poly_order = 3;
};
TemperatureModel fit_temperature(std::span<const double> temp_c, std::span<const double> value,
                                 const TemperatureOptions& opt = {});

/// The sense element's temperature when it follows the temperature sensor's reading `temp_c`
/// (at times `time_s`, ascending) with a first-order lag `lag_s`: fast heating and cooling then
/// look like hysteresis against the reading (§4.2.1), which biases the fitted slopes
/// (docs/noise-and-calibration.md, 'Thermal lag'). Starts at the first reading.
std::vector<double> lagged_temperature(std::span<const double> time_s,
                                       std::span<const double> temp_c, double lag_s);

struct ThermalLagOptions {
  double max_lag_s = 120.0;  ///< search range [0, max_lag_s]
  int poly_order = 3;        ///< fitted per channel while searching
};
/// The first-order thermal lag, s, that best explains several channels recorded together (one die
/// temperature drives them all): minimises Σ ln RSS of each channel's polynomial fit against
/// lagged_temperature(). Needs temperature changes faster than the lag to be determined; returns
/// 0 when no lag explains the data better.
double estimate_thermal_lag(std::span<const double> time_s, std::span<const double> temp_c,
                            std::span<const std::vector<double>> channels,
                            const ThermalLagOptions& opt = {});

}  // namespace armtrack::calib
