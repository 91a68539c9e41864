// The arm pose the arm model produces and the live pipeline streams.
#pragma once

#include <cstdint>

#include "armtrack/core/rotation.hpp"

namespace armtrack::arm {

/// What the board's IMUs let the tracker observe (docs/arm.md, "Table-top mode").
enum class TrackingMode : std::uint8_t {
  kFreeSpace,  ///< IMUs on the upper arm and the forearm, shoulder fixed
  kTableTop,   ///< one IMU on the forearm, the elbow resting on a fixed pivot
};

/// Where the session is in its start protocol (design.md `npose-elbow-shoulder`; the table-top
/// protocol has no shoulder cycles).
enum class CalibrationState : std::uint8_t {
  kHoldStill,       ///< waiting for / inside the still start pose (N-pose, or forearm on the table)
  kElbowCycles,     ///< elbow flexion–extension cycles (hinge axis; table-top: forearm lifts)
  kShoulderCycles,  ///< shoulder flexion cycles (forward direction)
  kCalibrating,     ///< free-motion start: estimating the mountings from ordinary movement
  kTracking,        ///< calibrated, tracking
};

/// Joint angles, rad (see docs/arm.md "Joint angles" for the exact conventions).
/// Shoulder: humerus relative to the body, ISB Y–X–Y sequence written in this project's body axes
/// (ISB Y = body z up): plane of elevation about z (0 = forward, −π/2 = to the right side for the
/// right arm), elevation about the rotated x (positive raises the arm), axial rotation about the
/// humerus' long axis (positive = internal for the right arm). Elbow: forearm relative to the
/// humerus, ISB Z–X–Y in body axes: flexion about the hinge (segment x, positive bends), carrying
/// angle about y, pronation about the forearm's long axis (segment z, positive = pronation of a
/// right arm).
struct JointAngles {
  double shoulder_plane = 0.0;
  double shoulder_elevation = 0.0;
  double shoulder_rotation = 0.0;
  double elbow_flexion = 0.0;
  double elbow_carrying = 0.0;
  double pronation = 0.0;
};

/// One arm pose, in the patient's body frame (origin shoulder centre, x right, y forward, z up).
/// Table-top mode: the elbow is the fixed pivot, the upper arm is not measured — `upper_arm` is
/// the documented posture (along shoulder → pivot, its roll given by the elbow hinge) and the
/// joint angles not observed (shoulder, carrying angle) are NaN.
struct ArmPose {
  double t = 0.0;                     ///< device time, s
  TrackingMode mode = TrackingMode::kFreeSpace;
  Quat upper_arm = Quat::Identity();  ///< segment → body
  Quat forearm = Quat::Identity();    ///< segment → body
  Vec3 elbow = Vec3::Zero();          ///< elbow centre, m
  Vec3 hook = Vec3::Zero();           ///< tip of the terminal device, m
  double hook_open_mm = 0.0;          ///< hook opening, mm
  CalibrationState calibration = CalibrationState::kHoldStill;
  double calibration_progress = 0.0;  ///< 0..1 within the current calibration step
  /// 0..1: how sure the start path is of the mountings and the relative heading (1 once the
  /// scripted protocol is done, 0 at a detected strap slip and back to 1 over the 10 s after it;
  /// free motion: see docs/arm.md).
  double calibration_confidence = 0.0;
  JointAngles joints{};               ///< joint angles of this pose
  bool at_rest = false;               ///< both segments still (gyro bias is being re-estimated)
};

}  // namespace armtrack::arm
