// The free-motion start of an anatomical elbow on a simulated `rehab-free-motion` session (no
// start protocol, everyday movement, torso sway, the thesis' sensor error model): the tracker
// calibrates itself and tracks the hook tip; with no motion it never reports a pose.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack {
namespace {

TEST(FreeMotionArm, CalibratesFromEverydayMovementAndTracksTheHookTip) {
  sim::ScenarioOptions o;
  o.seed = 1;
  o.seconds = 120.0;
  auto sc = sim::make_arm_session_scenario(sim::free_motion_session_params(), o);
  const arm::ArmConfig config = simulate::arm_config_of(*sc.scenario->arm_description());
  ASSERT_EQ(config.start, "free-motion");
  ASSERT_EQ(config.elbow, "flexion-pronation");
  arm::ArmTracker tracker(config);
  sim::BoardSource& src = sc.scenario->source();
  const std::size_t n = sc.session->sample_count();
  std::vector<Vec3> hook(n), truth(n), elbow(n), elbow_truth(n);
  std::vector<bool> tracking(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = sc.session->sample_time(k);
    const sim::BoardReading r = src.sample(t);
    const ImuSample ua = sim::imu_sample(r.imu[0], t), fa = sim::imu_sample(r.imu[1], t);
    const arm::ArmPose& p = tracker.update(ua, fa, r.cable_mm);
    tracking[k] = p.calibration == arm::CalibrationState::kTracking;
    if (!tracking[k]) {
      EXPECT_LT(p.calibration_progress, 1.0);
    }
    const sim::ArmTruth tr = sc.session->truth(t);
    hook[k] = p.hook;
    elbow[k] = p.elbow;
    truth[k] = tr.hook;
    elbow_truth[k] = tr.elbow;
  }
  ASSERT_TRUE(tracker.calibration().done);
  EXPECT_LT(tracker.calibration().t_end, 60.0);
  // The body heading of a free-motion start is arbitrary: one rotation about the vertical maps
  // it onto the simulator's (fitted over the tracked samples).
  double sxy = 0, sxx = 0, m = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!tracking[k]) continue;
    for (const auto& [e, g] : {std::pair{hook[k], truth[k]}, {elbow[k], elbow_truth[k]}}) {
      sxy += e.x() * g.y() - e.y() * g.x();
      sxx += e.x() * g.x() + e.y() * g.y();
    }
  }
  const Quat yaw = quat_about_z(std::atan2(sxy, sxx));
  double se = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!tracking[k]) continue;
    se += (yaw * hook[k] - truth[k]).squaredNorm();
    m += 1;
  }
  ASSERT_GT(m, 0);
  // Generous: bench_arm --free-motion measures about 0.5 cm on this seed (bench/README.md).
  EXPECT_LT(std::sqrt(se / m), 0.03);
  // The upper arm's mounting about its flexion axis (the hinge constraint cannot see it; the
  // elbow's acceleration in the forearm sensor can): refined by the two-segment filter to well
  // below the calibration's error.
  const Vec3 cal = rotvec_from_quat(Quat(tracker.calibration().upper_arm_mounting) *
                                    Quat(sc.session->true_mounting(0)).conjugate());
  const Vec3 end = rotvec_from_quat(Quat(tracker.mounting(0)) *
                                    Quat(sc.session->true_mounting(0)).conjugate());
  EXPECT_LT(std::abs(units::rad_to_deg(end.x())), 1.0) << "calibrated "
                                                       << units::rad_to_deg(cal.x()) << "°";
}

TEST(FreeMotionArm, NoMotionNeverCalibrates) {
  sim::ScenarioOptions o;
  o.seed = 2;
  auto sc = sim::make_arm_session_scenario(sim::free_motion_session_params(), o);
  arm::ArmTracker tracker(simulate::arm_config_of(*sc.scenario->arm_description()));
  // The arm hanging still for 60 s (the session's first reading, repeated).
  const sim::BoardReading r = sc.scenario->source().sample(0.0);
  for (int k = 0; k < 6000; ++k) {
    const double t = k / 96.0;
    const ImuSample ua = sim::imu_sample(r.imu[0], t), fa = sim::imu_sample(r.imu[1], t);
    const arm::ArmPose& p = tracker.update(ua, fa, r.cable_mm);
    ASSERT_NE(p.calibration, arm::CalibrationState::kTracking);
  }
  EXPECT_FALSE(tracker.calibration().done);
}

}  // namespace
}  // namespace armtrack
