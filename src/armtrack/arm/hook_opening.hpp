// Hook opening (mm) from the calibrated cable sensor, held at 0 while the hook is closed
// (thesis §4.1, §5.4.1). See docs/arm.md, 'How it works' (step 5).
#pragma once

#include <cmath>

namespace armtrack::arm {

struct HookOpeningParams {
  double hook_per_cable = 2.22;  ///< r_hook / r_cable
  double closed_band_mm = 2.0;   ///< cable within this of the rest point = hook closed, mm
  double settle_s = 0.15;        ///< still this long inside the band before re-zeroing, s
  double settle_span_mm = 0.15;  ///< "still": the reading moves less than this (+ its noise), mm
  /// A noisy reading must stay still longer: settle_s + noise / this, s (noise in mm).
  double settle_rate_mm_s = 4.0;
  /// After coming down from a larger opening, a reading still within this of the rest point
  /// for wide_settle_s longer is also closed: the magnet moved when the hook closed, mm.
  double wide_band_mm = 3.0;
  double wide_settle_s = 0.5;
  double zero_tau_s = 1.0;
  /// A one-sample jump larger than this (+ 3 × the noise), still for two samples before and
  /// after, is the magnet
  /// slipping on the cable: the rest point moves with it, mm.
  double step_mm = 0.3;  ///< while closed the rest point follows the reading with this τ, s
  /// An excursion this large (held 50 ms) sets the pull direction, or corrects it, mm.
  double open_detect_mm = 4.0;
  /// A reading this far (mm) from the straight-line prediction of the last two is a glitch: held,
  /// for at most `glitch_samples` samples in a row (then the new level is taken).
  double glitch_mm = 4.0;
  int glitch_samples = 2;
  double max_cable_mm = 110.0;  ///< a pull beyond this (the sensor's stroke) is no reading, mm
  double noise_tau_s = 3.0;     ///< time constant of the reading-noise estimate, s
};

class HookOpening {
 public:
  HookOpening(const HookOpeningParams& params, double rate_hz);
  /// One cable reading (mm along the stroke; NaN = none). Returns the opening, mm (≥ 0).
  double update(double cable_mm);
  double opening_mm() const { return open_mm_; }
  bool closed() const { return closed_; }
  double zero_mm() const { return zero_; }
  /// +1 if pulling increases the reading, −1 if it decreases it, 0 while unknown.
  int direction() const { return dir_; }
  /// The estimated noise of the reading (mean |second difference|), mm.
  double noise_mm() const { return noise_; }
  /// Slips of the magnet (one-sample steps) taken into the rest point so far.
  long steps() const { return steps_; }
  void reset();

 private:
  bool glitch(double x);
  void settle(double x);

  HookOpeningParams p_;
  double rate_hz_;
  double zero_ = NAN;
  int dir_ = 0;
  long dir_run_ = 0;  // samples in a row beyond open_detect_mm on the side that is not dir_
  bool closed_ = true;
  double open_mm_ = 0.0;
  // The last two accepted readings (glitch test, noise estimate) and the glitches held in a row.
  double x1_ = NAN, x2_ = NAN;
  static constexpr int kHistory = 6;  // the last readings (newest first): the step test
  double hist_[kHistory] = {NAN, NAN, NAN, NAN, NAN, NAN};
  long steps_ = 0;  // slips of the magnet taken into the rest point
  int glitch_run_ = 0;
  double noise_ = 0.0;     // EWMA of |second difference| of the readings, mm
  long noise_n_ = 0;       // second differences seen
  double peak_ = 0.0;      // the largest pull (filtered) since the hook was last closed, mm
  double filtered_ = NAN;
  // the reading low-passed (τ 0.1 s): the settling test looks at it
  // Settling statistics of the readings since they entered the closed band.
  double settle_min_ = INFINITY, settle_max_ = -INFINITY, settle_sum_ = 0.0;
  long settle_n_ = 0;
};

}  // namespace armtrack::arm
