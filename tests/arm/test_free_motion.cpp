// The free-motion start: hinge-axis estimation from gyros, the hinge-angle filter, and the
// tracker calibrating itself from ordinary movement of a simulated hinge chain.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/hinge_angle_filter.hpp"
#include "armtrack/arm/joint_axis_estimation.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/hinge_chain.hpp"

namespace armtrack::arm {
namespace {

using units::deg_to_rad;
using units::rad_to_deg;

/// Angle between two axes regardless of sign, degrees.
double axis_error_deg(const Vec3& a, const Vec3& b) {
  return rad_to_deg(std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))));
}

/// A chain whose sensors sit ≥ 30° off the nominal (identity) mounting, with gyro biases and noise.
sim::HingeChainParams mis_mounted(std::uint64_t seed) {
  sim::HingeChainParams p;
  p.seed = seed;
  p.duration_s = 40.0;
  p.upper_mounting = quat_from_rotvec(deg_to_rad(35.0) * Vec3(1, 0.5, -0.3).normalized());
  p.fore_mounting = quat_from_rotvec(deg_to_rad(40.0) * Vec3(-0.2, 1, 0.6).normalized());
  p.upper_gyro_bias = Vec3(0.01, -0.015, 0.008);
  p.fore_gyro_bias = Vec3(-0.012, 0.006, 0.014);
  p.gyro_noise = 0.002;
  p.acc_noise = 0.002;
  p.still_start_s = 2.0;
  return p;
}

ArmConfig free_motion_config(double rate_hz) {
  ArmConfig c;
  c.rate_hz = rate_hz;
  c.upper_arm.length_m = 0.3;
  c.forearm.length_m = 0.3;
  c.start = "free-motion";
  return c;
}

ImuSample imu(const Vec3& gyr, const Vec3& acc, double t) {
  ImuSample s;
  s.t = t;
  s.gyr = gyr;
  s.acc = acc;
  return s;
}

TEST(JointAxisEstimation, FindsTheHingeInBothSensorFramesFromGyrosAlone) {
  sim::HingeChainParams p = mis_mounted(3);
  p.upper_gyro_bias = p.fore_gyro_bias = Vec3::Zero();
  p.gyro_noise = 0;
  const auto s = sim::hinge_chain_session(p);
  std::vector<Vec3> w1, w2;
  for (const auto& x : s) {
    w1.push_back(x.upper_gyr);
    w2.push_back(x.fore_gyr);
  }
  const JointAxisEstimate e = estimate_joint_axes(w1, w2);
  ASSERT_TRUE(e.valid);
  // The hinge is segment x: in the sensor frames mounting⁻¹ · x.
  EXPECT_LT(axis_error_deg(e.j1, p.upper_mounting.conjugate() * Vec3::UnitX()), 0.1);
  EXPECT_LT(axis_error_deg(e.j2, p.fore_mounting.conjugate() * Vec3::UnitX()), 0.1);
  EXPECT_LT(e.residual_rms, 1e-3 * e.signal_rms);
  EXPECT_LT(e.sigma, deg_to_rad(0.1));
}

TEST(JointAxisEstimation, TooFewSamplesAreInvalid) {
  EXPECT_FALSE(
      estimate_joint_axes(std::vector<Vec3>(5, Vec3::UnitX()), std::vector<Vec3>(5, Vec3::UnitY()))
          .valid);
}

TEST(HingeAngleFilter, GravityGivesTheAngleOfATiltedHinge) {
  const Vec3 j1 = Vec3(1, 1, 0).normalized(), j2 = Vec3::UnitY();
  HingeAngleFilter f(HingeAngleFilterParams{}, j1, j2);
  const Quat r12 = quat_from_two_vectors(j2, j1) * quat_from_rotvec(j2 * 0.7);
  const Vec3 up2 = Vec3(0.3, 0.2, 0.9).normalized();
  double theta = 0, sigma = 0;
  ASSERT_TRUE(f.gravity_angle(r12 * up2, up2, &theta, &sigma));
  EXPECT_NEAR(theta, 0.7, 1e-12);
  // A vertical hinge says nothing about its angle.
  EXPECT_FALSE(f.gravity_angle(r12 * j2, j2, &theta, &sigma));
}

TEST(HingeAngleFilter, NewAxesKeepTheRelativeOrientation) {
  const Vec3 j1 = Vec3(1, 0.2, 0).normalized(), j2 = Vec3(0.1, 1, 0.3).normalized();
  HingeAngleFilter f(HingeAngleFilterParams{}, j1, j2);
  f.init(0.9, 0.01);
  const Quat before = f.relative();
  // The same axes: nothing changes.
  f.set_axes(j1, j2);
  EXPECT_NEAR(f.angle(), 0.9, 1e-12);
  // Axes 2° off each: the relative rotation moves by less than that (the angle re-projected:
  // 1.80° here), not by keeping θ (2.19°) nor by the shift of the angle's zero (3.0°).
  const Quat tilt = quat_from_rotvec(deg_to_rad(2.0) * Vec3(0.3, 0.5, 0.8).normalized());
  f.set_axes(tilt * j1, tilt.conjugate() * j2);
  const double moved = rad_to_deg(rotation_angle(before.conjugate() * f.relative()));
  EXPECT_LT(moved, 1.95);
  EXPECT_GT(moved, 1.6);
  EXPECT_NEAR(f.angle_sigma(), 0.01, 1e-3);
}

TEST(FreeMotion, RecoversAMountingFarFromNominalAndTracksTheJoint) {
  for (std::uint64_t seed : {1u, 2u, 5u}) {
    const sim::HingeChainParams p = mis_mounted(seed);
    const auto s = sim::hinge_chain_session(p);
    ArmTracker tracker(free_motion_config(p.rate_hz));
    Quat ref_track = Quat::Identity(), ref_true = Quat::Identity();
    bool have_ref = false;
    double worst = 0;
    for (const auto& x : s) {
      const ArmPose& pose =
          tracker.update(imu(x.upper_gyr, x.upper_acc, x.t), imu(x.fore_gyr, x.fore_acc, x.t));
      if (pose.calibration != CalibrationState::kTracking) {
        EXPECT_EQ(pose.calibration, CalibrationState::kCalibrating);
        continue;
      }
      // Relative rotation in the tracker's segment frames vs the truth in the sensor frames:
      // compare the angles of the forearm's rotation relative to the upper arm since tracking.
      const Quat rel_track = pose.upper_arm.conjugate() * pose.forearm;
      const Quat rel_true = x.upper_sensor.conjugate() * x.fore_sensor;
      if (!have_ref) {
        ref_track = rel_track;
        ref_true = rel_true;
        have_ref = true;
      }
      const double e = rotation_angle(ref_track.conjugate() * rel_track) -
                       rotation_angle(ref_true.conjugate() * rel_true);
      worst = std::max(worst, std::abs(rad_to_deg(e)));
    }
    const CalibrationResult& c = tracker.calibration();
    ASSERT_TRUE(c.done) << "seed " << seed;
    // Confident within 10 s of movement (the chain starts moving at still_start_s).
    EXPECT_LT(c.t_end - p.still_start_s, 10.0) << "seed " << seed;
    EXPECT_GT(c.confidence, 0.99);
    const Vec3 j1 = c.upper_arm_mounting.row(0).transpose();
    const Vec3 j2 = c.forearm_mounting.row(0).transpose();
    // Within the confidence threshold (1σ of FreeMotionParams::axis_sigma_max, 2.9°).
    EXPECT_LT(axis_error_deg(j1, p.upper_mounting.conjugate() * Vec3::UnitX()), 3.0) << seed;
    EXPECT_LT(axis_error_deg(j2, p.fore_mounting.conjugate() * Vec3::UnitX()), 3.0) << seed;
    EXPECT_LT(worst, 3.0) << "seed " << seed;
    EXPECT_EQ(tracker.free_motion()->slips(), 0) << "seed " << seed;
  }
}

TEST(FreeMotion, AStrapSlipMidSessionIsDetectedAndTheMountingReEstimated) {
  // From t_slip the forearm sensor sits 35° further turned on its segment (its samples rotated;
  // the lever arm's change is left out): the tracker must notice, say `calibrating` again,
  // re-estimate the mounting from the motion after the slip and track within the bound again.
  constexpr double kSlip = 30.0;
  for (std::uint64_t seed : {1u, 2u}) {
    sim::HingeChainParams p = mis_mounted(seed);
    p.duration_s = 70.0;
    const auto s = sim::hinge_chain_session(p);
    const Quat slip = quat_from_rotvec(deg_to_rad(35.0) * Vec3(0.3, -0.4, 1.0).normalized());
    ArmTracker tracker(free_motion_config(p.rate_hz));
    double detected = -1, retracked = -1, worst = 0, sum2 = 0;
    int n = 0;
    Quat ref_track = Quat::Identity(), ref_true = Quat::Identity();
    for (const auto& x : s) {
      ImuSample f = imu(x.fore_gyr, x.fore_acc, x.t);
      Quat fore_true = x.fore_sensor;
      if (x.t >= kSlip) {
        f.gyr = slip * f.gyr;  // v_new_sensor = slip · v_old_sensor
        f.acc = slip * f.acc;
        fore_true = x.fore_sensor * slip.conjugate();
      }
      const ArmPose& pose = tracker.update(imu(x.upper_gyr, x.upper_acc, x.t), f);
      if (x.t < kSlip) continue;
      if (detected < 0) {
        if (pose.calibration == CalibrationState::kCalibrating) detected = x.t;
        continue;
      }
      if (pose.calibration != CalibrationState::kTracking) {
        ASSERT_LT(retracked, 0) << "seed " << seed << ": calibrating again at " << x.t;
        continue;
      }
      const Quat rel_track = pose.upper_arm.conjugate() * pose.forearm;
      const Quat rel_true = x.upper_sensor.conjugate() * fore_true;
      if (retracked < 0) {
        retracked = x.t;
        ref_track = rel_track;
        ref_true = rel_true;
      }
      const double e = rotation_angle(ref_track.conjugate() * rel_track) -
                       rotation_angle(ref_true.conjugate() * rel_true);
      worst = std::max(worst, std::abs(rad_to_deg(e)));
      sum2 += std::pow(rad_to_deg(e), 2);
      ++n;
    }
    ASSERT_GT(detected, 0) << "seed " << seed << ": slip not detected";
    EXPECT_LT(detected - kSlip, 10.0) << "seed " << seed;
    ASSERT_GT(retracked, 0) << "seed " << seed << ": never tracking again";
    EXPECT_LT(retracked - detected, 10.0) << "seed " << seed;
    EXPECT_EQ(tracker.free_motion()->slips(), 1) << "seed " << seed;
    const Vec3 j2 = tracker.calibration().forearm_mounting.row(0).transpose();
    EXPECT_LT(axis_error_deg(j2, slip * (p.fore_mounting.conjugate() * Vec3::UnitX())), 3.0)
        << "seed " << seed;
    // The joint-rotation bound (RMS, as on the real recordings) and no gross error.
    EXPECT_LT(std::sqrt(sum2 / n), 3.0) << "seed " << seed;
    EXPECT_LT(worst, 6.0) << "seed " << seed;
  }
}

/// A soft strap: the sensor wobbles on its segment by a few degrees at 6–11 Hz (three sines per
/// axis, phases from `seed`). Returns sensor_wobbled → sensor_on_segment at t.
Quat strap_wobble(double t, std::uint64_t seed, double amplitude_deg) {
  Vec3 a = Vec3::Zero();
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 0; k < 3; ++k) {
      const double f = 6.0 + 1.7 * k + 0.6 * axis;
      const double phase = 0.9 * static_cast<double>(seed) + 2.1 * k + 1.3 * axis;
      a(axis) += deg_to_rad(amplitude_deg) / 3.0 * std::sin(2.0 * std::numbers::pi * f * t + phase);
    }
  return quat_from_rotvec(a);
}

/// The samples of a wobbling sensor: rates and specific force in its wobbled frame (the lever
/// arm's change is left out).
ImuSample wobbled(const Vec3& gyr, const Vec3& acc, double t, double dt, std::uint64_t seed,
                  double amplitude_deg) {
  const Quat w = strap_wobble(t, seed, amplitude_deg);
  // The wobble's own rate (body frame), centred over one sample.
  const Vec3 ww = rotvec_from_quat(strap_wobble(t - 0.5 * dt, seed, amplitude_deg).conjugate() *
                                   strap_wobble(t + 0.5 * dt, seed, amplitude_deg)) /
                  dt;
  return imu(w.conjugate() * gyr + ww, w.conjugate() * acc, t);
}

TEST(FreeMotion, SoftStrapsCalibrateWithin10SecondsOfMovement) {
  // Both sensors on soft straps at RING's 40 Hz: on raw samples the wobble makes Seel's residual
  // a large share of the motion (as on RING's non-rigid pairs); the fit on rates averaged over
  // FreeMotionParams::fit_smoothing_s sees the segments' motion instead.
  constexpr double kWobbleDeg = 3.0;
  for (std::uint64_t seed : {1u, 2u, 5u}) {
    sim::HingeChainParams p = mis_mounted(seed);
    p.rate_hz = 40.0;
    const double dt = 1.0 / p.rate_hz;
    const auto s = sim::hinge_chain_session(p);
    ArmTracker tracker(free_motion_config(p.rate_hz));
    double sum2 = 0;
    int n = 0;
    Quat ref_track = Quat::Identity(), ref_true = Quat::Identity();
    CalibrationResult first;  // when tracking started
    for (const auto& x : s) {
      const ArmPose& pose =
          tracker.update(wobbled(x.upper_gyr, x.upper_acc, x.t, dt, seed, kWobbleDeg),
                         wobbled(x.fore_gyr, x.fore_acc, x.t, dt, seed + 7, kWobbleDeg));
      if (pose.calibration != CalibrationState::kTracking) continue;
      // Scored against the segments (the sensors' frames without the wobble).
      const Quat rel_track = pose.upper_arm.conjugate() * pose.forearm;
      const Quat rel_true = x.upper_sensor.conjugate() * x.fore_sensor;
      if (n == 0) {
        ref_track = rel_track;
        ref_true = rel_true;
        first = tracker.calibration();
      }
      const double e = rotation_angle(ref_track.conjugate() * rel_track) -
                       rotation_angle(ref_true.conjugate() * rel_true);
      sum2 += std::pow(rad_to_deg(e), 2);
      ++n;
    }
    ASSERT_GT(n, 0) << "seed " << seed;
    // (On raw rates, FreeMotionParams::fit_smoothing_s = 0, this fails: bench/README.md.)
    EXPECT_LT(first.t_end - p.still_start_s, 10.0) << "seed " << seed;
    // At confidence the axes within 3σ of its threshold (1σ 2.9°); refined while tracking, by
    // the end within 2°.
    const Vec3 true1 = p.upper_mounting.conjugate() * Vec3::UnitX();
    const Vec3 true2 = p.fore_mounting.conjugate() * Vec3::UnitX();
    EXPECT_LT(axis_error_deg(first.upper_arm_mounting.row(0).transpose(), true1), 8.7) << seed;
    EXPECT_LT(axis_error_deg(first.forearm_mounting.row(0).transpose(), true2), 8.7) << seed;
    const CalibrationResult& c = tracker.calibration();
    EXPECT_GT(tracker.free_motion()->refinements(), 0) << "seed " << seed;
    EXPECT_LT(axis_error_deg(c.upper_arm_mounting.row(0).transpose(), true1), 2.0) << seed;
    EXPECT_LT(axis_error_deg(c.forearm_mounting.row(0).transpose(), true2), 2.0) << seed;
    // The joint's rotation (RMS, as on the real recordings).
    EXPECT_LT(std::sqrt(sum2 / n), 3.0) << "seed " << seed;
    EXPECT_EQ(tracker.free_motion()->slips(), 0) << "seed " << seed;
  }
}

TEST(FreeMotion, NoUsableMotionNeverGivesAPose) {
  // Still; and then only the hinge moving while the upper segment holds still: the upper
  // sensor's hinge axis cannot be seen by its gyro, so the start must not claim a calibration.
  for (const bool hinge_only : {false, true}) {
    sim::HingeChainParams p;
    p.duration_s = 30.0;
    p.motion_scale = 0.0;
    p.gyro_noise = 0.002;
    p.acc_noise = 0.002;
    const auto s = sim::hinge_chain_session(p);
    ArmTracker tracker(free_motion_config(p.rate_hz));
    for (const auto& x : s) {
      ImuSample f = imu(x.fore_gyr, x.fore_acc, x.t);
      if (hinge_only) {
        const double theta = 0.8 + 0.7 * std::sin(2.0 * x.t);
        f.gyr += Vec3(1.4 * std::cos(2.0 * x.t), 0, 0);
        f.acc = quat_from_rotvec(Vec3::UnitX() * theta).conjugate() * x.upper_acc;
      }
      const ArmPose& pose = tracker.update(imu(x.upper_gyr, x.upper_acc, x.t), f);
      ASSERT_NE(pose.calibration, CalibrationState::kTracking)
          << (hinge_only ? "hinge only" : "still") << ", t " << x.t;
    }
    EXPECT_FALSE(tracker.calibration().done);
    EXPECT_LT(tracker.pose().calibration_confidence, 1.0);
  }
}

}  // namespace
}  // namespace armtrack::arm
