// Rotation helpers on Eigen: Hamilton quaternions w, x, y, z; q rotates sensor → earth (ENU).
// Mind Eigen's coeffs() order (x, y, z, w); see docs/design.md, 'Conventions'.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace armtrack {

using Quat = Eigen::Quaterniond;
using Vec3 = Eigen::Vector3d;

/// Quaternion of the rotation vector `rv` (axis · angle, rad). Exact for any angle, stable near 0.
Quat quat_from_rotvec(const Vec3& rv);
/// Rotation vector (axis · angle, rad, angle in [0, π]) of a unit quaternion.
Vec3 rotvec_from_quat(const Quat& q);
/// Rotation angle of a unit quaternion, rad, in [0, π].
double rotation_angle(const Quat& q);
/// Same rotation with w ≥ 0 (the canonical hemisphere for printing and comparison).
Quat canonical(const Quat& q);
/// Quaternion rotating unit vector `from` onto unit vector `to` by the shortest arc.
Quat quat_from_two_vectors(const Vec3& from, const Vec3& to);
/// Rotation about the earth's z axis (heading/yaw) by `angle` rad.
Quat quat_about_z(double angle);

/// BROAD-style error angles of an estimate against a reference, both sensor → earth.
/// Error quaternion e = q_est ⊗ q_ref* (earth frame).
struct OrientationError {
  double total = 0;        ///< 2·acos(|e_w|), rad
  double heading = 0;      ///< 2·atan(|e_z / e_w|), rad
  double inclination = 0;  ///< 2·acos(sqrt(e_w² + e_z²)), rad
};
OrientationError orientation_error(const Quat& q_est, const Quat& q_ref);
/// Signed heading part of the earth-frame error quaternion, rad in (−π, π].
double heading_error_signed(const Quat& q_est, const Quat& q_ref);

}  // namespace armtrack
