#include "armtrack/arm/board_tracker.hpp"

#include <stdexcept>

#include "armtrack/core/error.hpp"

namespace armtrack::arm {

TrackingMode tracking_mode_for(const ArmConfig& config, bool upper_arm_imu, bool forearm_imu) {
  if (!forearm_imu)
    throw InputError("arm tracking needs an IMU on the forearm (the hook is on it); the board has "
                     "none");
  if (!upper_arm_imu) {
    if (config.start != "table-top")
      throw InputError("arm.json: start: a forearm-only board is tracked in table-top mode, "
                       "which uses the 'table-top' start protocol (got '" +
                       config.start + "')");
    return TrackingMode::kTableTop;
  }
  if (!config.upper_arm_imu)
    throw InputError("arm.json: segments.upper_arm.mounting: missing (the board has an upper-arm "
                     "IMU; a table-top arm.json describes no upper-arm sensor)");
  if (config.start == "table-top")
    throw InputError("arm.json: start: 'table-top' is the forearm-only protocol, but the board "
                     "has an upper-arm IMU too (two IMUs: npose-elbow-shoulder)");
  return TrackingMode::kFreeSpace;
}

std::string tracking_mode_name(TrackingMode mode) {
  return mode == TrackingMode::kTableTop ? "table_top" : "free_space";
}

BoardTracker::BoardTracker(const ArmConfig& config, TrackingMode mode,
                           const ArmTrackerParams& params)
    : mode_(mode) {
  if (mode == TrackingMode::kTableTop) {
    one_ = std::make_unique<ForearmTracker>(config, params);
  } else {
    two_ = std::make_unique<ArmTracker>(config, params);
  }
}

const ArmPose& BoardTracker::update(const ImuSample* upper_arm, const ImuSample& forearm,
                                    double cable_mm, const ImuSample* torso) {
  if (one_) return one_->update(forearm, cable_mm);
  if (!upper_arm) throw std::logic_error("BoardTracker: free-space mode needs the upper arm");
  return two_->update(*upper_arm, forearm, cable_mm, torso);
}

const ArmPose& BoardTracker::pose() const {
  return one_ ? one_->pose() : two_->pose();
}

const CalibrationResult& BoardTracker::calibration() const {
  return one_ ? one_->calibration() : two_->calibration();
}

void BoardTracker::reset() {
  if (one_) one_->reset();
  if (two_) two_->reset();
}

std::string BoardTracker::start_protocol_help() const {
  if (one_)
    return "the start protocol 'table-top' was not found (needs >= 3 s still with the forearm "
           "resting on the table pointing forward, 3 forearm lifts with the elbow on its pivot, "
           "then a rest)";
  return "the start protocol 'npose-elbow-shoulder' was not found (needs >= 3 s still in the "
         "N-pose, 3 elbow flexion cycles, 2 shoulder flexion cycles, then a rest)";
}

}  // namespace armtrack::arm
