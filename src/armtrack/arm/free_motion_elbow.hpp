// The `free-motion` start of a fixed-shoulder arm with an anatomical elbow (arm.json "elbow":
// "flexion-pronation"): no protocol; from ordinary movement the flexion axis in the upper arm's
// sensor frame, the pronation (long) axis in the forearm's, the two 6-D filters' relative heading,
// and the upper arm's long axis from the shoulder's lever arm; then the two-segment filter takes
// over. SI units, sensor frames; body = the upper arm filter's earth turned about the vertical.
// See docs/arm.md, 'Free-motion start of an arm'.
#pragma once

#include <array>
#include <deque>
#include <memory>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/elbow_axis_estimation.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/start_calibration.hpp"

namespace armtrack::fusion {
class Vqf;
}

namespace armtrack::arm {

/// What one fit of the calibration found (the criteria of confidence at that instant).
struct ElbowFitReport {
  std::size_t fits = 0;       ///< fits concluded so far (this one included)
  double t = 0.0;             ///< when it concluded, s since the first sample
  double motion_s = 0.0;      ///< informative motion seen so far, s
  bool plausible = false;     ///< a minimum put the elbow at arm.json's upper-arm length
  double length_ratio = 0.0;  ///< the lowest-cost minimum's elbow distance / upper-arm length
  double axis_sigma = 1e9, heading_sigma = 1e9, long_sigma = 1e9;  ///< rad (plausible only)
};

/// Calibrates from ordinary movement; `update()` returns true once, when confident.
class ElbowFreeMotionCalibrator {
 public:
  ElbowFreeMotionCalibrator(const ArmConfig& config, const ElbowFreeMotionParams& params);
  ~ElbowFreeMotionCalibrator();
  ElbowFreeMotionCalibrator(ElbowFreeMotionCalibrator&&) noexcept;
  ElbowFreeMotionCalibrator& operator=(ElbowFreeMotionCalibrator&&) noexcept;

  bool update(const TwoImuSample& sample);
  /// 0..1: the weakest criterion (motion seen, axes' σ, heading σ, long axis σ).
  double confidence() const { return confidence_; }
  bool at_rest() const;
  /// Mountings and gyro biases (valid once update() returned true).
  const CalibrationResult& result() const { return result_; }
  const ElbowAxesEstimate& axes() const { return axes_; }
  /// The last concluded fit's criteria (bench_arm --free-motion --trace-calibration).
  const ElbowFitReport& last_fit() const { return report_; }
  /// 1σ of the calibrated mountings about each segment axis (x, y, z), rad: what the
  /// two-segment filter starts with.
  std::array<Vec3, 2> mounting_sigma() const;
  /// The elbow centre in the upper arm's sensor frame at the last fit (its distance from the
  /// hinge line through the shoulder is the upper arm's length), m.
  const Vec3& elbow_position() const { return elbow_position_; }
  /// The upper arm's long axis' 1σ about the flexion axis at the last fit, rad.
  double long_axis_sigma() const { return long_sigma_; }
  /// The samples from where the two-segment filter starts to the present, moved out (empty
  /// after it); replay_orientation(): both sensors' orientation (sensor → body) at the first.
  std::vector<TwoImuSample> take_replay();
  const std::array<Quat, 2>& replay_orientation() const { return replay_q_; }

 private:
  struct Entry {
    TwoImuSample s;
    Quat q1, q2;  // 6-D orientation at this sample's instant
    Vec3 w1, w2;  // bias-corrected rates
    double t;
  };
  /// What the lever-arm fit needs of one fitted sample (taken when the fit starts).
  struct LeverSample {
    Quat q1, q2;
    Vec3 w1, w2, a1, a2;  // rates and angular accelerations, sensor frames
    Vec3 y;               // the forearm sensor's acceleration (specific force − gravity)
    double t;
  };
  /// Takes the window's informative samples and starts the axes fit on them.
  void start_fit();
  /// After the axes fit: the plausibility of its minima, the confidence, finish() if confident.
  void conclude_fit();
  /// Fits elbow_position_, long_axis_ and long_sigma_ over `lever_` with these axes and heading.
  void fit_elbow_position(const ElbowAxesEstimate& axes);
  void finish();

  ArmConfig config_;
  ElbowFreeMotionParams p_;
  std::array<std::unique_ptr<fusion::Vqf>, 2> filter_;
  std::deque<Entry> buf_;
  std::size_t samples_ = 0, since_estimate_ = 0, since_all_starts_ = 0, informative_ = 0;
  ElbowAxesFit fit_;                 // the axes fit in progress (in slices, fit_budget a sample)
  std::vector<LeverSample> lever_;   // its samples for the lever-arm fit
  double fit_corr_ = 1.0;            // its samples counted as one in the σ's
  bool fit_all_starts_ = false;      // it searches from all starts (only such a fit decides)
  ElbowAxesEstimate axes_;
  Vec3 long_axis_ = Vec3::UnitZ();  // upper arm segment z, sensor frame
  Vec3 elbow_position_ = Vec3::Zero();  // elbow centre, upper arm sensor frame, m
  double long_sigma_ = 1e9;
  double confidence_ = 0.0;
  ElbowFitReport report_;
  CalibrationResult result_;
  std::vector<TwoImuSample> replay_;
  std::array<Quat, 2> replay_q_{Quat::Identity(), Quat::Identity()};
};

}  // namespace armtrack::arm
