// The `free-motion` start path of ArmTracker: no scripted protocol. Each segment's orientation
// from its own 6-D filter (fusion::Vqf, armtrack's parameters: inclination, gyro bias at rests
// and in motion); from ordinary movement the hinge axis in each sensor frame (Seel et al. 2012,
// joint_axis_estimation.hpp) and the hinge angle, which fixes the relative heading
// (hinge_angle_filter.hpp). Tracking starts once these are confident. Frames: sensor, earth
// (z up, heading of the upper arm's filter), body (earth turned about z so that the hinge axis
// points along body x when tracking starts). See docs/arm.md, 'Free-motion start'.
#pragma once

#include <array>
#include <deque>
#include <memory>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/hinge_angle_filter.hpp"
#include "armtrack/arm/joint_axis_estimation.hpp"
#include "armtrack/arm/running_mean.hpp"
#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {
class Vqf;
}

namespace armtrack::arm {

struct FreeMotionParams {
  /// A sample pair is informative for the hinge axes when either segment turns faster, rad/s.
  double motion_rate = 0.3;
  double min_motion_s = 2.0;           ///< informative samples needed before the first estimate, s
  double estimate_interval_s = 0.5;    ///< re-estimation period while calibrating, s
  std::size_t axis_samples_max = 600;  ///< informative samples kept (thinned evenly beyond)
  double correlation_s = 0.1;          ///< samples closer than this count as one in the axes' σ, s
  /// The rates the axes are fit to (and the slip watch sees) are the mean over this window (the
  /// last samples), s: a soft strap's wobble on the segment is fast, the segments' motion is
  /// not, and on raw samples the wobble dominates Seel's residual (docs/arm.md).
  double fit_smoothing_s = 0.15;
  double axis_sigma_max = 0.05;  ///< confident: 1σ of the worse hinge axis below this, rad
  /// Confident: RMS of Seel's residual below this fraction of the non-hinge motion (a hinge).
  double residual_ratio_max = 0.6;
  /// Confident: the wrong pairing of the axes' signs fits the gravity this much worse (mean
  /// normalised innovation of the hinge-angle filter, wrong / right).
  double sign_ratio_min = 3.0;
  double angle_sigma_max = 0.05;  ///< confident: σ of the hinge angle below this, rad
  double buffer_s = 60.0;         ///< samples replayed into the hinge filter at the start, s
  /// While tracking, the axes are re-fit after this much informative motion (from the current
  /// ones, over the informative motion since the calibration began) and taken when their σ is
  /// smaller, s; 0 = never.
  double refine_interval_s = 2.0;
  HingeAngleFilterParams hinge;  ///< its rate_hz is set from arm.json
  /// Strap slip (a mounting change while tracking): the hinge fit is watched over this much
  /// informative motion (exponential window), s.
  double slip_window_s = 2.0;
  /// Slip: the window's Seel residual ratio above this many times the one at calibration and at
  /// least `slip_ratio_min` (the joint no longer behaves as the calibrated hinge), or the RMS of
  /// up1·j1 − up2·j2 above as many times its value at calibration and at least `slip_vertical`
  /// (3σ of the axis fit's gravity term: the two sides no longer see the same axis), for
  /// `slip_hold_s` of informative motion in a row.
  double slip_ratio_factor = 3.0;
  double slip_ratio_min = 0.3;
  double slip_vertical = 0.15;
  double slip_hold_s = 2.0;
  /// Weights of the axis fit's two terms: Seel's gyro term and the hinge's vertical component.
  double axis_gyro_sigma = 0.3;      ///< rad/s
  double axis_gravity_sigma = 0.05;  ///< −
};

/// Mounting (rows x, y, z of v_seg = R·v_sensor) with x exactly along `x_axis` (a measured
/// axis) and z along `z_hint` made orthogonal to it.
Eigen::Matrix3d mounting_with_x(const Vec3& x_axis, const Vec3& z_hint);

/// What the free-motion start found (filled once tracking starts).
struct FreeMotionCalibration {
  bool done = false;
  double t = 0;            ///< samples from the start of the session until tracking, s
  double confidence = 0;   ///< at that moment, 0..1
  JointAxisEstimate axes;  ///< j1, j2 with consistent signs (the same physical axis)
  Eigen::Matrix3d upper_arm_mounting = Eigen::Matrix3d::Identity();  ///< v_seg = R · v_sensor
  Eigen::Matrix3d forearm_mounting = Eigen::Matrix3d::Identity();
};

class FreeMotionTracker {
 public:
  FreeMotionTracker(const ArmConfig& config, const FreeMotionParams& params);
  ~FreeMotionTracker();
  FreeMotionTracker(FreeMotionTracker&&) noexcept;
  FreeMotionTracker& operator=(FreeMotionTracker&&) noexcept;

  /// One sample of both IMUs (rad/s, m/s², sensor frames, temperature compensated).
  void update(const std::array<Vec3, 2>& gyr, const std::array<Vec3, 2>& acc);

  bool tracking() const { return cal_.done; }
  /// How many times tracking has started (1 after the first calibration; +1 after each
  /// re-calibration that followed a detected strap slip).
  int calibrations() const { return calibrations_; }
  /// Detected strap slips so far (each restarts the calibration; the 6-D filters keep running).
  int slips() const { return slips_; }
  /// How many times the axes were refined while tracking (calibration() then holds the new ones).
  int refinements() const { return refinements_; }
  /// 0..1: the weakest of the calibration's criteria (motion seen, axes' σ, hinge fit, signs,
  /// angle); tracking starts at 1.
  double confidence() const { return confidence_; }
  const FreeMotionCalibration& calibration() const { return cal_; }
  /// Segment → body at the last sample's instant (valid while tracking).
  Quat segment(int k) const;
  /// Sensor → body (valid while tracking).
  Quat sensor(int k) const;
  /// The hinge angle (θ = 0 where the shortest rotation between the axes relates the sensors), rad.
  double hinge_angle() const;
  Vec3 gyro_bias(int k) const;
  bool at_rest() const;

 private:
  struct Record {
    Vec3 w1, w2, up1, up2;
  };
  void estimate();
  void refine();
  /// Keeps an informative sample (smoothed rates `ws`) for the axes' fit, thinned evenly.
  void collect(const std::array<Vec3, 2>& ws, const Record& r);
  double correlated_samples() const;
  /// This sample's rates averaged over the smoothing window (bias corrected).
  std::array<Vec3, 2> smoothed(const Record& r);
  void watch_for_slip(const Record& r);
  void restart_calibration();
  Vec3 up(int k) const;

  ArmConfig config_;
  FreeMotionParams p_;
  std::array<std::unique_ptr<fusion::Vqf>, 2> filter_;
  std::deque<Record> buffer_;
  std::deque<std::array<Vec3, 2>> recent_;     // the last fit_smoothing_s of bias-corrected rates
  std::size_t smoothing_ = 1;                  // samples in the window
  std::vector<Vec3> w1s_, w2s_, up1s_, up2s_;  // the informative samples the axes are fit to
  std::size_t stride_ = 1, stride_count_ = 0;
  std::size_t samples_ = 0, since_estimate_ = 0, informative_ = 0;
  JointAxisEstimate axes_;
  std::unique_ptr<HingeAngleFilter> hinge_;
  double confidence_ = 0;
  Quat heading_ = Quat::Identity();   // earth → body
  std::size_t no_gravity_until_ = 0;  // after a slip: samples before this carry no gravity
  std::array<Vec3, 2> last_w_{Vec3::Zero(), Vec3::Zero()};  // this sample's rates, bias removed
  double last_rate_ = 0;                                    // this sample's hinge rate, rad/s
  std::array<Quat, 2> mounting_{Quat::Identity(), Quat::Identity()};
  FreeMotionCalibration cal_;
  int calibrations_ = 0, slips_ = 0, refinements_ = 0;
  std::size_t since_refine_ = 0;
  // The twist about segment x of upper-arm mounting · (sensor 2 → 1 at θ = 0) · forearm
  // mounting⁻¹ at calibration: kept when the axes are refined (the elbow angle's zero).
  double hinge_offset_ = 0;
  // Slip watch (while tracking): windowed means of Seel's residual², the non-hinge motion² and
  // (up1·j1 − up2·j2)², the residual ratio at calibration, and informative samples above limit.
  ExpMean slip_e2_, slip_s2_, slip_v2_;
  double ratio_cal_ = 0, vertical_cal_ = 0;
  HeldExceedance slip_held_;
};

}  // namespace armtrack::arm
