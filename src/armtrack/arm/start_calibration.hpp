// Sensor-to-segment calibration from the start protocols, phases found online from the motion:
// `npose-elbow-shoulder` (two IMUs) and `table-top` (the forearm IMU alone). See docs/arm.md,
// 'How it works' (step 2) and 'Table-top mode'.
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

/// Forearm mounting of the table-top start pose (forearm on the table pointing forward): y along
/// `up_sensor` (the still specific force), x along `hinge_sensor` made orthogonal to it (sign as
/// `nominal`'s x), z = x × y (along the forearm, towards the elbow).
Eigen::Matrix3d table_top_mounting(const Vec3& up_sensor, const Vec3& hinge_sensor,
                                   const Eigen::Matrix3d& nominal);

/// The still start pose of a protocol, found in the start buffer: a run of still samples that
/// lasts ≥ still_npose_min_s. Shared by both calibrators.
class StillRun {
 public:
  StillRun(const ArmTrackerParams& params, double rate_hz);
  /// Sample `idx` of the buffer is still or not. When a long enough run has just ended, returns
  /// true and sets begin/end to the span to average (its edges trimmed: the first 0.2 s, and the
  /// last rest window, inside which the movement already began).
  bool update(bool still, std::size_t idx, std::size_t& begin, std::size_t& end);
  /// Share of the shortest accepted run done, with `size` samples buffered (0 outside a run).
  double progress(std::size_t size) const;
  void reset() { in_run_ = false; }

 private:
  double min_s_, rate_hz_;
  std::size_t window_;
  std::size_t run_begin_ = 0;
  bool in_run_ = false;
};

/// One calibrated sample through a start protocol, then through the tracker: `calibrator` is fed
/// until it completes (then `start()`, which replays its buffer), afterwards `step(sample)`.
/// Sets the pose's calibration state and progress; false while still calibrating.
template <class Calibrator, class Sample, class Start, class Step>
bool calibrate_or_step(Calibrator& calibrator, const Sample& sample, ArmPose& pose, Start&& start,
                       Step&& step) {
  if (pose.calibration != CalibrationState::kTracking) {
    if (!calibrator.update(sample)) {
      pose.calibration = calibrator.state();
      pose.calibration_progress = calibrator.progress();
      return false;
    }
    start();
    pose.calibration = CalibrationState::kTracking;
  } else {
    step(sample);
  }
  pose.calibration_progress = 1.0;
  return true;
}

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
  StillRun run_;
  std::size_t still_begin_ = 0, still_end_ = 0;
  std::array<Vec3, 2> bias_{};
  std::vector<Vec3> elbow_rates_, shoulder_rates_;
  double elbow_angle_ = 0.0, shoulder_angle_ = 0.0;
  CalibrationResult result_;
};

/// One buffered sample of the forearm IMU (temperature compensated, sensor frame).
struct OneImuSample {
  Vec3 gyr;
  Vec3 acc;
};

/// The `table-top` start protocol: a still run ≥ still_npose_min_s with the forearm resting on
/// the table pointing straight forward (gyro bias; gravity = the forearm's y) → forearm lifts,
/// the elbow staying on its pivot (principal axis of the rate = the hinge, forearm x) → a rest
/// ≥ calibration_rest_s. A still pose whose gravity is more than 45° from the nominal mounting's
/// y (e.g. the arm hanging) is not taken for the start pose.
class TableTopCalibrator {
 public:
  TableTopCalibrator(const ArmConfig& config, const ArmTrackerParams& params);
  /// Feeds one sample; returns true once, when the calibration has completed.
  bool update(const OneImuSample& sample);
  CalibrationState state() const { return state_; }
  double progress() const;
  /// forearm_mounting and forearm_gyro_bias (the upper-arm fields are unused).
  const CalibrationResult& result() const { return result_; }
  const std::vector<OneImuSample>& buffer() const { return buf_; }
  /// Where the still start pose used begins and ends in buffer().
  std::size_t still_begin() const { return still_begin_; }
  std::size_t still_end() const { return still_end_; }
  void reset();

 private:
  ArmConfig config_;
  ArmTrackerParams params_;
  double rate_hz_;
  RestDetector still_;
  RestDetector rest_;
  CalibrationState state_ = CalibrationState::kHoldStill;
  std::vector<OneImuSample> buf_;
  StillRun run_;
  std::size_t still_begin_ = 0, still_end_ = 0;
  Vec3 bias_ = Vec3::Zero();
  Vec3 up_ = Vec3::UnitZ();
  std::vector<Vec3> lift_rates_;
  double lift_angle_ = 0.0;
  CalibrationResult result_;
};

}  // namespace armtrack::arm
