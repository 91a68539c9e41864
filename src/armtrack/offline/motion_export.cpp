#include "armtrack/offline/motion_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace armtrack::offline {

namespace {

using Mat3 = Eigen::Matrix3d;

constexpr double kDeg = 180.0 / std::numbers::pi;

// The frame changes as rotations (both proper): columns are the images of body x, y, z.
Mat3 to_bvh() {
  Mat3 m;
  m << -1, 0, 0,  //
      0, 0, 1,    //
      0, 1, 0;
  return m;
}
Mat3 to_opensim() {
  Mat3 m;
  m << 0, 1, 0,  //
      0, 0, 1,   //
      1, 0, 0;
  return m;
}

/// A segment → body rotation in another frame whose axes are `m` of the body's: m·R·mᵀ (so the
/// N-pose stays the identity there).
Mat3 in_frame(const Mat3& m, const Quat& q) {
  return m * q.normalized().toRotationMatrix() * m.transpose();
}

std::string fmt(const char* f, double v) {
  if (std::abs(v) < 5e-9) v = 0.0;  // no "-0.000000"
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

Vec3 body_to_bvh(const Vec3& v) { return to_bvh() * v; }
Vec3 body_to_opensim(const Vec3& v) { return to_opensim() * v; }

std::array<double, 3> euler_zxy(const Quat& q) {
  const Mat3 r = q.normalized().toRotationMatrix();
  // R = Rz·Rx·Ry: R21 = sin x, R01 = −sin z cos x, R11 = cos z cos x, R20 = −cos x sin y,
  // R22 = cos x cos y.
  const double x = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  double z = 0.0;
  double y = 0.0;
  if (std::abs(r(2, 1)) < 1.0 - 1e-12) {
    z = std::atan2(-r(0, 1), r(1, 1));
    y = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: all of the rotation about the vertical goes to z
    z = std::atan2(r(1, 0), r(0, 0));
  }
  return {z, x, y};
}

std::string bvh_text(const live::SessionReplay& r) {
  const double lu = r.upper_arm_length_m * 100.0;
  const double lf = r.forearm_length_m * 100.0;
  std::string out =
      "HIERARCHY\n"
      "ROOT upper_arm\n"
      "{\n"
      "\tOFFSET 0.000000 0.000000 0.000000\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT forearm\n"
      "\t{\n"
      "\t\tOFFSET 0.000000 " + fmt("%.6f", -lu) + " 0.000000\n"
      "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n"
      "\t\t{\n"
      "\t\t\tOFFSET 0.000000 " + fmt("%.6f", -lf) + " 0.000000\n"
      "\t\t}\n"
      "\t}\n"
      "}\n"
      "MOTION\n"
      "Frames: " + std::to_string(r.frames.size()) + "\n"
      "Frame Time: " + fmt("%.8f", r.rate_hz > 0 ? 1.0 / r.rate_hz : 0.01) + "\n";
  const Mat3 m = to_bvh();
  for (const auto& f : r.frames) {
    const Mat3 up = in_frame(m, f.pose.upper_arm);
    const Mat3 fore = in_frame(m, f.pose.forearm);
    const auto a = euler_zxy(Quat(up));
    const auto b = euler_zxy(Quat(up.transpose() * fore));
    out += "0.000000 0.000000 0.000000";
    for (double v : {a[0], a[1], a[2], b[0], b[1], b[2]}) out += fmt(" %.6f", v * kDeg);
    out += '\n';
  }
  return out;
}

std::string mot_text(const live::SessionReplay& r) {
  std::string out = "armtrack session " + std::to_string(r.session) + "\nversion=1\nnRows=" +
                    std::to_string(r.frames.size()) +
                    "\nnColumns=7\ninDegrees=yes\nendheader\n"
                    "time\telv_angle\tshoulder_elv\tshoulder_rot\telbow_flexion\telbow_carrying\t"
                    "pro_sup\n";
  const double t0 = r.t0();
  for (const auto& f : r.frames) {
    const auto& j = f.pose.joints;
    out += fmt("%.6f", f.pose.t - t0);
    for (double v : {j.shoulder_plane, j.shoulder_elevation, j.shoulder_rotation, j.elbow_flexion,
                     j.elbow_carrying, j.pronation})
      out += fmt("\t%.6f", v * kDeg);
    out += '\n';
  }
  return out;
}

std::string sto_text(const live::SessionReplay& r) {
  std::string out = "DataRate=" + fmt("%.6f", r.rate_hz) +
                    "\nDataType=Quaternion\nversion=3\nOpenSimVersion=4.4\nendheader\n"
                    "time\tupper_arm_imu\tforearm_imu\n";
  const Mat3 m = to_opensim();
  const double t0 = r.t0();
  for (const auto& f : r.frames) {
    out += fmt("%.6f", f.pose.t - t0);
    for (const Quat* q : {&f.pose.upper_arm, &f.pose.forearm}) {
      Quat o(in_frame(m, *q));
      if (o.w() < 0) o.coeffs() = -o.coeffs();  // one hemisphere: w ≥ 0
      out += fmt("\t%.8f", o.w()) + fmt(",%.8f", o.x()) + fmt(",%.8f", o.y()) + fmt(",%.8f", o.z());
    }
    out += '\n';
  }
  return out;
}

}  // namespace armtrack::offline
