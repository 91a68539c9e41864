// The Allan-variance family as Stable32 computes it (NIST SP 1065): ADEV … TOTDEV with noise
// identification and confidence intervals. See docs/noise-and-calibration.md, '`armtrack allan`'.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::noise {

enum class DevType { adev, oadev, mdev, hdev, ohdev, tdev, totdev };
enum class DataType { phase, freq };

std::optional<DevType> parse_dev_type(std::string_view name);
const char* dev_name(DevType dev);
/// Order of the phase difference: 2 for the Allan types, 3 for the Hadamard types.
int difference_order(DevType dev);

/// Stable32's stop ratio: the largest averaging factor of an octave/decade/all run is
/// floor(number of data points / ratio) (adev 5, oadev 4, mdev 4, tdev 4, hdev 5, ohdev 4, totdev
/// 2).
int stop_ratio(DevType dev);
std::size_t max_averaging_factor(DevType dev, std::size_t n_data);

/// Averaging factors 1, 2, 4, … ≤ max_af.
std::vector<std::size_t> octave_factors(std::size_t max_af);
/// Averaging factors 1, 2, 4, 10, 20, 40, 100, … ≤ max_af (Stable32's decade set).
std::vector<std::size_t> decade_factors(std::size_t max_af);
/// Every averaging factor 1 … max_af.
std::vector<std::size_t> all_factors(std::size_t max_af);
/// `count` log-spaced values from lo to hi, rounded to integers and de-duplicated (so fewer than
/// `count` may come back); each reported τ is then the true m·τ0.
std::vector<std::size_t> log_factors(std::size_t lo, std::size_t hi, std::size_t count);

/// Frequency → phase: x0 = 0, x[i+1] = x[i] + y[i]·τ0 (N frequency points give N+1 phase points).
std::vector<double> freq_to_phase(std::span<const double> freq, double tau0);
/// Phase → frequency: y[i] = (x[i+1] − x[i]) / τ0.
std::vector<double> phase_to_freq(std::span<const double> phase, double tau0);

struct Variance {
  double var = 0.0;   ///< variance (s² for TVAR, dimensionless/units² otherwise)
  std::size_t n = 0;  ///< number of terms Stable32 reports
};

/// The raw estimator at averaging factor m from phase data (no bias correction). n = 0 when the
/// data are too short for m.
Variance variance(DevType dev, std::span<const double> phase, std::size_t m, double tau0);

/// Number of terms Stable32 reports for `dev` at factor m with n_phase phase points (0: none).
std::size_t number_of_terms(DevType dev, std::size_t n_phase, std::size_t m);

/// EDF Stable32 uses for the confidence interval of `dev` at factor m, noise exponent alpha, with
/// n_phase phase points.
double equivalent_dof(DevType dev, int alpha, std::size_t m, std::size_t n_phase);

struct AllanPoint {
  double tau = 0.0;
  std::size_t m = 0;
  std::size_t n = 0;
  double dev = 0.0;
  double dev_lo = 0.0;  ///< lower 68.3 % bound
  double dev_hi = 0.0;  ///< upper 68.3 % bound
  int alpha = 0;        ///< identified noise exponent (frequency PSD ∝ f^α)
  double edf = 0.0;     ///< equivalent chi-squared degrees of freedom used for the bounds
};

struct AllanOptions {
  DevType dev = DevType::oadev;
  DataType data = DataType::freq;
  double rate_hz = 1.0;       ///< sample rate of the data, Hz (τ0 = 1/rate)
  double confidence = 0.683;  ///< two-sided confidence factor (Stable32's default 0.683)
  unsigned threads = 2;       ///< worker threads over the averaging factors (results identical)
};

/// Progress callback: (points done, points total); called from the calling thread only.
using Progress = std::function<void(std::size_t, std::size_t)>;

/// Full Stable32-style analysis at the given averaging factors. Factors for which the estimator
/// has no terms are skipped.
std::vector<AllanPoint> analyse(std::span<const double> data, const AllanOptions& opt,
                                std::span<const std::size_t> factors,
                                const Progress& progress = {});

}  // namespace armtrack::noise
