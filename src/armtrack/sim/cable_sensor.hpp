// The MTS CS109AV hook-cable sensor as the thesis measured it (§4.1): mm → 12-bit ADC counts, with
// dead zone, non-linear top and a shifting rest point. See docs/simulation.md, 'Cable sensor'.
#pragma once

#include <cstdint>
#include <random>

#include "armtrack/sim/board_source.hpp"

namespace armtrack::sim {

struct CableSensorParams {
  double lsb_per_mm = 35.5;           ///< ADC counts per mm in the linear range (§4.1 median step)
  double zero_counts = 11.0;          ///< counts at 0 mm (bottom of the linear range)
  double linear_top_counts = 3588.0;  ///< above this the output is non-linear
  double full_scale_counts = 4095.0;  ///< 12-bit ADC
  /// Above linear_top the output bends over: counts = top + (4095 − top)·(1 − e^(−x/k)) with x
  /// the linear excess; k = 4095 − 3588 keeps the slope continuous at 3588, then it flattens.
  double nonlinear_knee_counts = 507.0;
  double noise_counts = 0.5;           ///< 1σ ADC noise, counts
  double rest_mm = 86.98;              ///< magnet position with the hook closed (3099 counts)
  double rest_shift_span_mm = 1.7;     ///< the rest point moves within this span between movements
  double hook_per_cable = 10.0 / 4.5;  ///< r_hook / r_cable (Equation 4.1: 2.22)
};

/// Magnet position (mm along the stroke) → ADC counts, without noise. Below 0 mm the dead zone
/// reads 10 or 11 (alternating with the sub-mm position, as Figure 4.2 shows both values).
double cable_counts_exact(double magnet_mm, const CableSensorParams& p = {});
/// ADC counts → magnet position, mm, with the linear calibration the PC uses (0.02817 mm/LSB).
double cable_mm_from_counts(double counts, const CableSensorParams& p = {});
/// Hook-tip opening, mm, for a cable pull (mm) by Equation 4.1.
inline double hook_opening_mm(double cable_pull_mm, const CableSensorParams& p = {}) {
  return p.hook_per_cable * cable_pull_mm;
}

/// Physical model of the magnet on the cable: the rest point is re-drawn (uniform within the
/// span) each time the hook returns to closed.
class CableSensorModel {
 public:
  explicit CableSensorModel(CableSensorParams p = {}, std::uint64_t seed = 1);
  /// Magnet position, mm, for a cable pull (mm, 0 = hook closed). Call in time order.
  double magnet_mm(double cable_pull_mm);
  /// ADC counts with noise for a magnet position.
  double counts(double magnet_mm);
  double current_rest_mm() const { return rest_mm_; }
  const CableSensorParams& params() const { return p_; }

 private:
  CableSensorParams p_;
  std::mt19937_64 rng_;
  double rest_mm_;
  bool was_pulled_ = false;
};

/// Feeds the measured CS109AV characteristic (dead zone, non-linear top, ADC noise) through an
/// ADC model that is linear (the emulated board's default CableAdcModel: 11 counts + 35.5 LSB/mm):
/// each reading's cable_mm is replaced by the position at which the linear ADC gives the counts
/// the real sensor would. Used by `armtrack simulate` until the virtual board accepts a cable
/// characteristic; then the board should get cable_counts_exact() directly.
class LinearAdcEquivalentCableSource : public BoardSource {
 public:
  LinearAdcEquivalentCableSource(BoardSource& inner, CableSensorParams p = {},
                                 std::uint64_t seed = 1)
      : inner_(inner), model_(p, seed) {}
  int imu_count() const override { return inner_.imu_count(); }
  double duration() const override { return inner_.duration(); }
  BoardReading sample(double t) override {
    BoardReading r = inner_.sample(t);
    r.cable_mm = cable_mm_from_counts(model_.counts(r.cable_mm), model_.params());
    return r;
  }

 private:
  BoardSource& inner_;
  CableSensorModel model_;
};

}  // namespace armtrack::sim
