// Single-IMU position baselines on the forearm sensor: the thesis' strapdown double integration and
// the same with zero-velocity updates; body frame, m. See docs/arm.md, 'How it works'.
#pragma once

#include <deque>

#include "armtrack/arm/rest_detector.hpp"
#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::arm {

struct StrapdownParams {
  double rate_hz = kDefaultRateHz;     ///< sample rate, Hz
  bool zero_velocity_updates = false;  ///< false = the thesis' plain double integration
  double bias_gain = 0.02;             ///< per rest sample, fraction of the gyro bias error removed
  double level_gain = 0.05;            ///< per rest sample, fraction of the tilt error removed
  RestDetectorParams rest{};
};

class StrapdownTracker {
 public:
  explicit StrapdownTracker(const StrapdownParams& params);
  /// Starts at rest: sensor → body orientation, gyro bias (rad/s), sensor position (body, m) and
  /// the lever from the sensor to the point to report (sensor frame, m; e.g. the hook tip).
  void init(const Quat& sensor_to_body, const Vec3& gyro_bias, const Vec3& position,
            const Vec3& lever_sensor);
  void update(const Vec3& gyr, const Vec3& acc);
  const Quat& orientation() const { return q_; }
  const Vec3& position() const { return p_; }
  const Vec3& velocity() const { return v_; }
  /// The reported point: sensor position + lever rotated into the body frame.
  Vec3 point() const { return p_ + q_ * lever_; }
  bool at_rest() const { return rest_.at_rest(); }

 private:
  StrapdownParams params_;
  double dt_;
  RestDetector rest_;
  Quat q_ = Quat::Identity();
  Vec3 bias_ = Vec3::Zero(), p_ = Vec3::Zero(), v_ = Vec3::Zero(), lever_ = Vec3::Zero();
  Vec3 prev_gyr_ = Vec3::Zero();
  bool has_prev_ = false;
  std::deque<std::pair<Vec3, Vec3>> recent_;  // the last half-window of (gyr, acc)
};

}  // namespace armtrack::arm
