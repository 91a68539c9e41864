// The exports of a session's motion, parsed back: BVH (hierarchy, channel count, frames, frame
// time, the ZXY angles of known poses and the hook tip they put back by forward kinematics),
// OpenSim .mot (header, columns, angles in degrees) and .sto (header, quaternion columns, the
// orientation in OpenSim's ground frame); and the HTML report (values, no external resource).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>
#include <sstream>

#include "armtrack/arm/joint_angles.hpp"
#include "armtrack/offline/motion_export.hpp"
#include "armtrack/offline/session_report.hpp"

namespace armtrack::offline {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

/// Three poses at 50 Hz: the N-pose; the arm raised 90° forward with the elbow bent 90°; the
/// shoulder abducted 30° in the frontal plane, rotated 20°, elbow 45°, pronation 10°.
live::SessionReplay replay() {
  live::SessionReplay r;
  r.session = 3;
  r.patient = "P-9";
  r.rate_hz = 50;
  r.upper_arm_length_m = 0.30;
  r.forearm_length_m = 0.28;
  const std::vector<arm::JointAngles> poses = {
      {},
      {0.0, kPi / 2, 0.0, kPi / 2, 0.0, 0.0},
      {-kPi / 2, kPi / 6, 0.35, kPi / 4, 0.0, 0.17},
  };
  for (std::size_t i = 0; i < poses.size(); ++i) {
    live::LiveFrame f;
    f.seq = i;
    f.pose.t = 7.0 + 0.02 * static_cast<double>(i);
    f.pose.joints = poses[i];
    arm::segments_from_joint_angles(poses[i], f.pose.upper_arm, f.pose.forearm);
    f.pose.elbow = f.pose.upper_arm * Vec3(0, 0, -r.upper_arm_length_m);
    f.pose.hook = f.pose.elbow + f.pose.forearm * Vec3(0, 0, -r.forearm_length_m);
    r.frames.push_back(f);
  }
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::vector<double> numbers(const std::string& line, char sep = ' ') {
  std::vector<double> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, sep);)
    if (!cell.empty()) out.push_back(std::stod(cell));
  return out;
}
std::vector<std::string> cells(const std::string& line, char sep = '\t') {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, sep);) out.push_back(cell);
  return out;
}

Eigen::Matrix3d rot(char axis, double deg) {
  const Eigen::Vector3d a = axis == 'X' ? Eigen::Vector3d::UnitX()
                            : axis == 'Y' ? Eigen::Vector3d::UnitY()
                                          : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(deg / kDeg, a).toRotationMatrix();
}

TEST(MotionExport, BvhHierarchyFramesAndKnownAngles) {
  const auto r = replay();
  const auto text = bvh_text(r);
  const auto l = lines(text);
  EXPECT_EQ(l[0], "HIERARCHY");
  EXPECT_EQ(l[1], "ROOT upper_arm");
  // Joints, channels and the offsets (cm, down the Y axis of the rest pose).
  const std::regex joint(R"(^\s*(ROOT|JOINT) )");
  const std::regex channels(R"(^\s*CHANNELS (\d+))");
  int joints = 0, nchannels = 0, end_sites = 0;
  std::smatch m;
  for (const auto& s : l) {
    if (std::regex_search(s, joint)) ++joints;
    if (std::regex_search(s, m, channels)) nchannels += std::stoi(m[1]);
    if (s.find("End Site") != std::string::npos) ++end_sites;
  }
  EXPECT_EQ(joints, 2);
  EXPECT_EQ(nchannels, 9);
  EXPECT_EQ(end_sites, 1);
  EXPECT_NE(text.find("OFFSET 0.000000 -30.000000 0.000000"), std::string::npos);
  EXPECT_NE(text.find("OFFSET 0.000000 -28.000000 0.000000"), std::string::npos);
  const auto motion = std::find(l.begin(), l.end(), "MOTION");
  ASSERT_NE(motion, l.end());
  EXPECT_EQ(*(motion + 1), "Frames: 3");
  EXPECT_EQ(*(motion + 2), "Frame Time: 0.02000000");
  ASSERT_EQ(l.end() - (motion + 3), 3);
  const auto f0 = numbers(*(motion + 3));
  const auto f1 = numbers(*(motion + 4));
  ASSERT_EQ(f0.size(), 9u);
  for (double v : f0) EXPECT_NEAR(v, 0.0, 1e-6);  // the N-pose is the rest pose
  // Raised 90° forward: a rotation about the patient's right axis = −X of the BVH frame;
  // the elbow bent 90° about the same axis.
  const std::vector<double> want1 = {0, 0, 0, 0, -90, 0, 0, -90, 0};
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(f1[i], want1[i], 1e-4) << i;
  // Every frame: the channels' rotations put the end site where the tracker had the hook tip.
  for (std::size_t k = 0; k < 3; ++k) {
    const auto f = numbers(*(motion + 3 + static_cast<long>(k)));
    const Eigen::Matrix3d ru = rot('Z', f[3]) * rot('X', f[4]) * rot('Y', f[5]);
    const Eigen::Matrix3d rf = rot('Z', f[6]) * rot('X', f[7]) * rot('Y', f[8]);
    const Eigen::Vector3d tip = ru * (Eigen::Vector3d(0, -30, 0) + rf * Eigen::Vector3d(0, -28, 0));
    const Eigen::Vector3d want = body_to_bvh(r.frames[k].pose.hook) * 100.0;
    EXPECT_LT((tip - want).norm(), 1e-4) << "frame " << k << ": " << tip.transpose() << " vs "
                                         << want.transpose();
  }
}

TEST(MotionExport, EulerZxyRoundTrips) {
  for (const auto& [z, x, y] : {std::array{10.0, 20.0, 30.0}, std::array{-120.0, 80.0, 5.0},
                                std::array{170.0, -45.0, -100.0}}) {
    const Eigen::Matrix3d r = rot('Z', z) * rot('X', x) * rot('Y', y);
    const auto a = euler_zxy(Quat(r));
    EXPECT_NEAR(a[0] * kDeg, z, 1e-9);
    EXPECT_NEAR(a[1] * kDeg, x, 1e-9);
    EXPECT_NEAR(a[2] * kDeg, y, 1e-9);
  }
}

TEST(MotionExport, OpenSimMotHeaderColumnsAndDegrees) {
  const auto l = lines(mot_text(replay()));
  EXPECT_EQ(l[0], "armtrack session 3");
  EXPECT_EQ(l[1], "version=1");
  EXPECT_EQ(l[2], "nRows=3");
  EXPECT_EQ(l[3], "nColumns=7");
  EXPECT_EQ(l[4], "inDegrees=yes");
  EXPECT_EQ(l[5], "endheader");
  EXPECT_EQ(cells(l[6]), (std::vector<std::string>{"time", "elv_angle", "shoulder_elv",
                                                   "shoulder_rot", "elbow_flexion",
                                                   "elbow_carrying", "pro_sup"}));
  ASSERT_EQ(l.size(), 10u);
  const auto row = numbers(l[9], '\t');
  ASSERT_EQ(row.size(), 7u);
  EXPECT_NEAR(row[0], 0.04, 1e-9);  // time from the first frame
  EXPECT_NEAR(row[1], -90.0, 1e-4);
  EXPECT_NEAR(row[2], 30.0, 1e-4);
  EXPECT_NEAR(row[3], 0.35 * kDeg, 1e-4);
  EXPECT_NEAR(row[4], 45.0, 1e-4);
  EXPECT_NEAR(row[6], 0.17 * kDeg, 1e-4);
}

TEST(MotionExport, OpenSimStoQuaternionsInGround) {
  const auto l = lines(sto_text(replay()));
  EXPECT_EQ(l[0], "DataRate=50.000000");
  EXPECT_EQ(l[1], "DataType=Quaternion");
  EXPECT_EQ(l[2], "version=3");
  EXPECT_TRUE(l[3].starts_with("OpenSimVersion=4"));
  EXPECT_EQ(l[4], "endheader");
  EXPECT_EQ(cells(l[5]), (std::vector<std::string>{"time", "upper_arm_imu", "forearm_imu"}));
  ASSERT_EQ(l.size(), 9u);
  const auto row = cells(l[7]);
  ASSERT_EQ(row.size(), 3u);
  const auto up = numbers(row[1], ',');
  ASSERT_EQ(up.size(), 4u);
  // Raised 90° forward: about the patient's right = OpenSim's +Z, by +90°.
  const double h = std::sqrt(0.5);
  EXPECT_NEAR(up[0], h, 1e-7);
  EXPECT_NEAR(up[1], 0, 1e-7);
  EXPECT_NEAR(up[2], 0, 1e-7);
  EXPECT_NEAR(up[3], h, 1e-7);
  // In OpenSim's ground the upper arm's bone (−Y in the N-pose) then points forward (+X).
  const Quat q(up[0], up[1], up[2], up[3]);
  EXPECT_LT((q * Vec3(0, -1, 0) - Vec3(1, 0, 0)).norm(), 1e-7);
  const auto fore = numbers(row[2], ',');
  EXPECT_NEAR(fore[0], 0.0, 1e-7);  // 180° about Z in all
  EXPECT_NEAR(std::abs(fore[3]), 1.0, 1e-7);
}

TEST(SessionReport, HoldsTheValuesAndNothingExternal) {
  SessionReportInput in;
  in.session.id = 3;
  in.session.patient = "P-9";
  in.session.started_at = "2024-05-01T10:00:00Z";
  in.session.status = "complete";
  in.session.source = "demo";
  in.session.plan_json = R"({"exercises":[{"kind":"reach","repetitions":2}]})";
  for (int i = 1; i <= 3; ++i) {
    train::TrialResult t;
    t.trial = i;
    t.level = i;
    t.success = i != 2;
    t.movement_time_s = 1.5 * i;
    t.peak_speed_mps = 0.4;
    in.trials.push_back(t);
  }
  in.session.successes = 2;
  in.notes.push_back({1, "P-9", 3, "dr <b>", "2024-05-01T11:00:00Z", "Good reach & grip"});
  in.notes.push_back({2, "P-9", 4, "dr x", "2024-05-02T11:00:00Z", "another session"});
  in.replay = std::make_shared<live::SessionReplay>(replay());
  const std::string h = session_report_html(in);
  EXPECT_TRUE(h.starts_with("<!doctype html>"));
  EXPECT_NE(h.find("patient P-9"), std::string::npos);
  EXPECT_NE(h.find("2024-05-01T10:00:00Z"), std::string::npos);
  EXPECT_NE(h.find("<tr><th></th><th>reach</th></tr>"), std::string::npos);
  EXPECT_NE(h.find("<tr><td>trials</td><td>3</td></tr>"), std::string::npos);
  EXPECT_NE(h.find("<tr><td>successes</td><td>2</td></tr>"), std::string::npos);
  EXPECT_NE(h.find("<tr><td>levels</td><td>1–3</td></tr>"), std::string::npos);
  // The mean movement time (1.5 + 3 + 4.5) / 3; a metric no trial has is not listed.
  EXPECT_NE(h.find("<tr><td>movement_time_s (mean)</td><td>3</td></tr>"), std::string::npos);
  EXPECT_EQ(h.find("blocks_moved"), std::string::npos);
  EXPECT_NE(h.find("Good reach &amp; grip"), std::string::npos);
  EXPECT_NE(h.find("dr &lt;b&gt;"), std::string::npos);
  EXPECT_EQ(h.find("another session"), std::string::npos);  // another session's note
  EXPECT_NE(h.find("elbow flexion (deg)"), std::string::npos);
  EXPECT_NE(h.find("&quot;kind&quot;:&quot;reach&quot;"), std::string::npos);
  EXPECT_NE(h.find("@media print"), std::string::npos);
  for (const char* external : {"http://", "https://", "<script", "<link", "src=", "url("})
    EXPECT_EQ(h.find(external), std::string::npos) << external;
  in.replay = nullptr;
  in.replay_error = "session 3: raw log x.atlog is missing; no replay";
  EXPECT_NE(session_report_html(in).find("Not plotted: session 3: raw log x.atlog is missing"),
            std::string::npos);
}

}  // namespace
}  // namespace armtrack::offline
