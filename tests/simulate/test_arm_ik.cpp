// Kinematics of the simulated arm for scripted patients (simulate/arm_ik.hpp): the inverse puts
// the hook tip where asked, everywhere the exercise engine places targets and objects, within the
// joint limits; the forward matches sim::ArmSession's own chain.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/arm_ik.hpp"
#include "armtrack/train/geometry.hpp"
#include "armtrack/train/levels.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::simulate {
namespace {

using J = sim::ArmJoints;
using units::deg_to_rad;

void expect_within_limits(const J& j, const JointLimits& l = {}) {
  const double plane = std::remainder(j.q[J::kPlane], 2 * units::kPi);
  EXPECT_GE(plane, l.plane_min);
  EXPECT_LE(plane, l.plane_max);
  EXPECT_GE(j.q[J::kElevation], 0.0);
  EXPECT_LE(j.q[J::kElevation], l.elevation_max);
  EXPECT_LE(std::abs(std::remainder(j.q[J::kPlane] + j.q[J::kAxial], 2 * units::kPi)),
            l.rotation_max);
  EXPECT_GE(j.q[J::kFlexion], l.flexion_min);
  EXPECT_LE(j.q[J::kFlexion], l.flexion_max);
}

TEST(ArmIk, ForwardKinematicsIsTheSessionsChain) {
  sim::ArmSessionParams p;
  p.blocks = 0;
  sim::ArmSession session(p);
  const ArmLengths arm{session.upper_arm_length(), session.forearm_length()};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> a(-1.5, 1.5);
  for (int i = 0; i < 50; ++i) {
    J j;
    for (int k = 0; k < J::kHookMm; ++k) j.q[k] = a(rng);
    session.append_key(session.last_key_time() + 1.0, j);
    const sim::ArmTruth tr = session.truth(session.last_key_time());
    EXPECT_LT((elbow_position(j, arm) - tr.elbow).norm(), 1e-12);
    EXPECT_LT((hook_position(j, arm) - tr.hook).norm(), 1e-12);
  }
}

TEST(ArmIk, HomeIsUpperArmNearlyHangingForearmForward) {
  const ArmLengths arm{0.30, 0.33};
  const train::Workspace ws = train::Workspace::free_space(arm.upper_arm_m, arm.forearm_m);
  const auto j = reach_joints(ws.home(), arm);
  ASSERT_TRUE(j);
  EXPECT_LT((hook_position(*j, arm) - ws.home()).norm(), 1e-9);
  // The elbow hangs, slightly out to the side (the natural choice), the forearm is bent 90°.
  EXPECT_NEAR(j->q[J::kFlexion], deg_to_rad(90.0), 1e-9);
  EXPECT_LT(j->q[J::kElevation], deg_to_rad(25.0));
  EXPECT_GT(elbow_position(*j, arm).x(), 0.0);
  expect_within_limits(*j);
}

TEST(ArmIk, ReachesEveryTargetAndObjectTheEnginePlaces) {
  for (const ArmLengths arm : {ArmLengths{0.27, 0.30}, ArmLengths{0.30, 0.33},
                               ArmLengths{0.33, 0.37}, ArmLengths{0.27, 0.37}}) {
    const train::Workspace ws = train::Workspace::free_space(arm.upper_arm_m, arm.forearm_m);
    int points = 0;
    for (int kind = 0; kind < train::kExerciseKindCount; ++kind) {
      const auto exercise = static_cast<train::ExerciseKind>(kind);
      for (int level = train::kMinLevel; level <= train::kMaxLevel; ++level) {
        const train::LevelParams lp = train::level_params(exercise, level);
        for (std::uint64_t seed = 1; seed <= 40; ++seed) {
          const train::TrialGeometry g = train::make_geometry(
              ws, exercise, level, lp, train::RomMovement::kElbowFlexion, seed, 1);
          std::vector<Vec3> points_of_trial;
          for (const train::Target& t : g.targets) points_of_trial.push_back(t.position);
          for (const train::ObjectState& o : g.objects) {
            points_of_trial.push_back(o.position);
            points_of_trial.push_back(o.position + Vec3(0, 0, 0.05));  // lifted
          }
          if (g.blocks) {
            const double lift = lp.partition_height_m + 0.15;  // the highest carry
            points_of_trial.push_back(g.blocks->destination_centre + Vec3(0, 0, lift));
            points_of_trial.push_back(g.blocks->supply[1] + Vec3(0, 0, lift));
          }
          for (const Vec3& p : points_of_trial) {
            const auto j = reach_joints(p, arm);
            ASSERT_TRUE(j) << "arm " << arm.upper_arm_m << "/" << arm.forearm_m << " "
                           << train::exercise_name(exercise) << " level " << level << " seed "
                           << seed << " point " << p.transpose();
            EXPECT_LT((hook_position(*j, arm) - p).norm(), 1e-9);
            expect_within_limits(*j);
            ++points;
          }
        }
      }
    }
    EXPECT_GT(points, 1000);
  }
}

TEST(ArmIk, FlexionFollowsTheDistanceAndOutOfReachIsRefused) {
  const ArmLengths arm{0.30, 0.33};
  const double d = 0.5;
  const auto j = reach_joints(Vec3(0.1, 0.4, -0.1).normalized() * d, arm);
  ASSERT_TRUE(j);
  // Law of cosines: d² = L1² + L2² + 2·L1·L2·cos(flexion).
  EXPECT_NEAR(std::cos(j->q[J::kFlexion]),
              (d * d - arm.upper_arm_m * arm.upper_arm_m - arm.forearm_m * arm.forearm_m) /
                  (2 * arm.upper_arm_m * arm.forearm_m),
              1e-12);
  EXPECT_NEAR(elbow_position(*j, arm).norm(), arm.upper_arm_m, 1e-12);
  EXPECT_FALSE(reach_joints(Vec3(0, 0.7, 0), arm));    // farther than L1 + L2
  EXPECT_FALSE(reach_joints(Vec3(0, 0.02, 0), arm));   // nearer than |L1 − L2|
  EXPECT_FALSE(reach_joints(Vec3(0, 0.6296, 0), arm));  // elbow straighter than 5°
}

TEST(ArmIk, KeepsPronationAndHookAndContinuesThePlane) {
  const ArmLengths arm{0.30, 0.33};
  J keep;
  keep.q[J::kPronation] = 0.4;
  keep.q[J::kHookMm] = 35.0;
  keep.q[J::kPlane] = -2.0 * units::kPi;  // a full turn away: the solution follows it
  const auto j = reach_joints(Vec3(0.1, 0.35, -0.2), arm, keep);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->q[J::kPronation], 0.4);
  EXPECT_EQ(j->q[J::kHookMm], 35.0);
  EXPECT_LE(std::abs(j->q[J::kPlane] - keep.q[J::kPlane]), units::kPi);
  EXPECT_LT((hook_position(*j, arm) - Vec3(0.1, 0.35, -0.2)).norm(), 1e-9);
}

TEST(ArmSessionKeys, AppendedKeysExtendWithoutChangingEarlierTruth) {
  sim::ArmSessionParams p;
  p.blocks = 0;
  sim::ArmSession session(p);
  const double t_end = session.last_key_time();
  const sim::ArmTruth before = session.truth(t_end - 3.0);
  J j = session.last_key();
  j.q[J::kFlexion] = 1.0;
  session.append_key(t_end + 0.5, session.last_key());  // hold, then move
  session.append_key(t_end + 1.5, j);
  EXPECT_EQ(session.duration(), t_end + 1.5);
  const sim::ArmTruth after = session.truth(t_end - 3.0);
  EXPECT_EQ((before.hook - after.hook).norm(), 0.0);
  EXPECT_NEAR(session.truth(t_end + 1.5).joints.q[J::kFlexion], 1.0, 1e-12);
  EXPECT_THROW(session.append_key(t_end, j), std::invalid_argument);
  J bad;
  bad.q[J::kPlane] = NAN;
  EXPECT_THROW(session.append_key(t_end + 2.0, bad), std::invalid_argument);
}

}  // namespace
}  // namespace armtrack::simulate

namespace armtrack::simulate {
namespace {

// Table-top: the upper arm stays in sim's posture (the elbow on the table-top workspace's default
// pivot) and the forearm points at the target; every reach target, cup and zone the engine places
// on the table is reached exactly, and a point above the table by lifting the hand.
TEST(ArmIk, TableTopKeepsTheElbowOnThePivotAndReachesTheTable) {
  for (const ArmLengths arm : {ArmLengths{0.27, 0.30}, ArmLengths{0.33, 0.37}}) {
    const train::Workspace ws = train::Workspace::table_top(arm.upper_arm_m, arm.forearm_m);
    EXPECT_LT((elbow_position(sim::table_top_home(), arm) - ws.centre()).norm(), 1e-12);
    EXPECT_LT((hook_position(sim::table_top_home(), arm) - ws.home()).norm(), 1e-12);
    for (double s = -ws.table_span(); s <= ws.table_span(); s += ws.table_span() / 8) {
      const Vec3 p = ws.table_point(s);
      const auto j = table_top_joints(p, arm);
      ASSERT_TRUE(j) << s;
      EXPECT_LT((elbow_position(*j, arm) - ws.centre()).norm(), 1e-12);
      EXPECT_LT((hook_position(*j, arm) - p).norm(), 1e-9) << s;
      const Vec3 up = p + Vec3(0, 0, 0.05);
      const auto lifted = table_top_joints(up, arm);
      ASSERT_TRUE(lifted);
      const Vec3 tip = hook_position(*lifted, arm);
      EXPECT_NEAR((tip - ws.centre()).norm(), arm.forearm_m, 1e-12);
      EXPECT_GT(ws.height(tip), 0.045);
    }
  }
}

}  // namespace
}  // namespace armtrack::simulate
