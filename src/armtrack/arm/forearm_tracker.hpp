// The one-IMU (table-top) arm tracker: the forearm IMU and the hook cable, the elbow resting on a
// fixed pivot of the body frame (arm.json's elbow_pivot_m); poses in the body frame (m). See
// docs/arm.md, 'Table-top mode'.
#pragma once

#include <memory>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::arm {

class ForearmTracker {
 public:
  /// Uses ArmTrackerParams' noise model (the orientation filter's rest detection), rest and start
  /// settings. Throws InputError unless arm.json's start protocol is "table-top".
  explicit ForearmTracker(const ArmConfig& config, const ArmTrackerParams& params = {});
  ~ForearmTracker();
  ForearmTracker(ForearmTracker&&) noexcept;
  ForearmTracker& operator=(ForearmTracker&&) noexcept;

  /// One forearm sample (SI units, sensor frame; `temp_c` used when finite) and the cable sensor
  /// position in mm (NaN: `forearm.cable_mm`). Constant work per sample, except one replay of the
  /// buffered start protocol when calibration completes.
  const ArmPose& update(const ImuSample& forearm, double cable_mm = kNaN);

  const ArmPose& pose() const;
  /// The forearm fields of the start calibration (mounting, gyro bias from the still start pose).
  const CalibrationResult& calibration() const;
  /// Current gyro bias estimate, sensor frame, rad/s (start bias + the filter's).
  Vec3 gyro_bias() const;
  /// Starts over (waits for the still start pose again).
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The table-top upper arm: along shoulder → `pivot` (segment z towards the shoulder), rolled so
/// that the elbow hinge (its x) is perpendicular to both bones — the documented posture the pose
/// reports for the unmeasured upper arm. `previous` is kept when the forearm is along the upper arm.
Quat table_top_upper_arm(const Vec3& pivot, const Quat& forearm, const Quat& previous);

}  // namespace armtrack::arm
