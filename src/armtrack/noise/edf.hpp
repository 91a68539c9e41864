// Equivalent degrees of freedom and chi-squared intervals as Stable32 uses them (Greenhall & Riley,
// PTTI 2003; SP 1065 for TOTVAR). See docs/noise-and-calibration.md, 'Conventions implemented'.
#pragma once

#include <cstddef>

namespace armtrack::noise {

/// Greenhall's combined EDF. alpha: frequency-noise exponent; d: phase-difference order (2 Allan,
/// 3 Hadamard); m: averaging factor; n_phase: number of phase points; overlapping: stride 1
/// instead of m; modified: the modified (phase-averaged) variance.
double greenhall_edf(int alpha, int d, std::size_t m, std::size_t n_phase, bool overlapping,
                     bool modified);

/// EDF of TOTVAR: b·(N/m) − c for white, flicker and random-walk FM (SP 1065 Table 7); for PM
/// noises (no published fit) the overlapping Allan variance's EDF.
double totvar_edf(int alpha, std::size_t m, std::size_t n_phase);

struct Bounds {
  double lo = 0.0;
  double hi = 0.0;
};

/// Two-sided chi-squared bounds of a deviation with `edf` degrees of freedom at confidence `ci`
/// (e.g. 0.683): σ·sqrt(edf/χ²(1−p)) … σ·sqrt(edf/χ²(p)), p = (1 − ci)/2.
Bounds chi2_bounds(double dev, double edf, double ci);

}  // namespace armtrack::noise
