// The one-IMU (table-top) tracker: the table-top start calibration, the pivot, the hook tip on
// error-free and thesis-error-model sessions, and the clear errors of a board or arm.json that
// do not fit a mode.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/board_tracker.hpp"
#include "armtrack/arm/forearm_tracker.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack::arm {
namespace {

using units::deg_to_rad;
using units::rad_to_deg;
using J = sim::ArmJoints;

/// The table-top start protocol, then 40 s of forearm movements with the elbow on the pivot:
/// sweeps across the table, lifts, pronation, rests on the table.
sim::ArmSessionParams table_top_params(std::uint64_t seed) {
  sim::ArmSessionParams p;
  p.seed = seed;
  p.blocks = 0;
  p.start = sim::ArmStart::kTableTop;
  return p;
}

void append_table_moves(sim::ArmSession& s) {
  double t = s.last_key_time();
  const J home = sim::table_top_home();
  for (int i = 0; i < 6; ++i) {
    J j = home;
    j.q[J::kAxial] = deg_to_rad(i % 2 ? 40.0 : -45.0);  // across the table, both sides
    j.q[J::kFlexion] += deg_to_rad(i % 3 == 2 ? 35.0 : 3.0);
    j.q[J::kPronation] = deg_to_rad(i % 2 ? 20.0 : -15.0);
    j.q[J::kHookMm] = i % 2 ? 40.0 : 0.0;
    s.append_key(t += 1.3, j);
    s.append_key(t += 1.5, j);  // rest on the table
    s.append_key(t += 1.2, home);
    s.append_key(t += 2.5, home);
  }
}

TEST(ForearmTracker, ErrorFreeTableTopSessionKeepsThePivotAndTheHookToTheMillimetre) {
  for (std::uint64_t seed : {2u, 9u}) {
    sim::ArmSession s(table_top_params(seed));
    append_table_moves(s);
    const ArmConfig config = simulate::arm_config_of(s.description());
    ASSERT_FALSE(config.upper_arm_imu);
    ASSERT_EQ(config.start, "table-top");
    ForearmTracker tracker(config);
    double worst = 0.0, worst_flexion = 0.0;
    std::size_t tracked = 0;
    for (std::size_t k = 0; k < s.sample_count(); ++k) {
      const double t = s.sample_time(k);
      const auto r = s.ideal_reading(k);
      const ArmPose& p = tracker.update(sim::imu_sample(r.imu[1], t), r.cable_mm);
      EXPECT_EQ(p.mode, TrackingMode::kTableTop);
      if (p.calibration != CalibrationState::kTracking) continue;
      ++tracked;
      const sim::ArmTruth tr = s.truth(t);
      EXPECT_LT((p.elbow - tr.elbow).norm(), 1e-9) << "the elbow is the pivot";
      EXPECT_NEAR((p.hook - p.elbow).norm(), config.forearm.length_m, 1e-9);
      worst = std::max(worst, (p.hook - tr.hook).norm());
      worst_flexion = std::max(worst_flexion, std::abs(p.joints.elbow_flexion -
                                                       tr.joints.q[J::kFlexion]));
      EXPECT_TRUE(std::isnan(p.joints.shoulder_elevation));
      EXPECT_TRUE(std::isnan(p.joints.elbow_carrying));
    }
    ASSERT_GT(tracked, 3000u);
    EXPECT_LT(tracker.calibration().t_end, 20.0);
    // The mounting is 5–15° off nominal; the start protocol finds it.
    const Quat m(tracker.calibration().forearm_mounting);
    EXPECT_LT(rad_to_deg(rotation_angle(m * Quat(s.true_mounting(1)).conjugate())), 0.2);
    EXPECT_LT(worst, 0.003) << "seed " << seed;
    EXPECT_LT(rad_to_deg(worst_flexion), 0.5);
  }
}

TEST(ForearmTracker, ThesisErrorModelKeepsTheHookWithinACentimetre) {
  sim::ScenarioOptions o;
  o.seed = 5;
  auto session = std::make_shared<sim::ArmSession>(table_top_params(o.seed));
  append_table_moves(*session);
  sim::MotionScenarioSetup setup = sim::arm_session_setup(session, o);
  ASSERT_EQ(setup.segments, std::vector<std::string>{"forearm"});
  sim::MotionScenario sc(std::move(setup), o);
  ForearmTracker tracker(simulate::arm_config_of(*sc.arm_description()));
  double sum = 0.0, n = 0.0;
  for (std::size_t k = 0; k < session->sample_count(); ++k) {
    const double t = session->sample_time(k);
    const sim::BoardReading r = sc.source().sample(t);
    const ArmPose& p = tracker.update(sim::imu_sample(r.imu[0], t), r.cable_mm);
    if (p.calibration != CalibrationState::kTracking) continue;
    const sim::ArmTruth tr = session->truth(t);
    sum += (p.hook - tr.hook).squaredNorm();
    n += 1;
    EXPECT_LT(std::abs(p.hook.z() - tr.hook.z()), 0.02) << "tilt is held by gravity; t " << t;
  }
  ASSERT_GT(n, 3000);
  EXPECT_LT(std::sqrt(sum / n), 0.01);
}

TEST(ForearmTracker, WaitsWhenTheStillPoseIsNotTheTableTopOne) {
  ArmConfig c;
  c.upper_arm.length_m = 0.3;
  c.forearm.length_m = 0.33;
  c.forearm.mounting = sim::ArmSession::nominal_mounting();
  c.start = "table-top";
  c.upper_arm_imu = false;
  ForearmTracker tracker(c);
  // The arm hanging (two-IMU N-pose): gravity along the forearm, not along its y.
  ImuSample s;
  s.acc = c.forearm.mounting.transpose() * Vec3(0, 0, 9.81);
  for (int k = 0; k < 1500; ++k) {
    s.t = k / c.rate_hz;
    s.gyr = k % 400 < 200 ? Vec3::Zero() : Vec3(1.0, 0, 0);  // still runs and "lifts"
    tracker.update(s);
  }
  EXPECT_NE(tracker.pose().calibration, CalibrationState::kTracking);
  EXPECT_FALSE(tracker.calibration().done);
}

TEST(BoardTracker, TheModeFollowsTheIMUsAndAnUnfitBoardIsAClearError) {
  const std::string two = R"({"segments": {
      "upper_arm": {"length_m": 0.30, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]},
      "forearm":   {"length_m": 0.33, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]}}})";
  const std::string one = R"({"start": "table-top", "elbow_pivot_m": [0, 0.1, -0.28],
      "segments": {"forearm": {"length_m": 0.33, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]}}})";
  const ArmConfig c2 = parse_arm_config(two);
  const ArmConfig c1 = parse_arm_config(one);
  EXPECT_FALSE(c1.upper_arm_imu);
  EXPECT_NEAR(c1.upper_arm.length_m, std::hypot(0.1, 0.28), 1e-12);
  EXPECT_NEAR((c1.elbow_pivot() - Vec3(0, 0.1, -0.28)).norm(), 0.0, 1e-12);
  // Default pivot: the upper arm 20° forward of hanging.
  EXPECT_NEAR(c2.elbow_pivot().y(), 0.3 * std::sin(deg_to_rad(20.0)), 1e-12);
  EXPECT_EQ(tracking_mode_for(c2, true, true), TrackingMode::kFreeSpace);
  EXPECT_EQ(tracking_mode_for(c1, false, true), TrackingMode::kTableTop);

  const auto expect_error = [](auto&& f, const std::string& what) {
    try {
      f();
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  expect_error([&] { tracking_mode_for(c2, true, false); }, "needs an IMU on the forearm");
  expect_error([&] { tracking_mode_for(c2, false, true); }, "'table-top' start protocol");
  expect_error([&] { tracking_mode_for(c1, true, true); }, "segments.upper_arm.mounting");
  ArmConfig c3 = c2;
  c3.start = "table-top";
  expect_error([&] { tracking_mode_for(c3, true, true); }, "forearm-only protocol");
  expect_error([&] { ForearmTracker t(c2); }, "'table-top' start protocol");
  expect_error([&] { parse_arm_config(R"({"start": "table-top", "segments": {"forearm":
      {"length_m": 0.33, "mounting": [[1,0,0],[0,1,0],[0,0,1]]}}})"); },
               "needs elbow_pivot_m");
  expect_error([&] { parse_arm_config(R"({"start": "table-top", "elbow_pivot_m": [0, 0, 0],
      "segments": {"forearm": {"length_m": 0.33, "mounting": [[1,0,0],[0,1,0],[0,0,1]]}}})"); },
               "elbow_pivot_m: must be");
  // A two-IMU arm.json still needs its upper-arm mounting.
  expect_error([&] { parse_arm_config(R"({"segments": {"upper_arm": {"length_m": 0.3},
      "forearm": {"length_m": 0.33, "mounting": [[1,0,0],[0,1,0],[0,0,1]]}}})"); },
               "segments.upper_arm.mounting: missing");
  // Written and read back: the same table-top config.
  const ArmConfig back = parse_arm_config(arm_config_json(c1));
  EXPECT_FALSE(back.upper_arm_imu);
  EXPECT_EQ(back.start, "table-top");
  ASSERT_TRUE(back.elbow_pivot_m);
  EXPECT_NEAR((*back.elbow_pivot_m - *c1.elbow_pivot_m).norm(), 0.0, 1e-12);
}

TEST(ForearmTracker, TableTopUpperArmIsAlongShoulderToPivotWithTheHingeAcrossBothBones) {
  const Vec3 pivot = ArmConfig::default_elbow_pivot(0.3);
  for (double axial : {-0.6, 0.0, 0.5}) {
    for (double flexion : {1.2, 1.6, 2.3}) {
      const Quat truth_ua(Eigen::AngleAxisd(deg_to_rad(20.0), Vec3::UnitX()) *
                          Eigen::AngleAxisd(axial, Vec3::UnitZ()));
      const Quat fa = truth_ua * Quat(Eigen::AngleAxisd(flexion, Vec3::UnitX())) *
                      Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
      const Quat ua = table_top_upper_arm(pivot, fa, Quat::Identity());
      EXPECT_LT(rotation_angle(ua * truth_ua.conjugate()), 1e-9);
    }
  }
}

}  // namespace
}  // namespace armtrack::arm
