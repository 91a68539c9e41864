// Strap-slip watch of the scripted start path: reads the two-segment filter's normalised
// innovations (dimensionless χ² values) sample by sample and says which segment's sensor slipped.
// See docs/arm.md, 'Strap slip'.
#pragma once

#include <algorithm>
#include <array>

#include "armtrack/arm/running_mean.hpp"
#include "armtrack/arm/two_segment_ekf.hpp"

namespace armtrack::arm {

struct StrapSlipParams {
  bool enabled = true;
  /// A sample counts for the slow window when either segment turns faster than this, rad/s (0:
  /// every sample; a tilted sensor shows at rest too, in the gravity it sees).
  double motion_rate = 0.0;
  double window_s = 2.0;  ///< window of the innovation statistic (informative motion), s
  /// Window of the onset estimate (every sample): the slip began where this fast mean last
  /// crossed the limit before the slow window's run above it began, s.
  double onset_window_s = 0.1;
  /// The running level the window is compared with: mean over this much informative motion,
  /// updated only while the window is not above the limit, s.
  double level_s = 60.0;
  /// Informative motion after calibration (or after a slip) that only builds the level, s.
  double settle_s = 10.0;
  /// Slip of a segment: its window's mean accelerometer NIS above `factor` × its level and above
  /// `floor` (χ², 3 degrees of freedom: mean 3 when the model holds), for `hold_s` of
  /// informative motion in a row.
  double factor = 4.0;
  double floor = 6.0;
  double hold_s = 1.0;
  /// Each sample's NIS is clipped at this before it is averaged: a knock on the sensor (a few
  /// samples of huge innovations) does not fill the window, a slip (every sample off) does.
  double nis_clip = 50.0;
  /// σ the slipped sensor's mounting (and orientation, with it) is re-opened with, rad.
  double reopen_sigma = 0.35;
  /// On a slip the filter goes back to before the onset (snapshots every snapshot_s, kept over
  /// lookback_s) and re-opens the mounting onset_lead_s before the run above the limit began.
  double snapshot_s = 1.0;
  double lookback_s = 20.0;
  double onset_lead_s = 0.0;
};

class StrapSlipMonitor {
 public:
  StrapSlipMonitor(const StrapSlipParams& params, double rate_hz);

  /// One filter update's innovations; `informative` as StrapSlipParams::motion_rate says.
  /// Returns the segment (TwoSegmentEkf::kUpperArm / kForearm) whose strap slipped at this
  /// sample, or −1. After a slip the watch settles again before it can fire.
  int update(const TwoSegmentEkf::Innovation& nis, bool informative);
  /// Starts over (at the end of a calibration).
  void reset();
  int slips() const { return slips_; }
  /// The latest slip's onset, in samples fed (informative or not): the fast mean's last
  /// up-crossing at or before the slow window's run above the limit began.
  long onset() const { return onset_; }
  /// 0 at a detected slip, rising to 1 over the settle period that follows (1 before any slip).
  double settled() const {
    return slips_ == 0 ? 1.0 : 1.0 - static_cast<double>(settle_) / std::max(settle_total_, 1.0);
  }
  /// The highest window / limit seen while armed (a clean session's margin: below 1), −.
  double peak_ratio() const { return peak_; }

 private:
  long onset(std::size_t s, long run_start) const;

  StrapSlipParams p_;
  double rate_hz_;
  std::array<ExpMean, 2> window_, level_;
  std::array<HeldExceedance, 2> held_;
  std::array<ExpMean, 2> fast_;
  static constexpr std::size_t kCrossings = 16;
  std::array<std::array<long, kCrossings>, 2> crossing_{};  // fast mean's up-crossings (ring)
  std::array<std::size_t, 2> crossings_{{0, 0}};            // how many so far
  std::array<bool, 2> fast_over_{{false, false}};
  long settle_ = 0;  // informative samples of the settle period still to go
  long samples_ = 0, onset_ = 0;
  double peak_ = 0;
  double settle_total_ = 1;
  int slips_ = 0;
};

}  // namespace armtrack::arm
