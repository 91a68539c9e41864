// The arm's motion of a replayed session (live::SessionReplay: segment → body quaternions, body
// frame x right, y forward, z up, m) as files other tools open: BVH (Blender; Y-up, cm, ZXY
// Euler degrees) and OpenSim's .mot (joint angles, degrees) and .sto (segment orientations as
// quaternions, OpenSim ground X forward, Y up, Z right). Conventions in docs/exports.md.
#pragma once

#include <array>
#include <string>

#include "armtrack/core/rotation.hpp"
#include "armtrack/live/replay_api.hpp"

namespace armtrack::offline {

/// Body frame → BVH frame (X = −x: the patient's left, Y = z up, Z = y forward).
Vec3 body_to_bvh(const Vec3& v);
/// Body frame → OpenSim ground (X = y forward, Y = z up, Z = x right).
Vec3 body_to_opensim(const Vec3& v);

/// The Z, X, Y angles (rad) of R = Rz(z)·Rx(x)·Ry(y) — BVH's "Zrotation Xrotation Yrotation".
std::array<double, 3> euler_zxy(const Quat& q);

/// BVH: ROOT upper_arm (at the shoulder; 6 channels, position 0) → JOINT forearm (offset the upper
/// arm's length down, 3 channels) → End Site (the hook tip, the forearm's length down); the rest
/// pose is the N-pose; one frame per pose, frame time 1 / rate_hz.
std::string bvh_text(const live::SessionReplay& replay);

/// OpenSim motion (.mot, Storage version 1, inDegrees=yes): time from 0 and the joint angles
/// elv_angle, shoulder_elv, shoulder_rot, elbow_flexion, elbow_carrying, pro_sup.
std::string mot_text(const live::SessionReplay& replay);

/// OpenSim IMU orientations (.sto, version 3, DataType=Quaternion): time from 0, upper_arm_imu
/// and forearm_imu as "w,x,y,z" (segment → OpenSim ground; identity in the N-pose).
std::string sto_text(const live::SessionReplay& replay);

}  // namespace armtrack::offline
