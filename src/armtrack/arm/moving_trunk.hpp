// The moving trunk of the two-segment tracker (docs/arm.md, 'Moving trunk'): with a torso IMU,
// the trunk's orientation (its own 6-D filter), the shoulder's acceleration for the accelerometer
// models and the trunk → body rotation; with or without one, the level of the shoulder's
// unmodelled acceleration (a disturbance common to both arm sensors). SI units; body frame = the
// two-segment filter's (z up, heading from the start protocol).
#pragma once

#include <complex>
#include <cstddef>
#include <deque>
#include <memory>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/rest_detector.hpp"
#include "armtrack/arm/running_mean.hpp"
#include "armtrack/arm/two_segment_ekf.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::fusion {
class Vqf;
}

namespace armtrack::arm {

class MovingTrunk {
 public:
  /// `delay`: samples between the newest sample and the one the filter processes (≥ 3).
  MovingTrunk(const ArmConfig& config, std::size_t delay);
  ~MovingTrunk();
  MovingTrunk(MovingTrunk&&) noexcept;
  MovingTrunk& operator=(MovingTrunk&&) noexcept;

  bool has_torso() const { return torso_ != nullptr; }
  /// The torso sample of the arm's newest instant (calibrated; nullptr: none this time).
  void add_torso(const ImuSample* torso);
  /// Tracking starts (end of the start protocol, trunk still): the trunk frame is the body
  /// frame now; the torso's heading about the vertical comes from its nominal mounting.
  void start();
  /// Before the filter processes the sample `delay` back (`live`: a sample of the stream, not
  /// the replayed protocol): sets the shoulder's acceleration and its σ on the filter; the
  /// upper arm's corrected rate, angular acceleration and accelerometer (sensor frame) refine
  /// the heading between the torso's filter and the body frame.
  void before_update(TwoSegmentEkf& ekf, bool live, const Vec3& gyr_ua, const Vec3& alpha_ua,
                     const Vec3& acc_ua);
  /// After it: the common residual updates the disturbance level.
  void after_update(const TwoSegmentEkf& ekf);
  /// Trunk → body at the newest sample (identity without a torso IMU or before start()).
  Quat trunk_to_body() const;
  /// σ of the shoulder's unmodelled acceleration the filter assumes now, m/s².
  double disturbance_sigma() const;
  /// The shoulder's acceleration given to the filter's latest update, body frame, m/s².
  const Vec3& shoulder_acc() const { return shoulder_acc_; }
  /// The torso accelerometer's bias estimate, sensor frame, m/s².
  const Vec3& torso_acc_bias() const { return torso_acc_bias_; }
  /// Heading of the torso filter's earth in the body frame, rad, and its 1σ.
  double heading() const { return std::arg(heading_sum_); }
  double heading_sigma() const;

 private:
  void first_bias(const ImuSample& torso);
  struct Entry {
    bool valid = false;
    Vec3 gyr = Vec3::Zero(), acc = Vec3::Zero();  // bias-corrected rate, specific force
    Quat q = Quat::Identity();                    // sensor → torso earth
  };
  ArmConfig config_;
  std::size_t delay_;
  std::unique_ptr<fusion::Vqf> torso_;
  RestDetector torso_rest_;
  Vec3 torso_bias_ = Vec3::Zero();  // gyro bias from the trunk's rests, rad/s
  Vec3 torso_acc_bias_ = Vec3::Zero();  // accelerometer bias, m/s²
  long torso_rest_samples_ = 0;
  // Before the first bias: the last kStillWindowS of raw samples (a still trunk turns not at all,
  // whatever its bias: the gyro's spread, not its mean, tells).
  std::deque<std::pair<Vec3, Vec3>> still_;
  Vec3 still_sum_g_ = Vec3::Zero(), still_sum_g2_ = Vec3::Zero();
  Vec3 still_sum_a_ = Vec3::Zero(), still_sum_a2_ = Vec3::Zero();
  std::deque<Entry> buf_;
  bool started_ = false;
  Quat q_cal_ = Quat::Identity();
  Vec3 acc_bias_cal_ = Vec3::Zero();  // torso_acc_bias_ at start()
  /// The torso's orientation at start() with the accelerometer bias learnt since then removed
  /// from its inclination.
  Quat q_cal() const;
  std::complex<double> heading_sum_{1.0, 0.0};
  double heading_energy_ = 0.0;  // Σ |high-passed torso acceleration|², (m/s²)² · samples
  Eigen::Vector2d mean_t_ = Eigen::Vector2d::Zero(), mean_a_ = Eigen::Vector2d::Zero();
  // Exponential means of the two accelerometers' common residual product and of its model σ².
  ExpMean residual_ms_, residual_var_;
  /// The common residual's mean square beyond what the model explains, (m/s²)² per axis.
  double residual_excess() const;
  double torso_sigma_ = 0.0;
  Vec3 shoulder_acc_ = Vec3::Zero();
};

}  // namespace armtrack::arm
