#include "armtrack/simulate/arm_ik.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"

namespace armtrack::simulate {
namespace {

using J = sim::ArmJoints;

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d upper_arm_frame(const sim::ArmJoints& j) {
  return rot_z(j.q[J::kPlane]) * rot_x(j.q[J::kElevation]) * rot_z(j.q[J::kAxial]);
}

}  // namespace

Vec3 elbow_position(const sim::ArmJoints& joints, const ArmLengths& arm) {
  return upper_arm_frame(joints) * Vec3(0, 0, -arm.upper_arm_m);
}

Vec3 hook_position(const sim::ArmJoints& joints, const ArmLengths& arm) {
  const Eigen::Matrix3d ua = upper_arm_frame(joints);
  // Pronation turns the forearm about its own long axis: it does not move the tip.
  const Eigen::Matrix3d fa = ua * rot_x(joints.q[J::kFlexion]);
  return ua * Vec3(0, 0, -arm.upper_arm_m) + fa * Vec3(0, 0, -arm.forearm_m);
}

std::optional<sim::ArmJoints> reach_joints(const Vec3& tip, const ArmLengths& arm,
                                           const sim::ArmJoints& keep, double side,
                                           std::optional<Vec3> elbow_direction,
                                           const JointLimits& limits) {
  const double l1 = arm.upper_arm_m, l2 = arm.forearm_m;
  const double d = tip.norm();
  if (!(d > std::abs(l1 - l2)) || !(d < l1 + l2)) return std::nullopt;
  const Vec3 n = tip / d;
  // Elbow circle: centre a·n, radius r, in the plane normal to n.
  const double a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
  const double r = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const double out = std::sin(units::deg_to_rad(20.0));
  Vec3 w = elbow_direction.value_or(Vec3(side * out, 0.0, -std::sqrt(1.0 - out * out)));
  w -= w.dot(n) * n;
  if (w.norm() < 1e-9) w = n.unitOrthogonal();
  const Vec3 elbow = a * n + r * w.normalized();

  sim::ArmJoints j = keep;
  // Upper arm: its bone (segment −z) points at the elbow: Rz(plane)·Rx(elev)·(0, 0, −1) =
  // (−sin plane · sin elev, cos plane · sin elev, −cos elev).
  const Vec3 u = elbow / l1;
  const double elevation = std::acos(std::clamp(-u.z(), -1.0, 1.0));
  const double plane = std::sin(elevation) > 1e-9 ? std::atan2(-u.x(), u.y()) : 0.0;
  // Forearm in the frame after plane and elevation: Rz(axial)·(0, sin flex, −cos flex).
  const Vec3 f = (tip - elbow) / l2;
  const Vec3 v = (rot_z(plane) * rot_x(elevation)).transpose() * f;
  const double flexion = std::acos(std::clamp(-v.z(), -1.0, 1.0));
  const double axial = std::atan2(-v.x(), v.y());
  // Continue from `keep`: the same angles, unwrapped to within ±180° of the previous ones.
  const auto near = [](double angle, double previous) {
    return previous + std::remainder(angle - previous, 2.0 * units::kPi);
  };
  j.q[J::kPlane] = near(plane, keep.q[J::kPlane]);
  j.q[J::kElevation] = elevation;
  j.q[J::kAxial] = near(axial, keep.q[J::kAxial]);
  j.q[J::kFlexion] = flexion;
  // A left arm mirrors the plane of elevation and the axial rotation about the sagittal plane.
  const double plane_right = side >= 0 ? plane : -plane;
  const double rotation_right = std::remainder((side >= 0 ? 1.0 : -1.0) * (plane + axial),
                                               2.0 * units::kPi);
  if (plane_right < limits.plane_min || plane_right > limits.plane_max ||
      elevation > limits.elevation_max || std::abs(rotation_right) > limits.rotation_max ||
      flexion < limits.flexion_min || flexion > limits.flexion_max)
    return std::nullopt;
  return j;
}

}  // namespace armtrack::simulate

namespace armtrack::simulate {

std::optional<sim::ArmJoints> table_top_joints(const Vec3& tip, const ArmLengths& arm,
                                               const sim::ArmJoints& keep,
                                               const JointLimits& limits) {
  const sim::ArmJoints home = sim::table_top_home();
  const Vec3 pivot = elbow_position(home, arm);
  const Vec3 d = tip - pivot;
  if (d.norm() < 1e-6) return std::nullopt;
  // Forearm direction in the upper arm's frame before its axial rotation:
  // Rz(axial)·(0, sin flexion, −cos flexion).
  const Vec3 local = rot_x(-home.q[J::kElevation]) * d.normalized();
  sim::ArmJoints j = keep;
  j.q[J::kPlane] = home.q[J::kPlane];
  j.q[J::kElevation] = home.q[J::kElevation];
  j.q[J::kFlexion] = std::acos(std::clamp(-local.z(), -1.0, 1.0));
  j.q[J::kAxial] = std::atan2(-local.x(), local.y());
  if (j.q[J::kFlexion] < limits.flexion_min || j.q[J::kFlexion] > limits.flexion_max ||
      std::abs(j.q[J::kPlane] + j.q[J::kAxial]) > limits.rotation_max)
    return std::nullopt;
  return j;
}

}  // namespace armtrack::simulate
