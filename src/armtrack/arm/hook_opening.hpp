// Hook opening (mm) from the calibrated cable sensor, held at 0 while the hook is closed
// (thesis §4.1, §5.4.1). See docs/arm.md, 'How it works' (step 5).
#pragma once

#include <cmath>

namespace armtrack::arm {

struct HookOpeningParams {
  double hook_per_cable = 2.22;  ///< r_hook / r_cable
  double closed_band_mm = 2.0;   ///< cable within this of the rest point = hook closed, mm
  double settle_s = 0.3;         ///< still this long inside the band before re-zeroing, s
  double settle_span_mm = 0.15;  ///< "still": the reading moves less than this, mm
  double open_detect_mm = 4.0;   ///< a first excursion this large sets the pull direction, mm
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
  void reset();

 private:
  HookOpeningParams p_;
  double rate_hz_;
  double zero_ = NAN;
  int dir_ = 0;
  bool closed_ = true;
  double open_mm_ = 0.0;
  // Settling statistics of the readings since they entered the closed band.
  double settle_min_ = INFINITY, settle_max_ = -INFINITY, settle_sum_ = 0.0;
  long settle_n_ = 0;
};

}  // namespace armtrack::arm
