// The arm tracker a board's IMUs call for: upper arm + forearm → ArmTracker (free-space), the
// forearm alone → ForearmTracker (table-top); one interface for `armtrack arm`, `armtrack train`
// and the live pipeline. See docs/arm.md, 'Table-top mode'.
#pragma once

#include <memory>
#include <string>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/forearm_tracker.hpp"

namespace armtrack::arm {

/// The mode of a board with (or without) IMUs on the upper arm and the forearm and this arm.json.
/// Throws InputError, one line, when they do not fit: no forearm IMU (the hook is on it), an
/// upper-arm IMU that arm.json does not describe (no segments.upper_arm.mounting) or a start
/// protocol of the other mode.
TrackingMode tracking_mode_for(const ArmConfig& config, bool upper_arm_imu, bool forearm_imu);

std::string tracking_mode_name(TrackingMode mode);  ///< "free_space", "table_top"

class BoardTracker {
 public:
  BoardTracker(const ArmConfig& config, TrackingMode mode, const ArmTrackerParams& params = {});
  TrackingMode mode() const { return mode_; }
  /// One sample per IMU of the same instant; `upper_arm` is ignored (may be nullptr) in
  /// table-top mode and required in free-space mode; `torso` (optional) is used when arm.json
  /// has segments.torso (ArmTracker::update).
  const ArmPose& update(const ImuSample* upper_arm, const ImuSample& forearm,
                        double cable_mm = kNaN, const ImuSample* torso = nullptr);
  const ArmPose& pose() const;
  const CalibrationResult& calibration() const;
  /// Strap slips detected so far (ArmTracker::slips(); 0 in table-top mode).
  int slips() const { return two_ ? two_->slips() : 0; }
  void reset();
  /// What the mode's start protocol needs, for a "start protocol not found" message.
  std::string start_protocol_help() const;

 private:
  TrackingMode mode_;
  std::unique_ptr<ArmTracker> two_;
  std::unique_ptr<ForearmTracker> one_;
};

}  // namespace armtrack::arm
