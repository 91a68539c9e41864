// The arm model: calibration, joint-angle conventions, the hinge constraint, rest detection,
// hook opening, config validation, and the whole tracker on simulated sessions.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <random>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/arm/joint_angles.hpp"
#include "armtrack/arm/rest_detector.hpp"
#include "armtrack/arm/two_segment_ekf.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/simulated_arm.hpp"
#include "testing.hpp"

namespace armtrack::arm {
namespace {

using units::deg_to_rad;
using units::rad_to_deg;

double angle_deg(const Quat& a, const Quat& b) {
  return rad_to_deg(rotation_angle(a * b.conjugate()));
}

ImuSample imu(const sim::ImuReading& r, double t) {
  ImuSample s;
  s.t = t;
  s.gyr = r.gyr;
  s.acc = r.acc;
  return s;
}

/// Runs the tracker over an error-free session; returns the worst hook error after calibration.
double run_ideal(const sim::ArmSession& session, ArmTracker& tracker, double until_s) {
  double worst = 0.0;
  for (std::size_t k = 0; k < session.sample_count(); ++k) {
    const double t = session.sample_time(k);
    if (t > until_s) break;
    const auto r = session.ideal_reading(k);
    const ArmPose& p = tracker.update(imu(r.imu[0], t), imu(r.imu[1], t), r.cable_mm);
    if (p.calibration == CalibrationState::kTracking)
      worst = std::max(worst, (p.hook - session.truth(t).hook).norm());
  }
  return worst;
}

TEST(ArmCalibration, RecoversAKnownMountingFromTheStartProtocol) {
  for (std::uint64_t seed : {1u, 7u}) {
    sim::ArmSessionParams p;
    p.seed = seed;
    p.blocks = 1;
    const sim::ArmSession s(p);
    ArmTracker tracker(simulate::arm_config_of(s.description()));
    run_ideal(s, tracker, 40.0);
    const CalibrationResult& c = tracker.calibration();
    ASSERT_TRUE(c.done);
    EXPECT_LT(c.t_end, 35.0);
    // The nominal mounting is 5–15° off; the calibration finds the real one.
    EXPECT_GT(angle_deg(Quat(s.true_mounting(0)), Quat(sim::ArmSession::nominal_mounting())), 4.9);
    EXPECT_LT(angle_deg(Quat(c.upper_arm_mounting), Quat(s.true_mounting(0))), 0.1);
    EXPECT_LT(angle_deg(Quat(c.forearm_mounting), Quat(s.true_mounting(1))), 0.1);
  }
}

TEST(ArmCalibration, StaysInCalibrationWithoutTheProtocol) {
  ArmConfig c;
  c.upper_arm.length_m = 0.3;
  c.forearm.length_m = 0.33;
  ArmTracker tracker(c);
  ImuSample s;
  s.acc = Vec3(0, 0, 9.81);
  for (int k = 0; k < 2000; ++k) {
    s.t = k / c.rate_hz;
    tracker.update(s, s);
  }
  EXPECT_FALSE(tracker.calibration().done);
  EXPECT_EQ(tracker.pose().calibration, CalibrationState::kHoldStill);
}

TEST(JointAngles, ConventionsOfTheBodyFrame) {
  Quat ua, fa;
  JointAngles j;
  // Arm raised forward (shoulder flexion 90°): the elbow is in front of the shoulder (+y).
  j.shoulder_elevation = deg_to_rad(90);
  segments_from_joint_angles(j, ua, fa);
  EXPECT_NEAR((ua * Vec3(0, 0, -1) - Vec3(0, 1, 0)).norm(), 0, 1e-12);
  // Plane −90°: raised to the right side (+x), a lateral reach of the right arm.
  j.shoulder_plane = deg_to_rad(-90);
  segments_from_joint_angles(j, ua, fa);
  EXPECT_NEAR((ua * Vec3(0, 0, -1) - Vec3(1, 0, 0)).norm(), 0, 1e-12);
  // Hanging arm, elbow flexed 90°: the forearm points forward, the hinge axis stays x.
  j = JointAngles{};
  j.elbow_flexion = deg_to_rad(90);
  segments_from_joint_angles(j, ua, fa);
  EXPECT_NEAR((fa * Vec3(0, 0, -1) - Vec3(0, 1, 0)).norm(), 0, 1e-12);
  // Pronation turns the forearm about its own long axis: the long axis does not move.
  j.pronation = deg_to_rad(70);
  Quat fa2;
  segments_from_joint_angles(j, ua, fa2);
  EXPECT_NEAR((fa2 * Vec3(0, 0, -1) - fa * Vec3(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR(angle_deg(fa2, fa), 70.0, 1e-9);
  // Round trip away from the singular hanging pose.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int i = 0; i < 200; ++i) {
    JointAngles in;
    in.shoulder_plane = u(rng);
    in.shoulder_elevation = 0.2 + std::abs(u(rng)) * 1.5;
    in.shoulder_rotation = u(rng);
    in.elbow_flexion = u(rng) + 1.2;
    in.elbow_carrying = 0.2 * u(rng);
    in.pronation = u(rng);
    segments_from_joint_angles(in, ua, fa);
    const JointAngles out = joint_angles(ua, fa);
    EXPECT_NEAR(out.shoulder_plane, in.shoulder_plane, 1e-9);
    EXPECT_NEAR(out.shoulder_elevation, in.shoulder_elevation, 1e-9);
    EXPECT_NEAR(out.shoulder_rotation, in.shoulder_rotation, 1e-9);
    EXPECT_NEAR(out.elbow_flexion, in.elbow_flexion, 1e-9);
    EXPECT_NEAR(out.elbow_carrying, in.elbow_carrying, 1e-9);
    EXPECT_NEAR(out.pronation, in.pronation, 1e-9);
  }
}

TEST(JointAngles, SimulatorJointsComeBack) {
  sim::ArmSessionParams p;
  p.blocks = 1;
  const sim::ArmSession s(p);
  for (double t : {40.0, 55.0, 70.0, 80.0}) {
    const sim::ArmTruth tr = s.truth(t);
    if (tr.joints.q[sim::ArmJoints::kElevation] < 0.2) continue;
    const JointAngles j = joint_angles(tr.upper_arm, tr.forearm);
    EXPECT_NEAR(j.shoulder_elevation, tr.joints.q[sim::ArmJoints::kElevation], 1e-9);
    EXPECT_NEAR(j.elbow_flexion, tr.joints.q[sim::ArmJoints::kFlexion], 1e-9);
    EXPECT_NEAR(j.pronation, tr.joints.q[sim::ArmJoints::kPronation], 1e-9);
    EXPECT_NEAR(j.elbow_carrying, 0.0, 1e-9);
  }
}

TEST(HingeConstraint, CorrectsARelativeHeadingErrorOfTheForearm) {
  // Start the filter with the forearm's mounting turned 4° about the vertical (a relative
  // heading error the calibration could leave): the hinge (hinge ⊥ forearm axis) and the elbow's
  // acceleration must pull it back while the arm moves.
  sim::ArmSessionParams p;
  p.seed = 2;
  p.blocks = 1;
  const sim::ArmSession s(p);
  const ArmConfig cfg = simulate::arm_config_of(s.description());
  {
    const bool hinge = true;
    TwoSegmentEkfParams ep;
    ep.rate_hz = p.rate_hz;
    ep.hinge_sigma = hinge ? 0.01 : 1e3;
    TwoSegmentEkf ekf(ep);
    TwoSegmentEkfInit in;
    const Quat off = quat_from_rotvec(Vec3(0, 0, deg_to_rad(4.0)));
    in.mounting = {Quat(s.true_mounting(0)), off * Quat(s.true_mounting(1))};
    in.gyro_bias = {Vec3::Zero(), Vec3::Zero()};
    in.sensor_position = {cfg.upper_arm.sensor_position_m, cfg.forearm.sensor_position_m};
    in.length = {cfg.upper_arm.length_m, cfg.forearm.length_m};
    ekf.init(in);
    for (std::size_t k = 0; k < s.sample_count() && s.sample_time(k) < 90.0; ++k) {
      const double t = s.sample_time(k);
      const sim::ArmTruth tr = s.truth(t);
      const auto r = s.ideal_reading(k);
      std::array<Vec3, 2> alpha;
      for (int seg = 0; seg < 2; ++seg) {
        const Quat q = s.sensor_orientation(seg, t);
        alpha[seg] = q.conjugate() * (seg == 0 ? tr.alpha_upper_arm : tr.alpha_forearm);
      }
      ekf.update({r.imu[0].gyr, r.imu[1].gyr}, {r.imu[0].acc, r.imu[1].acc}, alpha, false);
    }
    const sim::ArmTruth end = s.truth(std::floor(90.0 * p.rate_hz - 1) / p.rate_hz);
    const double rel = angle_deg(ekf.segment(0).conjugate() * ekf.segment(1),
                                 end.upper_arm.conjugate() * end.forearm);
    EXPECT_LT(rel, 0.5);  // from 4° at the start
  }
}

TEST(RestDetector, QuietWindowIsRestAMovementIsNot) {
  const double rate = 96.34;
  RestDetector d({}, rate);
  std::mt19937 rng(1);
  std::normal_distribution<double> gyro_noise(0.0, 0.02), acc_noise(0.0, 0.03);
  auto noisy = [&](const Vec3& w) {
    return std::pair<Vec3, Vec3>{w + Vec3(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng)),
                                 Vec3(acc_noise(rng), acc_noise(rng), 9.81 + acc_noise(rng))};
  };
  int rest_count = 0;
  for (int k = 0; k < 200; ++k) {
    const auto [g, a] = noisy(Vec3::Zero());
    rest_count += d.update(g, a);
  }
  EXPECT_GT(rest_count, 150);  // at rest after the first window
  EXPECT_TRUE(d.at_rest());
  EXPECT_GT(d.rest_duration(), 1.0);
  // A 60° minimum-jerk turn over 1 s: never rest while it lasts.
  int moving_rest = 0;
  for (int k = 0; k < static_cast<int>(rate); ++k) {
    const double tau = k / rate;
    const double w = deg_to_rad(60) * 30 * tau * tau * (1 - tau) * (1 - tau);
    const auto [g, a] = noisy(Vec3(w, 0, 0));
    if (tau > 0.1 && tau < 0.9)
      moving_rest += d.update(g, a);
    else
      d.update(g, a);
  }
  EXPECT_EQ(moving_rest, 0);
  // A knock: one fast sample ends the rest at once.
  for (int k = 0; k < 100; ++k) d.update(Vec3::Zero(), Vec3(0, 0, 9.81));
  EXPECT_TRUE(d.at_rest());
  EXPECT_FALSE(d.update(Vec3(0.5, 0, 0), Vec3(0, 0, 9.81)));
}

TEST(HookOpening, HoldsZeroWhenClosedAndFollowsTheShiftedRestPoint) {
  const double rate = 96.34;
  HookOpening h({}, rate);
  // Thesis geometry: pulling moves the magnet towards 0; the closed rest point shifts.
  double rest = 86.98;
  auto feed = [&](double pull_mm, double seconds) {
    double out = 0;
    for (int k = 0; k < static_cast<int>(seconds * rate); ++k) out = h.update(rest - pull_mm);
    return out;
  };
  EXPECT_EQ(feed(0.0, 1.0), 0.0);
  EXPECT_NEAR(feed(20.0, 0.5), 2.22 * 20.0, 1e-9);
  EXPECT_EQ(h.direction(), -1);
  rest += 1.2;  // the magnet settles 1.2 mm further along when the hook closes
  const double settled = feed(0.0, 1.0);
  EXPECT_EQ(settled, 0.0);
  EXPECT_TRUE(h.closed());
  EXPECT_NEAR(feed(10.0, 0.5), 2.22 * 10.0, 1e-9);  // measured from the new rest point
  EXPECT_TRUE(std::isnan(h.zero_mm()) == false);
}

TEST(ArmConfig, RejectsBadConfigsWithAClearError) {
  const std::string good = R"({"rate_hz": 96.34,
    "segments": {"upper_arm": {"length_m": 0.30, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]},
                 "forearm":   {"length_m": 0.33, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]}},
    "hook": {"hook_per_cable": 2.22}, "start": "npose-elbow-shoulder"})";
  const ArmConfig c = parse_arm_config(good, "arm.json");
  EXPECT_DOUBLE_EQ(c.forearm.length_m, 0.33);
  EXPECT_NEAR(c.upper_arm.mounting(2, 0), -1.0, 1e-12);
  EXPECT_FALSE(c.upper_arm.has_sensor_position);

  auto expect_error = [](const std::string& text, const std::string& what) {
    try {
      parse_arm_config(text, "arm.json");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  auto replace = [&](std::string from, std::string to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_error(replace(R"("forearm":   {"length_m": 0.33, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]})",
                       R"("hand": {})"),
               "segments.forearm: missing segment");
  expect_error(replace(R"("length_m": 0.30)", R"("length_m": 0)"),
               "segments.upper_arm.length_m must be > 0");
  expect_error(replace("npose-elbow-shoulder", "tpose"), "unknown protocol 'tpose'");
  expect_error(replace("[-1,0,0]]}", "[1,0,0]]}"), "not a rotation matrix");
  expect_error("{not json", "not valid JSON");
  expect_error(replace(R"("hook_per_cable": 2.22)", R"("hook_per_cable": -1)"),
               "hook.hook_per_cable must be > 0");
}

TEST(ArmConfig, SensorCalibrationFromAFileRelativeToArmJsonInlineKeysOverride) {
  testing::TempDir dir;
  calib::Calibration cal;
  cal.device_id = "ua-7";
  cal.gyro_bias = Vec3(0.01, 0.02, 0.03);
  cal.acc_offset = Vec3(0.1, 0.2, 0.3);
  cal.acc_matrix(0, 1) = 0.01;
  calib::save(dir / "ua.json", cal);
  std::ofstream(dir / "arm.json") << R"({"segments": {
      "upper_arm": {"length_m": 0.30, "mounting": [[1,0,0],[0,1,0],[0,0,1]]},
      "forearm":   {"length_m": 0.33, "mounting": [[1,0,0],[0,1,0],[0,0,1]]}},
    "sensors": {"upper_arm": {"calibration": "ua.json", "acc_offset": [0, 0, 0.5]},
                "forearm": {"gyro_bias": [0.5, 0, 0]}}})";
  const ArmConfig c = read_arm_config(dir / "arm.json");
  EXPECT_EQ(c.upper_arm_sensor.device_id, "ua-7");
  EXPECT_EQ(c.upper_arm_sensor.gyro_bias, cal.gyro_bias);
  EXPECT_EQ(c.upper_arm_sensor.acc_offset, Vec3(0, 0, 0.5));
  EXPECT_DOUBLE_EQ(c.upper_arm_sensor.acc_matrix(0, 1), 0.01);
  EXPECT_EQ(c.forearm_sensor.gyro_bias, Vec3(0.5, 0, 0));
  // Written back inline, it reads the same.
  const ArmConfig back = parse_arm_config(arm_config_json(c));
  EXPECT_EQ(back.upper_arm_sensor.gyro_bias, c.upper_arm_sensor.gyro_bias);
  EXPECT_EQ(back.upper_arm_sensor.acc_matrix, c.upper_arm_sensor.acc_matrix);
  EXPECT_EQ(back.forearm_sensor.gyro_bias, c.forearm_sensor.gyro_bias);
  std::ofstream(dir / "arm.json") << R"({"segments": {
      "upper_arm": {"length_m": 0.30, "mounting": [[1,0,0],[0,1,0],[0,0,1]]},
      "forearm":   {"length_m": 0.33, "mounting": [[1,0,0],[0,1,0],[0,0,1]]}},
    "sensors": {"forearm": {"calibration": "missing.json"}}})";
  EXPECT_THROW(read_arm_config(dir / "arm.json"), InputError);
}

TEST(ArmConfig, SimulatedSessionReadsBackAsWritten) {
  // The arm.json `armtrack simulate` writes for a session (with an error profile's temperature
  // coefficients) parses to the very config the live emulation uses without the file.
  sim::ScenarioOptions so;
  so.seed = 3;
  const auto sc = sim::make_arm_session_scenario(sim::ArmSessionParams{}, so);
  const ArmConfig c = simulate::arm_config_of(*sc.scenario->arm_description());
  const ArmConfig back = parse_arm_config(arm_config_json(c));
  EXPECT_EQ(back.rate_hz, c.rate_hz);
  EXPECT_EQ(back.upper_arm.length_m, c.upper_arm.length_m);
  EXPECT_EQ(back.forearm.mounting, c.forearm.mounting);
  EXPECT_EQ(back.forearm.sensor_position_m, c.forearm.sensor_position_m);
  EXPECT_TRUE(back.forearm.has_sensor_position);
  EXPECT_EQ(back.upper_arm_sensor.gyro_temp_coeff, c.upper_arm_sensor.gyro_temp_coeff);
  EXPECT_NE(c.upper_arm_sensor.gyro_temp_coeff, Vec3::Zero());
  EXPECT_EQ(back.forearm_sensor.reference_temp_c, c.forearm_sensor.reference_temp_c);
  EXPECT_EQ(back.hook_per_cable, c.hook_per_cable);
  EXPECT_EQ(arm_config_json(back), arm_config_json(c));
}

TEST(ArmTracker, AppliesTheSensorCalibration) {
  // Error-free session with known offsets added; the calibration in the config removes them.
  sim::ArmSessionParams p;
  p.seed = 4;
  p.blocks = 1;
  const sim::ArmSession s(p);
  ArmConfig config = simulate::arm_config_of(s.description());
  const Vec3 bias[2] = {Vec3(0.03, -0.02, 0.04), Vec3(-0.05, 0.01, 0.02)};
  const Vec3 offset[2] = {Vec3(0.2, -0.3, 0.1), Vec3(-0.1, 0.25, -0.2)};
  config.upper_arm_sensor.gyro_bias = bias[0];
  config.upper_arm_sensor.acc_offset = offset[0];
  config.forearm_sensor.gyro_bias = bias[1];
  config.forearm_sensor.acc_offset = offset[1];
  ArmTracker with(config), without(simulate::arm_config_of(s.description()));
  double worst[2] = {0, 0};
  for (std::size_t k = 0; k < s.sample_count(); ++k) {
    const double t = s.sample_time(k);
    const auto r = s.ideal_reading(k);
    ImuSample a = imu(r.imu[0], t), b = imu(r.imu[1], t);
    a.gyr += bias[0];
    a.acc += offset[0];
    b.gyr += bias[1];
    b.acc += offset[1];
    int i = 0;
    for (ArmTracker* tr : {&with, &without}) {
      const ArmPose& pose = tr->update(a, b, r.cable_mm);
      if (pose.calibration == CalibrationState::kTracking)
        worst[i] = std::max(worst[i], (pose.hook - s.truth(t).hook).norm());
      ++i;
    }
  }
  EXPECT_LT(worst[0], 0.002);
  // The tracker is robust to offsets of this size either way (worst[1] is also millimetres); what
  // shows the calibration applied is the gyro offset the start protocol finds in the N-pose.
  EXPECT_LT(worst[1], 0.002);
  EXPECT_LT(with.calibration().upper_arm_gyro_bias.norm(), 1e-4);
  EXPECT_LT(with.calibration().forearm_gyro_bias.norm(), 1e-4);
  EXPECT_LT((without.calibration().upper_arm_gyro_bias - bias[0]).norm(), 1e-3);
  EXPECT_LT((without.calibration().forearm_gyro_bias - bias[1]).norm(), 1e-3);
}

TEST(ArmTracker, ErrorFreeSessionIsTrackedToTheMillimetre) {
  sim::ArmSessionParams p;
  p.seed = 4;
  p.blocks = 1;
  const sim::ArmSession s(p);
  ArmTracker tracker(simulate::arm_config_of(s.description()));
  EXPECT_LT(run_ideal(s, tracker, s.duration()), 0.002);
}

TEST(ArmTracker, ThesisErrorModelSessionStaysWithinAFewCentimetres) {
  sim::ScenarioOptions o;
  o.seed = 11;
  sim::ArmSessionParams p;
  p.blocks = 1;
  auto sc = sim::make_arm_session_scenario(p, o);
  ArmTracker tracker(simulate::arm_config_of(*sc.scenario->arm_description()));
  sim::BoardSource& src = sc.scenario->source();
  double sum = 0, n = 0;
  for (std::size_t k = 0; k < sc.session->sample_count(); ++k) {
    const double t = sc.session->sample_time(k);
    const sim::BoardReading r = src.sample(t);
    ImuSample a = imu(r.imu[0], t), b = imu(r.imu[1], t);
    a.temp_c = r.imu[0].temp_c;
    b.temp_c = r.imu[1].temp_c;
    const ArmPose& pose = tracker.update(a, b, r.cable_mm);
    const sim::ArmTruth tr = sc.session->truth(t);
    if (pose.calibration != CalibrationState::kTracking) continue;
    sum += (pose.hook - tr.hook).squaredNorm();
    n += 1;
    EXPECT_NEAR(pose.hook_open_mm, tr.hook_open_mm, 6.0) << "t " << t;
  }
  ASSERT_GT(n, 1000);
  EXPECT_LT(std::sqrt(sum / n), 0.02);
}

}  // namespace
}  // namespace armtrack::arm

namespace armtrack::arm {
namespace {

/// RMS orientation error of both segments (deg) and the final scale estimates, on an error-free
/// session whose gyros report (1 + scale)·ω.
double run_scaled(const sim::ArmSession& s, const std::array<Vec3, 2>& scale,
                  const ArmTrackerParams& params, std::array<Vec3, 2>* estimate) {
  ArmTracker tracker(simulate::arm_config_of(s.description()), params);
  double sum = 0, n = 0;
  for (std::size_t k = 0; k < s.sample_count(); ++k) {
    const double t = s.sample_time(k);
    const auto r = s.ideal_reading(k);
    ImuSample a = imu(r.imu[0], t), b = imu(r.imu[1], t);
    a.gyr = (Vec3::Ones() + scale[0]).cwiseProduct(a.gyr);
    b.gyr = (Vec3::Ones() + scale[1]).cwiseProduct(b.gyr);
    const ArmPose& p = tracker.update(a, b, r.cable_mm);
    if (p.calibration != CalibrationState::kTracking) continue;
    const sim::ArmTruth tr = s.truth(t);
    sum += std::pow(angle_deg(p.upper_arm, tr.upper_arm), 2) +
           std::pow(angle_deg(p.forearm, tr.forearm), 2);
    n += 2;
  }
  *estimate = {tracker.gyro_scale_upper_arm(), tracker.gyro_scale_forearm()};
  return std::sqrt(sum / n);
}

TEST(ArmTracker, EstimatesGyroScaleFactorErrors) {
  sim::ArmSessionParams p;
  p.seed = 5;
  p.blocks = 2;
  const sim::ArmSession s(p);
  const std::array<Vec3, 2> scale{{Vec3(0.008, -0.006, 0.007), Vec3(-0.007, 0.009, -0.008)}};
  std::array<Vec3, 2> est, ignored;
  const double with = run_scaled(s, scale, ArmTrackerParams{}, &est);
  ArmTrackerParams off;
  off.gyro_scale_init = 1e-9;  // scale-factor states frozen at zero
  const double without = run_scaled(s, scale, off, &ignored);
  // Measured: 0.05° with the scale states, 1.4° without.
  EXPECT_LT(with, 0.2) << "with " << with << "°, without " << without << "°";
  EXPECT_GT(without, 5 * with);
  // The forearm's hinge axis (x) and long axis (z) turn most: their scale errors are learnt.
  EXPECT_NEAR(est[1].x(), scale[1].x(), 0.001);
  EXPECT_NEAR(est[1].z(), scale[1].z(), 0.001);
}

}  // namespace
}  // namespace armtrack::arm
