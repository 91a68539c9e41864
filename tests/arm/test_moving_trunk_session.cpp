// The moving-trunk simulator (rehab-walking): the IMUs' world-frame states are consistent
// (position → velocity → acceleration, orientation → rate), the arm's script and its truth
// relative to the trunk are rehab-session's, and the trunk really walks, leans and turns.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"

namespace armtrack::sim {
namespace {

ArmSession walking(std::uint64_t seed, bool torso) {
  ArmSessionParams p = walking_session_params(torso);
  p.seed = seed;
  p.blocks = 2;
  return ArmSession(p);
}

TEST(MovingTrunkSession, WorldStatesAreConsistentDerivatives) {
  const ArmSession s = walking(4, true);
  const double h = 1e-4;
  for (double t : {40.0, 47.3, 61.9, 80.2, 101.5, 133.3}) {
    for (int imu = 0; imu < 3; ++imu) {
      const RigidState a = s.sensor_state(imu, t - h), b = s.sensor_state(imu, t),
                       c = s.sensor_state(imu, t + h);
      EXPECT_LT(((c.pos - a.pos) / (2 * h) - b.vel).norm(), 1e-5) << "imu " << imu << " t " << t;
      EXPECT_LT(((c.vel - a.vel) / (2 * h) - b.acc).norm(), 1e-4) << "imu " << imu << " t " << t;
      // q(t + h) ≈ q(t − h)·exp(ω·2h), ω in the sensor frame.
      const Vec3 w = rotvec_from_quat(a.q.conjugate() * c.q) / (2 * h);
      EXPECT_LT((w - b.omega).norm(), 1e-5) << "imu " << imu << " t " << t;
      const Vec3 dw = (c.omega - a.omega) / (2 * h);
      EXPECT_LT((dw - b.alpha).norm(), 1e-3) << "imu " << imu << " t " << t;
    }
  }
}

TEST(MovingTrunkSession, TheArmRelativeToTheTrunkIsRehabSessions) {
  const ArmSession w = walking(6, false);
  ArmSessionParams p;
  p.seed = 6;
  p.blocks = 2;
  const ArmSession fixed(p);
  ASSERT_DOUBLE_EQ(w.duration(), fixed.duration());
  for (double t : {10.0, 50.0, 90.0, 130.0}) {
    const ArmTruth a = w.truth(t), b = fixed.truth(t);
    EXPECT_LT((a.hook - b.hook).norm(), 1e-12);
    EXPECT_LT(rotation_angle(a.forearm * b.forearm.conjugate()), 1e-12);
  }
  // The start protocol is on a still trunk: the IMUs read as on a fixed shoulder.
  double t_protocol = 0.0;
  for (const ArmBlock& b : w.blocks())
    if (b.name == "rest" && !b.exercise) t_protocol = b.t1;
  for (double t : {0.1, 0.4 * t_protocol, t_protocol - 0.1}) {
    const auto k = static_cast<std::size_t>(t * w.params().rate_hz);
    const auto ra = w.ideal_reading(k), rb = fixed.ideal_reading(k);
    for (int seg = 0; seg < 2; ++seg) {
      EXPECT_LT((ra.imu[seg].acc - rb.imu[seg].acc).norm(), 1e-9);
      EXPECT_LT((ra.imu[seg].gyr - rb.imu[seg].gyr).norm(), 1e-9);
    }
  }
}

TEST(MovingTrunkSession, TheTrunkWalksLeansAndTurns) {
  const ArmSession s = walking(2, true);
  double max_speed = 0, max_lean = 0, max_vacc = 0, yaw_span = 0, min_yaw = 0, max_yaw = 0;
  for (double t = 0; t < s.duration(); t += 0.02) {
    const TrunkState tr = s.trunk(t);
    max_speed = std::max(max_speed, tr.speed);
    const Vec3 up = tr.q * Vec3::UnitZ();
    max_lean = std::max(max_lean, std::acos(std::clamp(up.z(), -1.0, 1.0)));
    max_vacc = std::max(max_vacc, std::abs(tr.acc.z()));
    const Vec3 fwd = tr.q * Vec3::UnitY();
    const double yaw = std::atan2(-fwd.x(), fwd.y());
    min_yaw = std::min(min_yaw, yaw);
    max_yaw = std::max(max_yaw, yaw);
  }
  yaw_span = max_yaw - min_yaw;
  EXPECT_GE(max_speed, 0.9);
  EXPECT_LE(max_speed, 1.2);
  EXPECT_GE(units::rad_to_deg(max_lean), 14.0);
  EXPECT_LE(units::rad_to_deg(max_lean), 32.0);
  EXPECT_GT(max_vacc, 2.0);  // the step bounce: 1.5–2.5 cm at 1.8–2 Hz
  EXPECT_GT(units::rad_to_deg(yaw_span), 20.0);
  // The torso IMU sits on the trunk, a few degrees off its nominal (identity) mounting.
  const double off = units::rad_to_deg(rotation_angle(Quat(s.torso_mounting())));
  EXPECT_GE(off, 1.9);
  EXPECT_LE(off, 8.1);
  // Still during the start protocol.
  EXPECT_LT(s.trunk(20.0).acc.norm(), 1e-12);
}

}  // namespace
}  // namespace armtrack::sim
