// The online, causal two-segment arm tracker that `armtrack arm` and the live pipeline feed
// sample by sample; poses in the body frame (m). See docs/arm.md, 'Use' and 'How it works'.
#pragma once

#include <memory>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/arm/elbow_axis_estimation.hpp"
#include "armtrack/arm/free_motion_tracker.hpp"
#include "armtrack/arm/strap_slip_monitor.hpp"
#include "armtrack/arm/two_segment_ekf.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::arm {

/// Tuning of ArmTracker. Defaults model the thesis' ADIS16350 (Tables 4.6, 4.9) on a real arm.
struct ArmTrackerParams {
  /// The two-segment filter's noise model (gyro/accelerometer noise and bias walks, model errors,
  /// hinge σ). Its `rate_hz` and `alpha_sigma` are not used: the tracker sets them from arm.json's
  /// rate and from the gyro noise its centred derivative averages.
  TwoSegmentEkfParams ekf;
  double gyro_bias_init = 0.003;  ///< σ of the gyro bias left after the still N-pose, rad/s
  double acc_bias_init = 0.5;     ///< σ of the power-up accelerometer bias, m/s²
  /// σ of each gyro axis' scale-factor error, − (estimated in motion; 1 %: the order of a MEMS
  /// gyro's sensitivity tolerance over temperature, the ADIS16350 class included).
  double gyro_scale_init = 0.01;
  /// σ of each accelerometer axis' scale-factor error on the free-motion start of an anatomical
  /// elbow, − (estimated in motion; 0: not estimated; 1 %: a MEMS accelerometer's sensitivity
  /// tolerance). There the upper arm's long axis comes from the forearm accelerometer's lever
  /// arm, which a 1 % scale error on one axis turns by 1–2°. The scripted start calibrates the
  /// mountings from its protocol and leaves the scale out (estimating it there cost accuracy:
  /// bench/README.md, 'Accelerometer scale factors').
  double acc_scale_init = 0.01;
  double mounting_heading_init = 0.05;  ///< σ of the calibrated hinge/forward axes, rad
  double rest_gyro_threshold = 0.035;   ///< rest: mean |ω| over the window below this, rad/s
  double rest_acc_threshold = 0.15;     ///< rest: accelerometer std over the window below, m/s²
  double rest_window_s = 0.5;           ///< rest detector window (centred on the sample), s
  double still_npose_min_s = 3.0;       ///< shortest still N-pose accepted at the start, s
  double calibration_rest_s = 1.2;      ///< rest after the shoulder cycles that ends calibration, s
  FreeMotionParams free_motion;         ///< the `free-motion` start of a hinge (free_motion_tracker.hpp)
  /// The `free-motion` start of an arm with "elbow": "flexion-pronation" (free_motion_elbow.hpp).
  ElbowFreeMotionParams free_motion_elbow;
  StrapSlipParams slip;  ///< strap-slip watch of the scripted start (strap_slip_monitor.hpp)
};

/// What the start protocol measured.
struct CalibrationResult {
  bool done = false;
  Eigen::Matrix3d upper_arm_mounting = Eigen::Matrix3d::Identity();  ///< v_seg = R · v_sensor
  Eigen::Matrix3d forearm_mounting = Eigen::Matrix3d::Identity();
  Vec3 upper_arm_gyro_bias = Vec3::Zero();  ///< rad/s, from the still N-pose
  Vec3 forearm_gyro_bias = Vec3::Zero();
  double t_end = 0.0;  ///< device time the calibration completed, s
  double confidence = 0.0;  ///< 1 for the scripted protocol; free motion: at t_end, 0..1
};

class ElbowFreeMotionCalibrator;
class MovingTrunk;

class ArmTracker {
 public:
  explicit ArmTracker(const ArmConfig& config, const ArmTrackerParams& params = {});
  ~ArmTracker();
  ArmTracker(ArmTracker&&) noexcept;
  ArmTracker& operator=(ArmTracker&&) noexcept;

  /// One sample of each IMU (same instant; SI units in the sensor frames, `temp_c` used when
  /// finite) and the cable sensor position in mm (NaN if absent; `forearm.cable_mm` is used
  /// then). Constant work per sample, except one replay of the buffered start protocol (≈ 30 s
  /// of samples) at the moment calibration completes (the flexion-pronation free-motion start
  /// spreads its fits and its replay over the samples: ElbowFreeMotionParams::fit_budget,
  /// replay_per_sample).
  /// `torso`: the torso IMU's sample of the same instant when arm.json has segments.torso
  /// (nullptr: none); with it the pose is relative to the trunk (docs/arm.md 'Moving trunk').
  const ArmPose& update(const ImuSample& upper_arm, const ImuSample& forearm,
                        double cable_mm = kNaN, const ImuSample* torso = nullptr);

  const ArmPose& pose() const;
  const CalibrationResult& calibration() const;
  /// Current gyro and accelerometer bias estimates, sensor frames.
  Vec3 gyro_bias_upper_arm() const;
  Vec3 gyro_bias_forearm() const;
  Vec3 acc_bias_upper_arm() const;
  Vec3 acc_bias_forearm() const;
  /// Current gyro scale-factor error estimates per sensor axis (measured = (1 + s)·true + bias).
  Vec3 gyro_scale_upper_arm() const;
  Vec3 gyro_scale_forearm() const;
  /// Accelerometer scale-factor error estimates per sensor axis (zero unless estimated: the
  /// free-motion start of an anatomical elbow, ArmTrackerParams::acc_scale_init).
  Vec3 acc_scale(int segment) const;
  /// The free-motion start's state (nullptr with a scripted start or "elbow": "flexion-pronation").
  const FreeMotionTracker* free_motion() const;
  /// The free-motion start of an anatomical elbow (nullptr unless arm.json says "free-motion"
  /// with "elbow": "flexion-pronation").
  const ElbowFreeMotionCalibrator* free_motion_elbow() const;
  /// Detected strap slips so far, either start path (scripted: the slipped mounting is re-opened
  /// and re-estimated while tracking goes on; free motion: FreeMotionTracker::slips()).
  int slips() const;
  /// The scripted start's strap-slip watch (its statistics; not used by the free-motion starts).
  const StrapSlipMonitor& slip_monitor() const;
  /// The two-segment filter's current mounting of segment `s` (0 upper arm, 1 forearm),
  /// v_seg = R · v_sensor.
  Eigen::Matrix3d mounting(int s) const;
  /// The moving-trunk model (torso IMU, shoulder disturbance level).
  const MovingTrunk& trunk() const;
  /// Starts over (new session: waits for the still N-pose again).
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::arm
