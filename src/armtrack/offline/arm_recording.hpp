// A recording (IMU CSV with forearm.* and, for free-space, upper_arm.* columns, optional
// cable_mm) run through the online tracker of its IMUs (arm::BoardTracker; forearm only: table-top), writing the pose CSV (positions m, quaternions sensor ->
// earth, joint angles rad). `armtrack arm` is this function.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"

namespace armtrack::offline {

struct ArmRecordingRun {
  std::string input;          ///< IMU CSV
  arm::ArmConfig config;      ///< the arm (arm.json with any calibrations applied)
  std::string config_name;    ///< where `config` came from, for messages
  std::string output;         ///< pose CSV to write
  bool joints = false;        ///< also write the joint angles
};

struct ArmRecordingResult {
  bool completed = false;   ///< false: interrupted, nothing written
  std::size_t poses = 0;    ///< rows written
  double calibrated_t = 0;  ///< end of the start protocol, s
};

struct ArmRecordingHooks {
  /// One line of information or a warning (no newline), in order.
  std::function<void(const std::string&)> message;
  /// Percentage of samples tracked, called when it changes; 100 comes once, after the last sample.
  std::function<void(int percent)> progress;
  /// Polled before every sample; true stops the run (completed = false, nothing written).
  std::function<bool()> interrupted;
};

/// The pose CSV's columns: t, elbow_*, hook_*, hook_open_mm, upper_arm.q*, forearm.q*,
/// calibrated, at_rest and, with `joints`, the six joint angles.
std::vector<std::string> arm_pose_columns(bool joints);

/// Throws InputError for an unreadable input, a missing segment, fewer than two samples, a start
/// protocol not found in the recording or an output that cannot be written.
ArmRecordingResult track_arm_recording(const ArmRecordingRun& run,
                                       const ArmRecordingHooks& hooks = {});

}  // namespace armtrack::offline
