// The simulated training patient (simulate/training_patient.hpp): it completes the default plan
// closed loop with exactly the deliberate failures, its arm stays within the sensors' range, and
// the finished session replayed through a fresh engine gives the same trials (keys were only
// ever appended: earlier truth never changed).
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/simulate/training_patient.hpp"
#include "armtrack/train/training_engine.hpp"

namespace armtrack::simulate {
namespace {

using train::ExerciseKind;
using train::Outcome;

constexpr double kPeriod = 10380e-6;  // the board's period at 96.34 Hz, s

/// A session of the default plan; `table_top`: the one-IMU patient (elbow on the pivot).
TrainingSessionTruth generate(std::uint64_t seed, bool table_top = false) {
  sim::ArmSessionParams arm;
  arm.seed = seed;
  TrainingPatientParams p;
  p.engine_seed = seed;
  p.sample_period_s = kPeriod;
  p.table_top = table_top;
  return simulate_training_session(arm, p);
}

/// Counts the trials of each exercise and gives the outcome the patient means: the 4th reach
/// times out, the 2nd open-to-width times out, the 2nd grasp-and-place drops; all else succeeds.
struct DeliberateFailures {
  int reach = 0, open = 0, grasp = 0;
  Outcome expected(const train::TrialResult& r) {
    if (r.exercise == ExerciseKind::kReach && reach++ == 3) return Outcome::kTimeout;
    if (r.exercise == ExerciseKind::kOpenToWidth && open++ == 1) return Outcome::kTimeout;
    if (r.exercise == ExerciseKind::kGraspAndPlace && grasp++ == 1) return Outcome::kDrop;
    return Outcome::kSuccess;
  }
};

TEST(TrainingPatient, CompletesTheDefaultPlanWithTheDeliberateFailuresOnly) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const TrainingSessionTruth s = generate(seed);
    ASSERT_TRUE(s.plan_complete) << seed;
    ASSERT_EQ(s.trials.size(), 18u) << seed;
    DeliberateFailures failures;
    for (const train::TrialResult& r : s.trials) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(r.trial));
      const Outcome expected = failures.expected(r);
      if (r.exercise == ExerciseKind::kOpenToWidth && expected == Outcome::kTimeout) {
        EXPECT_LT(r.aperture_error_mm, -10.0);  // far too narrow, not borderline
      }
      if (expected == Outcome::kDrop) {
        EXPECT_EQ(r.drops, 1.0);
        EXPECT_GT(r.endpoint_error_m, 0.15);  // dropped far from the target zone
      }
      EXPECT_EQ(r.outcome, expected) << train::exercise_name(r.exercise);
      if (r.exercise == ExerciseKind::kBlocks) {
        EXPECT_EQ(r.blocks_moved, 7.0);  // goal 4 + 3
      }
    }
  }
}

TEST(TrainingPatient, SegmentsTurnSlowerThanTheGyroRange) {
  const TrainingSessionTruth s = generate(4);
  double peak = 0.0;
  for (double t = 0.0; t < s.session->duration(); t += kPeriod) {
    const sim::ArmTruth tr = s.session->truth(t);
    peak = std::max({peak, tr.omega_upper_arm.norm(), tr.omega_forearm.norm()});
  }
  EXPECT_LT(units::rad_to_deg(peak), 280.0);
  EXPECT_GT(units::rad_to_deg(peak), 50.0);
}

TEST(TrainingPatient, ReplayingTheFinishedSessionGivesTheSameTrials) {
  const TrainingSessionTruth s = generate(5);
  train::TrainingEngine engine(train::default_plan(), s.workspace, 5);
  for (std::uint64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * kPeriod;
    if (t > s.session->duration()) break;
    engine.update(true_pose(s.session->truth(t), t >= s.tracking_from_s));
  }
  engine.finish();
  EXPECT_EQ(offline::trials_csv(engine.results()), offline::trials_csv(s.trials));
  EXPECT_EQ(offline::trials_csv(generate(5).trials), offline::trials_csv(s.trials));
  EXPECT_NE(offline::trials_csv(generate(6).trials), offline::trials_csv(s.trials));
}

TEST(TrainingPatient, TruePoseHasTheSessionsJointAngles) {
  const TrainingSessionTruth s = generate(7);
  int checked = 0;
  for (double t = s.tracking_from_s; t < s.session->duration(); t += 0.5) {
    const sim::ArmTruth tr = s.session->truth(t);
    const arm::ArmPose p = true_pose(tr, true);
    EXPECT_EQ(p.calibration, arm::CalibrationState::kTracking);
    EXPECT_EQ(p.hook, tr.hook);
    EXPECT_NEAR(p.joints.elbow_flexion, tr.joints.q[sim::ArmJoints::kFlexion], 1e-9);
    EXPECT_NEAR(p.joints.shoulder_elevation, tr.joints.q[sim::ArmJoints::kElevation], 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 200);
  EXPECT_EQ(true_pose(s.session->truth(1.0), false).calibration,
            arm::CalibrationState::kHoldStill);
}



// The one-IMU patient: the elbow never leaves its pivot, the table-top plan is complete with the
// same deliberate failures, the range of motion is the elbow's, and the hook tip stays on or
// above the table.
TEST(TrainingPatient, TableTopCompletesThePlanWithTheElbowOnItsPivot) {
  for (std::uint64_t seed : {1, 2}) {
    const TrainingSessionTruth s = generate(seed, true);
    ASSERT_EQ(s.workspace.mode(), train::WorkspaceMode::kTableTop);
    ASSERT_TRUE(s.plan_complete) << seed;
    ASSERT_EQ(s.trials.size(), 18u) << seed;
    DeliberateFailures failures;
    for (const train::TrialResult& r : s.trials) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(r.trial));
      EXPECT_EQ(r.outcome, failures.expected(r)) << train::exercise_name(r.exercise);
      if (r.exercise == ExerciseKind::kRangeOfMotion) {
        EXPECT_EQ(r.movement, train::RomMovement::kElbowFlexion);
        EXPECT_GT(r.rom_deg, 60.0);
      }
    }
    const Vec3 pivot = s.workspace.centre();
    double peak = 0.0;
    for (double t = 0.0; t < s.session->duration(); t += kPeriod) {
      const sim::ArmTruth tr = s.session->truth(t);
      ASSERT_LT((tr.elbow - pivot).norm(), 1e-9) << t;
      ASSERT_GT(s.workspace.height(tr.hook), -1e-3) << "below the table at t " << t;
      peak = std::max(peak, tr.omega_forearm.norm());
    }
    EXPECT_LT(units::rad_to_deg(peak), 280.0);
  }
}

}  // namespace
}  // namespace armtrack::simulate
