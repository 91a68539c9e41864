// Sensor-to-segment calibration from the `npose-elbow-shoulder` start protocol, phases found online
// from the motion. See docs/arm.md, 'How it works' (step 2).
#pragma once

#include <array>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/rest_detector.hpp"

namespace armtrack::arm {

/// Rest-detector settings of the calibrated tracker (ArmTrackerParams' rest thresholds).
RestDetectorParams tracking_rest_params(const ArmTrackerParams& p);

/// One buffered sample of both IMUs (temperature compensated, sensor frames).
struct TwoImuSample {
  std::array<Vec3, 2> gyr;
  std::array<Vec3, 2> acc;
};

/// Mounting (v_segment = R·v_sensor) with z along `up_sensor` (the N-pose specific force) and x
/// along `axis_sensor` made orthogonal to it; the axis' sign is chosen to agree with `nominal`'s
/// x. Throws nothing; degenerate axes fall back to the nominal x.
Eigen::Matrix3d mounting_from_axes(const Vec3& up_sensor, const Vec3& axis_sensor,
                                   const Eigen::Matrix3d& nominal);

/// Principal rotation axis of a set of angular rates (unit; the eigenvector of Σ ω ωᵀ with the
/// largest eigenvalue), and the fraction of the rotation energy along it (1 = a perfect hinge).
Vec3 principal_axis(const std::vector<Vec3>& rates, double* planarity = nullptr);

class StartProtocolCalibrator {
 public:
  StartProtocolCalibrator(const ArmConfig& config, const ArmTrackerParams& params);
  /// Feeds one sample; returns true once, when the calibration has completed.
  bool update(const TwoImuSample& sample);
  CalibrationState state() const { return state_; }
  double progress() const;
  const CalibrationResult& result() const { return result_; }
  /// Buffered samples from the start of the session and the index where the still N-pose used
  /// for the calibration begins (the tracker replays from there).
  const std::vector<TwoImuSample>& buffer() const { return buf_; }
  std::size_t npose_begin() const { return still_begin_; }
  void reset();

 private:
  void finish();

  ArmConfig config_;
  ArmTrackerParams params_;
  double rate_hz_;
  std::array<RestDetector, 2> still_;
  std::array<RestDetector, 2> rest_;
  CalibrationState state_ = CalibrationState::kHoldStill;
  std::vector<TwoImuSample> buf_;
  std::size_t run_begin_ = 0;
  bool in_run_ = false;
  std::size_t still_begin_ = 0, still_end_ = 0;
  std::array<Vec3, 2> bias_{};
  std::vector<Vec3> elbow_rates_, shoulder_rates_;
  double elbow_angle_ = 0.0, shoulder_angle_ = 0.0;
  CalibrationResult result_;
};

}  // namespace armtrack::arm
